"""`ParafoilModel`: validated, batched access to the 9-DOF dynamics of `dynamics.py`."""

from __future__ import annotations

import copy
import math
import os

import numpy as np

from parafoil_env import dynamics as dyn
from parafoil_env import tables
from parafoil_env.params import ParafoilParams

STATE_NAMES = ("xc", "yc", "zc", "phi_b", "theta_b", "psi_b", "phi_p", "theta_p", "psi_p",
               "pb", "qb", "rb", "pp", "qp", "rp", "uc", "vc", "wc")
STATE_INDEX = {name: i for i, name in enumerate(STATE_NAMES)}
N_STATE = 18
DELTA_A_MAX = 0.24
DT = 0.02               # the 50 Hz step of the paper's simulations: RK4, controllers, environments
# the batched RK4 step runs on all cores from this many states up
_PARALLEL_FROM = 32


def as_rows(array, width, name):
    """(rows (N, width) float64 C-contiguous, single) of a (width,) or (N, width) array; ValueError if
    malformed or not finite."""
    a = np.asarray(array, dtype=np.float64)
    single = a.ndim == 1
    rows = a.reshape(1, -1) if single else a
    if rows.ndim != 2 or rows.shape[1] != width:
        raise ValueError(f"{name} must have shape ({width},) or (N, {width}), got {a.shape}")
    if not np.isfinite(rows).all():
        raise ValueError(f"{name} must be finite, got non-finite values")
    return np.ascontiguousarray(rows), single


def check_controls(controls, delta_a_limit=DELTA_A_MAX):
    """Controls (delta_s, delta_a) as (N, 2) rows; raise ValueError when out of range."""
    rows, single = as_rows(controls, 2, "controls (delta_s, delta_a)")
    ds, da = rows[:, 0], rows[:, 1]
    if ds.min() < 0.0 or ds.max() > 1.0:
        bad = ds.min() if ds.min() < 0 else ds.max()
        raise ValueError(f"delta_s must lie in [0, 1], got {bad}")
    if np.abs(da).max() > delta_a_limit:
        bad = da[np.abs(da).argmax()]
        raise ValueError(f"delta_a must lie in [-{delta_a_limit}, {delta_a_limit}], got {bad}")
    return rows, single


