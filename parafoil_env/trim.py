"""Steady straight glides of the 9-DOF model (Sec. IV): every trim at one brake setting.

A straight glide has zero rates, zero roll and sideslip, and joint velocity
Vc = V (cos gamma, 0, sin gamma) (gamma: glide angle, positive in descent).
With alpha_p fixed, theta_p = alpha_p - gamma, and the payload-pitch and
velocity equations (qb_dot = uc_dot = wc_dot = 0) fix (theta_b, V, gamma)
uniquely. What is left, qp_dot as a function of alpha_p alone, is scanned over
the whole table range; each sign change is bracketed and refined, then all four
unknowns are polished together by Newton's method on the model's derivatives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, root

from parafoil_env.stability import CHI, reduced_eigenvalues

_QB, _QP, _UC, _WC = 10, 13, 15, 17


@dataclass(frozen=True)
class Trim:
    """One steady glide: state (18,), controls, angles in radians."""

    state: np.ndarray
    controls: tuple[float, float]
    alpha_p: float
    gamma: float
    airspeed: float
    sink_rate: float
    residual: float
    eigenvalues: np.ndarray
    stable: bool

    @property
    def alpha_deg(self) -> float:
        return math.degrees(self.alpha_p)

    @property
    def gamma_deg(self) -> float:
        return math.degrees(self.gamma)

    @property
    def glide_ratio(self) -> float:
        return 1.0 / math.tan(self.gamma)

    def __repr__(self):
        return (f"Trim(alpha_p={self.alpha_deg:.2f} deg, gamma={self.gamma_deg:.2f} deg, "
                f"V={self.airspeed:.2f} m/s, sink={self.sink_rate:.2f} m/s, "
                f"stable={self.stable}, residual={self.residual:.1e})")


def glide_state(theta_b, theta_p, speed, gamma, height=1000.0):
    x = np.zeros(18)
    x[2] = -height
    x[4], x[7] = theta_b, theta_p
    x[15], x[17] = speed * math.cos(gamma), speed * math.sin(gamma)
    return x


class _Slice:
    """The 3 equations (qb, uc, wc) at fixed alpha_p, solved for (theta_b, V, gamma)."""

    _COLD = (np.array([0.0, 12.0, math.radians(20.0)]), np.array([0.0, 8.0, math.radians(50.0)]))

    def __init__(self, model, delta_s):
        self.model, self.controls = model, (float(delta_s), 0.0)

    @staticmethod
    def state(alpha, z):
        return glide_state(z[0], alpha - z[2], z[1], z[2])

    def solve(self, alpha, guess):
        def eqs(z):
            f, _ = self.model.derivatives(self.state(alpha, z), self.controls)
            return f[[_QB, _UC, _WC]]
        for start in ((guess,) if guess is not None else ()) + self._COLD:
            sol = root(eqs, start, method="hybr", options={"xtol": 1e-13})
            if sol.success and sol.x[1] > 0 and np.max(np.abs(sol.fun)) < 1e-8:
                return sol.x
        return None

    def pitch_residual(self, alpha, z):
        if z is None:
            return math.nan
        f, _ = self.model.derivatives(self.state(alpha, z), self.controls)
        return f[_QP]


def polish_trim(model, x, controls):
    """A trim from a nearby state: Newton on (theta_b, theta_p, uc, wc) against (qb, qp, uc, wc)_dot."""
    def eqs(z):
        y = x.copy()
        y[4], y[7], y[15], y[17] = z
        f, _ = model.derivatives(y, controls)
        return f[[_QB, _QP, _UC, _WC]]
    sol = root(eqs, x[[4, 7, 15, 17]], method="hybr", options={"xtol": 1e-14})
    y = x.copy()
    y[4], y[7], y[15], y[17] = sol.x
    return y


def make_trim(model, state, controls):
    """Package an equilibrium state with its outputs, residual and stability."""
    controls = (float(controls[0]), float(controls[1]))
    out = model.outputs(state, controls)
    f, _ = model.derivatives(state, controls)
    ev = reduced_eigenvalues(model, state, controls)
    return Trim(state=state, controls=controls, alpha_p=float(out["alpha_p"]),
                gamma=float(out["gamma"]), airspeed=float(out["Vp"]), sink_rate=float(state[17]),
                residual=float(np.max(np.abs(f[CHI]))), eigenvalues=ev,
                stable=bool(ev.real.max() < 0.0))


def find_trim(model, delta_s=0.0, alpha_range_deg=(-5.0, 80.0), step_deg=0.25):
    """Every steady straight glide at symmetric brake `delta_s`, by increasing alpha_p.

    Returns a list of `Trim` (up to three at one rigging angle for the paper's set).
    """
    sl = _Slice(model, delta_s)
    alphas = np.radians(np.arange(alpha_range_deg[0], alpha_range_deg[1] + 1e-9, step_deg))
    slices, guess = [], None
    for a in alphas:
        z = sl.solve(a, guess)
        slices.append(z)
        guess = z if z is not None else guess
    values = [sl.pitch_residual(a, z) for a, z in zip(alphas, slices, strict=True)]
    trims = []
    for i in range(alphas.size - 1):
        f0, f1 = values[i], values[i + 1]
        if not (np.isfinite(f0) and np.isfinite(f1)) or f0 * f1 > 0:
            continue
        z0 = slices[i]
        alpha = brentq(lambda a, z0=z0: sl.pitch_residual(a, sl.solve(a, z0)), alphas[i],
                       alphas[i + 1], xtol=1e-14)
        z = sl.solve(alpha, z0)
        x = polish_trim(model, sl.state(alpha, z), (delta_s, 0.0))
        trims.append(make_trim(model, x, (delta_s, 0.0)))
    return trims
