"""Time simulation of the 9-DOF model with fixed-step RK4 (50 Hz by default)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from parafoil_env.model import DT, N_STATE, STATE_INDEX, as_rows, check_controls


@dataclass(frozen=True)
class Schedule:
    """Controls as piecewise-linear functions of time (ramps, steps, holds).

    `times` increasing (s); `delta_s`, `delta_a` the values at those times, held
    beyond the ends. A schedule is sampled at every RK4 stage, so a ramp is
    integrated as the continuous input it is.
    """

    times: tuple[float, ...]
    delta_s: tuple[float, ...]
    delta_a: tuple[float, ...]

    def __post_init__(self):
        t = np.asarray(self.times, dtype=float)
        if t.ndim != 1 or t.size == 0 or len(self.delta_s) != t.size or len(self.delta_a) != t.size:
            raise ValueError("Schedule needs equal-length times, delta_s and delta_a")
        if np.any(np.diff(t) < 0):
            raise ValueError("Schedule times must not decrease")
        check_controls(np.column_stack([self.delta_s, self.delta_a]))

    @classmethod
    def ramps(cls, *steps, delta_s0=0.0, delta_a0=0.0, ramp_s=1.0):
        """Successive ramps: each step is (t_start, delta_s, delta_a), reached after `ramp_s`."""
        times, ds, da = [0.0], [delta_s0], [delta_a0]
        for t0, s, a in steps:
            times += [t0, t0 + ramp_s]
            ds += [ds[-1], s]
            da += [da[-1], a]
        return cls(tuple(times), tuple(ds), tuple(da))

    def __call__(self, t, state=None):
        return (float(np.interp(t, self.times, self.delta_s)),
                float(np.interp(t, self.times, self.delta_a)))


@dataclass(frozen=True)
class Trajectory:
    """A simulated run: `t` (n,), `states` (n, 18), `controls` (n, 2), `outputs`
    (dict of named arrays, as `ParafoilModel.outputs`). `traj["uc"]`,
    `traj["alpha_p"]`, `traj["delta_s"]` give any named series."""

    t: np.ndarray
    states: np.ndarray
    controls: np.ndarray
    outputs: dict

    def __getitem__(self, name):
        if name in STATE_INDEX:
            return self.states[:, STATE_INDEX[name]]
        if name in ("delta_s", "delta_a"):
            return self.controls[:, 0 if name == "delta_s" else 1]
        return self.outputs[name]


def simulate(model, state0, control, duration, dt=DT, wind=None) -> Trajectory:
    """Integrate from `state0` for `duration` seconds with RK4 steps of `dt`.

    `control` is a `Schedule`, sampled at the RK4 stages, or a feedback law `(t, state) ->
    (delta_s, delta_a)` sampled once per step and held (zero-order hold, as a
    digital controller at 1/dt Hz), or a constant pair. A Schedule runs in one
    compiled loop; a feedback law costs one compiled step per call.
    """
    n = int(round(duration / dt))
    if n < 1 or abs(n * dt - duration) > 1e-9 * max(1.0, duration):
        raise ValueError(f"duration {duration} must be a positive multiple of dt {dt}")
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
    if not callable(control):
        const = tuple(float(c) for c in control)
        control: Callable = lambda t, x: const  # noqa: E731
    states = np.empty((n + 1, N_STATE))
    x0, single = as_rows(state0, N_STATE, "state")
    if not single:
        raise ValueError(f"state0 must have shape ({N_STATE},), got {np.shape(state0)}")
    states[0] = x0[0]
    w = np.zeros(3) if wind is None else as_rows(wind, 3, "wind")[0][0].copy()
    controls = np.empty((n + 1, 2))
    if isinstance(control, Schedule):
        t = np.arange(n + 1) * dt
        controls[:, 0] = np.interp(t, control.times, control.delta_s)
        controls[:, 1] = np.interp(t, control.times, control.delta_a)
        mid = t[:-1] + 0.5 * dt
        stages = np.empty((n, 3, 2))
        stages[:, 0] = controls[:-1]
        stages[:, 1, 0] = np.interp(mid, control.times, control.delta_s)
        stages[:, 1, 1] = np.interp(mid, control.times, control.delta_a)
        stages[:, 2, 0] = np.interp(t[:-1] + dt, control.times, control.delta_s)
        stages[:, 2, 1] = np.interp(t[:-1] + dt, control.times, control.delta_a)
        taken = model.run_into(states, stages, w, dt, np.empty((n, 3)))
        if taken < n:
            raise FloatingPointError(f"state diverged (non-finite) at t = {taken * dt + dt:.3f} s")
    else:
        limit = model.delta_a_limit
        held, fc = np.empty((1, 3, 2)), np.empty((1, 3))
        view = states.view()
        view.flags.writeable = False                       # the law sees each state, read-only
        for k in range(n):
            t = k * dt
            u = control(t, view[k])
            try:
                ds, da = float(u[0]), float(u[1])
                malformed = len(u) != 2
            except (TypeError, IndexError, ValueError):
                malformed = True
            if malformed:
                raise ValueError(f"the feedback law must return (delta_s, delta_a), got {u!r} at t = {t:.3f} s")
            if not (0.0 <= ds <= 1.0 and abs(da) <= limit):   # False for NaN too
                check_controls((ds, da), limit)            # raises the clear ValueError
            controls[k, 0], controls[k, 1] = ds, da
            held[0, :, 0], held[0, :, 1] = ds, da
            if model.run_into(states[k:k + 2], held, w, dt, fc) < 1:
                raise FloatingPointError(f"state diverged (non-finite) at t = {t + dt:.3f} s")
        controls[n] = controls[n - 1]                      # a feedback law is not called again
    return Trajectory(t=np.arange(n + 1) * dt, states=states, controls=controls,
                      outputs=model.outputs(states, controls, wind))