class ParafoilModel:
    """The 9-DOF parafoil-payload model of Prakash and Ananthkrishnan (AIAA 2006-6130).

    State (18,) or (N, 18) in `STATE_NAMES` order (NED, SI, radians); controls
    (delta_s, delta_a) with delta_s in [0, 1] and delta_a in [-0.24, 0.24];
    optional wind: inertial air velocity (3,) or (N, 3).

    `delta_a_limit` (default 0.24, full brake) may be raised to study an ideal
    actuator (the paper's NDI runs reach 0.4); the aerodynamics stay linear in
    delta_a beyond full brake, an extrapolation.
    """

    def __init__(self, params: ParafoilParams | None = None, delta_a_limit: float = DELTA_A_MAX):
        if not delta_a_limit > 0:
            raise ValueError(f"delta_a_limit must be positive, got {delta_a_limit!r}")
        self.delta_a_limit = float(delta_a_limit)
        self.params = ParafoilParams.paper() if params is None else params
        self._P = dyn.pack(self.params)
        self._P_rows = self._P[None, :]
        self._knots, self._coef, self._levels = tables.build(self.params)
        self._threads = max(1, min(os.cpu_count() or 1, 64))

    def __repr__(self):
        return f"ParafoilModel(rigging_deg={self.params.rigging_deg:.3g})"

    @property
    def packed(self):
        """The parameter vector the compiled kernels read (`dynamics.pack` of `params`), read-only."""
        view = self._P.view()
        view.flags.writeable = False
        return view

    @property
    def tables(self):
        """(knots, coef, levels): the longitudinal tables as the compiled kernels read them."""
        return self._knots, self._coef, self._levels

    def with_params(self, **changes):
        """A model with some parameters changed, sharing the (unchanged) tables; for
        continuation in parameters such as the rigging angle (`rigging_rad`)."""
        if any(k.endswith("_table") or k.startswith("table_") for k in changes):
            return ParafoilModel(self.params.replace(**changes), self.delta_a_limit)
        other = copy.copy(self)
        other.params = self.params.replace(**changes)
        other._P = dyn.pack(other.params)
        other._P_rows = other._P[None, :]
        return other

    def _batch(self, state, controls, wind):
        """Validated, writable C-contiguous (N, 18), (N, 2), (N, 3) rows."""
        x, single = as_rows(state, N_STATE, "state")
        u, _ = check_controls(controls, self.delta_a_limit)
        w = np.zeros((1, 3)) if wind is None else as_rows(wind, 3, "wind")[0]
        n = max(x.shape[0], u.shape[0], w.shape[0])
        rows = [r if r.shape[0] == n else np.repeat(r, n, axis=0) if r.shape[0] == 1 else None
                for r in (x, u, w)]
        if any(r is None for r in rows):
            raise ValueError(f"state, controls and wind rows do not broadcast: "
                             f"{x.shape[0]}, {u.shape[0]}, {w.shape[0]}")
        x, u, w = (np.require(r, np.float64, ("C", "W")) for r in rows)
        return x, u, w, single and n == 1

    def derivatives(self, state, controls, wind=None):
        """(state_dot, joint_force) of Eqs. 1-4; joint_force is Fc, the force the
        link exerts on the canopy in inertial axes (the payload feels -Fc)."""
        x, u, w, single = self._batch(state, controls, wind)
        xdot = np.empty_like(x)
        fc = np.empty((x.shape[0], 3))
        args = (x, u, w, self._P_rows, self._knots, self._coef, self._levels, xdot, fc)
        if x.shape[0] >= _PARALLEL_FROM and self._threads > 1:
            dyn.derivative_batch_parallel(*args, 4 * self._threads)
        else:
            dyn.derivative_batch(*args)
        return (xdot[0], fc[0]) if single else (xdot, fc)

    def step(self, state, controls, dt=DT, wind=None, stage_controls=None):
        """One RK4 step of `dt` seconds: (next_state, joint_force at the start).

        Controls are held over the step unless `stage_controls` (N, 3, 2) gives
        them at t, t + dt/2 and t + dt (a time schedule sampled at RK4 stages).
        """
        if stage_controls is None and wind is None and np.ndim(state) == 1 and np.ndim(controls) == 1:
            return self._step_one(state, controls, dt)
        x, u, w, single = self._batch(state, controls, wind)
        if stage_controls is None:
            stages = np.repeat(u[:, None, :], 3, axis=1)
        else:
            stages = np.array(np.broadcast_to(stage_controls, (x.shape[0], 3, 2)), dtype=np.float64)
            check_controls(stages.reshape(-1, 2), self.delta_a_limit)
        return self._rk4(x, stages, w, dt, single)

    def _step_one(self, state, controls, dt):
        """`step` for one state in still air, validated with scalar checks (one compiled call)."""
        x = np.asarray(state, dtype=np.float64)
        if x.shape != (N_STATE,) or len(controls) != 2:
            as_rows(state, N_STATE, "state")
            check_controls(controls, self.delta_a_limit)
        ds, da = float(controls[0]), float(controls[1])
        if not (0.0 <= ds <= 1.0 and abs(da) <= self.delta_a_limit):     # False for NaN too
            if not (math.isfinite(ds) and math.isfinite(da)):
                raise ValueError(f"controls (delta_s, delta_a) must be finite, got {(ds, da)}")
            check_controls((ds, da), self.delta_a_limit)
        if not (dt > 0 and dt < math.inf):
            raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
        nxt, fc, code = dyn.rk4_state(x, ds, da, float(dt), self._P_rows, self._knots, self._coef, self._levels)
        if code < 0:
            raise ValueError("state must be finite, got non-finite values")
        return nxt, fc

    def run_into(self, states, stage_controls, wind, dt, joint_force):
        """RK4 steps from states[0] into states[1:] under `stage_controls` (n, 3, 2), in a steady `wind`
        (3,), the joint force at each step's start into `joint_force` (n, 3): inputs already validated.
        Returns the steps taken before a non-finite state (n when none), -1 if states[0] is not finite."""
        return dyn.rk4_run(states, stage_controls, wind, dt, self._P_rows, self._knots, self._coef, self._levels,
                           joint_force)

    def _rk4(self, x, stages, w, dt, single=False):
        """RK4 on validated rows (used by `step` and the environments)."""
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
        out = np.empty_like(x)
        fc = np.empty((x.shape[0], 3))
        args = (x, stages, w, float(dt), self._P_rows, self._knots, self._coef, self._levels, out, fc)
        if x.shape[0] >= _PARALLEL_FROM and self._threads > 1:
            dyn.rk4_batch_parallel(*args, 4 * self._threads)
        else:
            dyn.rk4_batch(*args)
        return (out[0], fc[0]) if single else (out, fc)

    def eq21(self, state, delta_s, side=1.0, wind=None):
        """The pieces of Eq. 21, A X = B0 + B_da delta_a, at one state.

        X = [dOmega_b, dOmega_p, dVc, Fc] (Eq. 4 ordering). B_da holds the loads
        per unit delta_a for delta_a of sign `side` (the longitudinal delta_a
        terms take |delta_a|, so B is linear in delta_a on each side of zero).
        Built from the same kernels as `derivatives`.
        """
        x, _ = as_rows(state, N_STATE, "state")
        check_controls((delta_s, 0.0))
        w = np.zeros(3) if wind is None else as_rows(wind, 3, "wind")[0][0]
        tb, tp, b1, b2, b3, b4, _ = dyn.eq4_rhs(x[0], float(delta_s), 0.0, w, self._P, self._knots,
                                             self._coef, self._levels)
        f_da, m_da = dyn.delta_a_loads(x[0], w, 1.0 if side >= 0 else -1.0, self._P)
        b_da = np.zeros(12)
        b_da[3:6] = f_da
        b_da[9:12] = m_da
        return self.eq4_matrix(tb, tp), np.concatenate([b1, b2, b3, b4]), b_da

    def aerodynamic_loads(self, state, controls, wind=None):
        """Aerodynamic loads per row: payload drag (payload frame), canopy force and
        moment about its CG, line drag included (canopy frame), as (N, 3) arrays."""
        x, u, w, single = self._batch(state, controls, wind)
        loads = np.empty((3, x.shape[0], 3))
        for i in range(x.shape[0]):
            _, _, _, vcp, vb, vp, _ = dyn.body_velocities(x[i], w[i], self._P)
            loads[:, i] = dyn.aerodynamic_loads(x[i], vb, vcp, vp, u[i, 0], u[i, 1], self._P,
                                                self._knots, self._coef, self._levels)
        names = ("payload_force", "canopy_force", "canopy_moment")
        return {k: (v[0] if single else v) for k, v in zip(names, loads, strict=True)}

    def eq4_matrix(self, tb, tp):
        """The 12 x 12 matrix of Eq. 4 for direction cosines Tb, Tp (9-tuples)."""
        P = self._P
        tb, tp = np.reshape(tb, (3, 3)), np.reshape(tp, (3, 3))
        rcb = dyn._skew([0.0, 0.0, P[dyn.RB]])
        rcp = dyn._skew([P[dyn.RCPX], 0.0, P[dyn.RCPZ]])
        mpf = np.diag(P[dyn.MPF:dyn.MPF + 3])
        a = np.zeros((12, 12))
        a[0:3, 0:3] = -P[dyn.MB] * rcb
        a[0:3, 6:9] = P[dyn.MB] * tb
        a[0:3, 9:12] = tb
        a[3:6, 3:6] = -mpf @ rcp
        a[3:6, 6:9] = mpf @ tp
        a[3:6, 9:12] = -tp
        a[6:9, 0:3] = np.diag(P[dyn.IB:dyn.IB + 3])
        a[6:9, 9:12] = -rcb @ tb
        a[9:12, 3:6] = np.diag(P[dyn.JP:dyn.JP + 3])
        a[9:12, 9:12] = rcp @ tp
        return a

    def outputs(self, state, controls, wind=None):
        """Named outputs: alpha_p, beta_p, gamma (glide angle, positive in descent),
        Vp, Vb (airspeeds), alpha_b, height (-zc), joint_force (N, 3), CG positions
        of payload (x_b, y_b, z_b) and canopy (x_p, y_p, z_p). Arrays per row."""
        x, u, w, single = self._batch(state, controls, wind)
        out = np.empty((x.shape[0], len(dyn.OUTPUT_NAMES)))
        dyn.outputs_batch(x, w, self._P_rows, out)
        _, fc = self.derivatives(x, u, w)
        named = {name: out[:, i] for i, name in enumerate(dyn.OUTPUT_NAMES)}
        named["height"] = -x[:, 2]
        named["joint_force"] = fc
        if single:
            named = {k: v[0] for k, v in named.items()}
        return named

    def mechanical_energy(self, state):
        """Kinetic (apparent and included air mass included) plus potential energy (J).

        T = 1/2 mb |vb|^2 + 1/2 Ob.Ib Ob + 1/2 vp.(mp I + MF) vp + 1/2 Op.Jp Op and
        V = g (mb h_b + mp h_p): gravity acts on the real masses only. Conserved by
        the model with aerodynamics off and the Munk moment on (docs/MODEL.md).
        """
        x, single = as_rows(state, N_STATE, "state")
        P = self._P
        out = np.empty((x.shape[0], len(dyn.OUTPUT_NAMES)))
        dyn.outputs_batch(x, np.zeros((x.shape[0], 3)), self._P_rows, out)
        energy = np.empty(x.shape[0])
        for i, row in enumerate(x):
            vb, vp = dyn.body_velocities(row, np.zeros(3), P)[4:6]
            ob, op = row[9:12], row[12:15]
            energy[i] = 0.5 * (P[dyn.MB] * np.dot(vb, vb) + np.dot(ob, P[dyn.IB:dyn.IB + 3] * ob)
                               + np.dot(vp, P[dyn.MPF:dyn.MPF + 3] * np.asarray(vp))
                               + np.dot(op, P[dyn.JP:dyn.JP + 3] * op))
        energy -= P[dyn.G] * (P[dyn.MB] * out[:, 8] + P[dyn.MP] * out[:, 11])
        return energy[0] if single else energy
