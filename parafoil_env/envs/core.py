"""Batched simulation state shared by the scalar and the vector environments.

`Simulator` holds N parafoil states, their brake actuators, wind and
turbulence, and advances them all with one compiled call (`advance`): the
action is held for `frame_skip` 50 Hz frames; each frame rate-limits the
brakes, steps the Dryden filters and takes one RK4 step of the 9-DOF model.
A scalar environment is a Simulator with N = 1, so both run the same code.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from parafoil_env import dynamics as dyn
from parafoil_env.model import DELTA_A_MAX, DT, ParafoilModel
from parafoil_env.trim import find_trim, polish_trim
from parafoil_env.wind import N_TURB, dryden_step

RANDOMIZABLE = ("payload_mass", "rigging_deg", "lift_scale", "drag_scale")


def glide_trim(model: ParafoilModel) -> np.ndarray:
    """The zero-brake steady glide of `model` (pre-stall branch), heading north, at h = 0
    (cached by parameter set)."""
    x = _GLIDES.get(model.params)
    if x is None:
        trims = find_trim(model, 0.0)
        stable = [t for t in trims if t.stable] or trims
        if not stable:
            raise ValueError(f"no steady zero-brake glide for {model.params!r}")
        x = stable[0].state.copy()
        x[2] = 0.0
        _GLIDES[model.params] = x
    return x


_GLIDES: dict = {}


def trim_near(model, guess):
    """Newton from a nearby trim (domain randomisation: cheap per reset)."""
    x = polish_trim(model, guess, (0.0, 0.0))
    f, _ = model.derivatives(x, (0.0, 0.0))
    if np.abs(f[3:]).max() > 1e-8:
        x = glide_trim(model)
    return x


def is_integer(value):
    """A Python or numpy integer (not a bool)."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


def rotate_heading(x, psi):
    """Turn a glide state to heading psi (both bodies' yaw and the velocity)."""
    y = x.copy()
    c, s = math.cos(psi), math.sin(psi)
    y[5] += psi
    y[8] += psi
    y[15], y[16] = c * x[15] - s * x[16], s * x[15] + c * x[16]
    return y


@njit(cache=True, error_model="numpy", inline="always")
def brake_toward(b, cmd, rate):
    """One DT frame of the actuator: brake b moved toward cmd by at most rate * DT (rate <= 0: no limit)."""
    d = cmd - b
    if rate > 0.0:
        lim = rate * DT
        d = min(max(d, -lim), lim)
    return b + d


@njit(cache=True, error_model="numpy")
def advance(X, B, CMD, W, TS, NOISE, W20, rates, frames, P, knots, coef, levels, FC, WT, ACTIVE):
    """Hold the brake commands CMD (N, 2) for `frames` frames of DT seconds, in the rows
    where ACTIVE (N,) is True (the others are left as they are).

    Per frame: brakes B move toward CMD at `rates` (per second; <= 0: no limit),
    turbulence TS (N, 5) is stepped with NOISE (N, frames, 3), the state X takes
    one RK4 step in the wind W + turbulence. A row stops once non-finite.
    FC and WT receive the joint force and the local wind (steady + turbulence) at the last frame.
    """
    k = np.empty((4, 18))
    xs = np.empty(18)
    nxt = np.empty(18)
    u = np.empty((3, 2))
    wind = np.empty(3)
    for i in range(X.shape[0]):
        if not ACTIVE[i]:
            continue
        p = P[dyn.row(P, i)]
        for f in range(frames):
            for j in range(2):
                B[i, j] = brake_toward(B[i, j], CMD[i, j], rates[j])
                for s in range(3):
                    u[s, j] = B[i, j]
            airspeed = math.sqrt((X[i, 15] - W[i, 0]) ** 2 + (X[i, 16] - W[i, 1]) ** 2
                                 + (X[i, 17] - W[i, 2]) ** 2)
            tu, tv, tw = dryden_step(TS[i], NOISE[i, f], airspeed, -X[i, 2], W20[i], DT)
            c, s_ = math.cos(X[i, 8]), math.sin(X[i, 8])
            wind[0] = W[i, 0] + c * tu - s_ * tv
            wind[1] = W[i, 1] + s_ * tu + c * tv
            wind[2] = W[i, 2] + tw
            FC[i, 0], FC[i, 1], FC[i, 2] = dyn.rk4_one(X[i], u, wind, DT, p, knots, coef, levels, k, xs, nxt)
            WT[i, 0], WT[i, 1], WT[i, 2] = wind[0], wind[1], wind[2]
            finite = True
            for j in range(18):
                X[i, j] = nxt[j]
                finite = finite and math.isfinite(nxt[j])
            if not finite:
                break


