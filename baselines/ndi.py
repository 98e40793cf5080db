"""Nonlinear Dynamic Inversion heading control of AIAA 2006-6130, Sec. VI.

Inner loop (Eqs. 22-24): the yaw acceleration is row 6 of A^-1 applied to
Eq. 21, dr_p = a B0 + (a B_da) delta_a (row 6 because dr_p is the 6th unknown
of X = [dOmega_b, dOmega_p, dVc, Fc]; the paper's "12th row" counts its state
vector). Asking dr_p = omega_r (r_cmd - r_p) gives
delta_a = (omega_r (r_cmd - r_p) - a B0) / (a B_da).
Outer loop (Eqs. 27-29): psi_dot = omega_psi (psi_cmd - psi_p) inverted through
psi_dot = (q sin phi + r cos phi) / cos theta for the yaw-rate command.

A, B0 and B_da come from `ParafoilModel.eq21`, the same kernels that integrate
the model. The longitudinal delta_a terms take |delta_a|, so B_da depends on the
sign of delta_a: the inversion is solved on each side and the consistent root kept.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from parafoil_env.dynamics import wrap_angle
from parafoil_env.envs.tasks.heading import step_response
from parafoil_env.model import DT

ROW_RP = 5      # dr_p in X = [dOmega_b (3), dOmega_p (3), dVc (3), Fc (3)]


@dataclass(frozen=True)
class NDIVariant:
    """Actuator assumptions and design choices of one NDI controller.

    delta_a_limit: saturation of |delta_a| (None: the paper's ideal actuator);
    rate_limit: brake rate limit in delta_a per second (None: none);
    yaw_rate_limit: |r_cmd| cap in rad/s (command shaping; None: none);
    omega_r, omega_psi: inner and outer bandwidths (rad/s).
    """

    name: str
    delta_a_limit: float | None = None
    rate_limit: float | None = None
    yaw_rate_limit: float | None = None
    omega_r: float = 5.0
    omega_psi: float = 2.0


VARIANTS = {
    "paper": NDIVariant("paper (ideal actuator)"),
    "sat024": NDIVariant("saturated at 0.24", delta_a_limit=0.24),
    "sat040": NDIVariant("saturated at 0.40", delta_a_limit=0.40),
    "rate": NDIVariant("0.24 + rate limit 0.24/s", delta_a_limit=0.24, rate_limit=0.24),
    # the best within the environments' actuator (tuned on the Fig. 14 sequence, docs/ndi_tuning.md):
    # the yaw-rate command shaped to what the canopy can give (15 deg/s, its full-brake turn rate), a
    # slower outer loop and inner loop, so that a 0.24/s brake follows the demand instead of chattering
    "best": NDIVariant("best (shaped, 0.24 + rate limit)", delta_a_limit=0.24, rate_limit=0.24,
                       yaw_rate_limit=math.radians(15.0), omega_r=3.0, omega_psi=0.8),
}


def inversion_terms(model, state, delta_s, wind=None):
    """(a B0, a B_da(+), a B_da(-)): the drift and control effectiveness of dr_p (Eq. 22)."""
    a, b0, b_pos = model.eq21(state, delta_s, side=1.0, wind=wind)
    _, _, b_neg = model.eq21(state, delta_s, side=-1.0, wind=wind)
    row = np.linalg.solve(a.T, np.eye(12)[ROW_RP])          # row 6 of A^-1
    return row @ b0, row @ b_pos, row @ b_neg


def invert_yaw_acceleration(model, state, delta_s, rp_dot, wind=None):
    """delta_a giving yaw acceleration `rp_dot` (Eq. 24), sign-consistent root."""
    drift, gain_pos, gain_neg = inversion_terms(model, state, delta_s, wind)
    need = rp_dot - drift
    pos = need / gain_pos
    neg = need / gain_neg
    if pos >= 0.0 and (neg >= 0.0 or abs(pos) <= abs(neg)):
        return pos
    if neg < 0.0:
        return neg
    return 0.0


def yaw_rate_command(state, psi_cmd, omega_psi):
    """Eqs. 28-29: r_cmd from the heading error (wrapped to +/-180 deg)."""
    phi, theta, q = state[6], state[7], state[13]
    psi_dot = omega_psi * wrap_angle(psi_cmd - state[8])
    return (psi_dot - q * math.sin(phi) / math.cos(theta)) * math.cos(theta) / math.cos(phi)


class NDIController:
    """The two-loop NDI law with an actuator model; call once per 50 Hz step."""

    def __init__(self, model, variant="paper", delta_s=0.0, dt=DT):
        self.model = model
        self.variant = VARIANTS[variant] if isinstance(variant, str) else variant
        self.delta_s = float(delta_s)
        self.dt = float(dt)
        self.reset()

    def reset(self):
        self.delta_a = 0.0          # actuator position
        self.demand = 0.0           # the inversion's last unconstrained delta_a
        self.saturated = False

    def command(self, state, psi_cmd=None, r_cmd=None, wind=None):
        """delta_a for a heading command (outer + inner loop) or a yaw-rate command (inner loop);
        `wind` (NED, m/s) makes the inversion use air-relative velocities."""
        v = self.variant
        if r_cmd is None:
            r_cmd = yaw_rate_command(state, psi_cmd, v.omega_psi)
        if v.yaw_rate_limit is not None:
            r_cmd = min(max(r_cmd, -v.yaw_rate_limit), v.yaw_rate_limit)
        demand = invert_yaw_acceleration(self.model, state, self.delta_s, v.omega_r * (r_cmd - state[14]), wind)
        self.demand = demand
        target = demand
        if v.delta_a_limit is not None:
            target = min(max(target, -v.delta_a_limit), v.delta_a_limit)
        if v.rate_limit is not None:
            step = v.rate_limit * self.dt
            target = min(max(target, self.delta_a - step), self.delta_a + step)
        self.saturated = abs(target - demand) > 1e-9
        self.delta_a = target
        return target


def run_heading(model, variant, x0, psi_cmd, duration, r_cmd=None, dt=DT):
    """Closed-loop run of the NDI law on the model (50 Hz): heading commands psi_cmd(t)
    or, for the inner loop alone, yaw-rate commands r_cmd(t). Stops at a diverged state
    (non-finite, or pitch beyond 80 deg). The model's `delta_a_limit` must admit the
    variant's saturation (math.inf for the paper's ideal actuator).

    Returns a dict of arrays (t, states, delta_a, demand, saturated, command) and
    `diverged_at` (None when the run completed)."""
    ctl = NDIController(model, variant, dt=dt)
    n = int(round(duration / dt))
    x = np.array(x0, dtype=float)
    rows = {"t": [], "states": [], "delta_a": [], "demand": [], "saturated": [], "command": []}
    diverged_at = None
    for k in range(n):
        t = k * dt
        cmd = psi_cmd(t) if r_cmd is None else r_cmd(t)
        da = ctl.command(x, psi_cmd=cmd) if r_cmd is None else ctl.command(x, r_cmd=cmd)
        for key, value in zip(rows, (t, x.copy(), da, ctl.demand, ctl.saturated, cmd), strict=True):
            rows[key].append(value)
        x, _ = model.step(x, (ctl.delta_s, da), dt)
        if not np.isfinite(x).all() or abs(x[7]) > math.radians(80):
            diverged_at = t + dt
            break
    out = {k: np.array(v) for k, v in rows.items()}
    out["diverged_at"] = diverged_at
    return out


def step_metrics(t, heading_error_deg, step_times, band_deg=5.0):
    """Settling time and overshoot after each heading step of a `run_heading` run
    (`step_response` of the heading task, the one rule for both)."""
    t = np.asarray(t)
    return step_response(heading_error_deg, np.searchsorted(t, step_times), t[1] - t[0], band_deg)