class Simulator:
    """N parafoils with actuators and wind; parameters shared or per row.

    Parameters reach the kernel by one road: a `ParafoilModel` (the shared one, or
    per row a `with_params` copy sharing its tables) and its packed vector in row i of P."""

    def __init__(self, n, params=None, frame_skip=1, brake_rate=1.0, turbulence_w20=0.0):
        if brake_rate is not None and not (math.isfinite(brake_rate) and brake_rate > 0):
            raise ValueError(f"brake_rate must be a positive number per second or None, got {brake_rate!r}")
        if not (math.isfinite(turbulence_w20) and turbulence_w20 >= 0):
            raise ValueError(f"turbulence_w20 must be a non-negative wind speed in m/s, got {turbulence_w20!r}")
        self.n = n
        self.model = ParafoilModel(params)
        self.params = self.model.params
        self.set_frame_skip(frame_skip)
        # full travel in 1 / brake_rate seconds: delta_s 0 -> 1, delta_a 0 -> 0.24
        self.rates = np.array([-1.0, -1.0]) if brake_rate is None else np.array([1.0, DELTA_A_MAX]) * brake_rate
        self.turbulence_w20 = float(turbulence_w20)
        self.P = np.repeat(self.model.packed[None, :], n, axis=0)
        self.row_models = [self.model] * n
        self.X = np.zeros((n, 18))
        self.B = np.zeros((n, 2))
        self.W = np.zeros((n, 3))
        self.TS = np.zeros((n, N_TURB))
        self.W20 = np.full(n, self.turbulence_w20)
        self.FC = np.zeros((n, 3))
        self.WT = np.zeros((n, 3))              # the local wind of the last frame, turbulence included
        self.t = np.zeros(n)
        self._all_rows = np.ones(n, dtype=bool)

    def set_frame_skip(self, frame_skip):
        """Hold each action for `frame_skip` 50 Hz frames (a positive integer)."""
        if not (is_integer(frame_skip) and frame_skip >= 1):
            raise ValueError(f"frame_skip must be a positive integer, got {frame_skip!r}")
        self.frame_skip = int(frame_skip)
        self._no_noise = np.zeros((self.n, self.frame_skip, 3))

    def advance(self, commands, rngs=None, active=None):
        """Hold brake commands (N, 2) = (delta_s, delta_a) for frame_skip frames, in the rows
        where the mask `active` is True (default: all); turbulence draws from `rngs`."""
        mask = self._all_rows if active is None else active
        if self.turbulence_w20 > 0.0:
            noise = np.stack([rng.standard_normal((self.frame_skip, 3)) if a else self._no_noise[0]
                              for rng, a in zip(rngs, mask, strict=True)])
        else:
            noise = self._no_noise
        advance(self.X, self.B, commands, self.W, self.TS, noise, self.W20, self.rates, self.frame_skip,
                self.P, *self.model.tables, self.FC, self.WT, mask)
        if active is None:
            self.t += self.frame_skip * DT
        else:
            self.t[active] += self.frame_skip * DT

    def reset_row(self, i, rng, height, heading, position=(0.0, 0.0), wind=(0.0, 0.0, 0.0),
                  randomization=None):
        """Zero-brake trimmed glide at `height`, `heading` (rad), `position` (north, east)."""
        model = self.model
        if randomization:
            draws = {k: rng.uniform(*randomization[k]) for k in RANDOMIZABLE if k in randomization}
            rig = draws.pop("rigging_deg", None)
            model = model.with_params(**draws, **({} if rig is None else {"rigging_rad": math.radians(rig)}))
            x = trim_near(model, glide_trim(self.model))
        else:
            x = glide_trim(model)
        if model is not self.row_models[i]:
            self.row_models[i] = model
            self.P[i] = model.packed
        x = rotate_heading(x, heading)
        x[0], x[1], x[2] = position[0], position[1], -height
        x[15:18] += wind                      # the trim is air-relative; ground velocity adds the wind
        self.X[i] = x
        self.W[i] = wind
        self.WT[i] = wind
        self.B[i] = 0.0
        self.TS[i] = 0.0
        self.t[i] = 0.0
        self.FC[i] = model.derivatives(x, (0.0, 0.0), wind=self.W[i])[1]


def validate_randomization(randomization):
    """Domain-randomisation ranges: {name: (low, high)} with names in RANDOMIZABLE."""
    if randomization is None:
        return None
    out = {}
    for key, rng in dict(randomization).items():
        if key not in RANDOMIZABLE:
            raise ValueError(f"unknown domain randomisation {key!r}; choose from {RANDOMIZABLE}")
        lo, hi = (float(v) for v in rng)
        if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
            raise ValueError(f"domain randomisation {key!r} needs a finite range low <= high, got {rng!r}")
        out[key] = (lo, hi)
    return out
