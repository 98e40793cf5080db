"""Steady turns (Sec. V) as equilibria in a frame that turns with the heading.

A steady turn at rate omega satisfies chi_dot = omega g(chi), g the heading
generator (both yaws advance at omega, the velocity (uc, vc) rotates): the
motion is an equilibrium once the heading rotation is factored out. The
payload turns with the system (no spin about its line relative to it). Gauges:
psi_p = 0 and psi_b = 0 (heading and payload yaw are neutral); unknowns the
other 13 components of chi and omega; the rb equation holds identically when
Ib_xx = Ib_yy (rb is then a first integral), so the system is solved in the
least-squares sense, exactly consistent at a solution.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares

from parafoil_env.model import DELTA_A_MAX
from parafoil_env.stability import CHI, symmetry_generators

FREE = [i for i in range(3, 18) if i not in (5, 8)]      # chi without psi_b, psi_p


def turn_residual(model, z, controls):
    x = np.zeros(18)
    x[FREE] = z[:-1]
    f, _ = model.derivatives(x, controls)
    return f[CHI] - z[-1] * symmetry_generators(x)[:, 0]


def solve_turn(model, controls, guess):
    """(state (18,), omega) of the steady turn nearest to `guess` = (state, omega)."""
    x0, w0 = guess
    z0 = np.append(np.asarray(x0)[FREE], w0)
    sol = least_squares(lambda z: turn_residual(model, z, controls), z0, xtol=1e-14, ftol=1e-14, gtol=1e-14,
                        method="lm")
    x = np.zeros(18)
    x[FREE] = sol.x[:-1]
    return x, float(sol.x[-1]), float(np.abs(sol.fun).max())


def turn_quantities(model, x, omega, controls):
    out = model.outputs(x, controls)
    speed = math.hypot(x[15], x[16])
    return {"yaw_rate_deg_s": math.degrees(x[14]), "turn_rate_deg_s": math.degrees(omega),
            "radius_m": speed / abs(omega) if omega else math.inf, "sink_rate_m_s": x[17],
            "alpha_deg": math.degrees(out["alpha_p"]), "bank_deg": math.degrees(x[6]),
            "sideslip_deg": math.degrees(out["beta_p"]), "gamma_deg": math.degrees(out["gamma"])}


def continue_turns(model, glide_state, delta_s, delta_a_values):
    """Natural-parameter continuation in delta_a from the straight glide; each point
    with the symmetry-reduced stability of the turning equilibrium."""
    from parafoil_env.stability import reduced_eigenvalues_turn

    rows, guess = [], (glide_state, 0.0)
    for da in delta_a_values:
        controls = (float(delta_s), float(da))
        x, omega, residual = solve_turn(model, controls, guess)
        ev = reduced_eigenvalues_turn(model, x, controls, omega)
        rows.append({"delta_a": float(da), "residual": residual, "state": x, "omega": omega,
                     "stable": bool(ev.real.max() < 1e-9), "eigenvalues": ev,
                     **turn_quantities(model, x, omega, controls)})
        guess = (x, omega)
    return rows


_MAX_TURN_RATES: dict = {}


def max_turn_rate(model, delta_s=0.0, steps=4):
    """The steady turn rate (rad/s) at full asymmetric brake (continued from the glide at
    `delta_s`): the fastest steady turn the canopy has (16.4 deg/s at zero brake, rigging 9 deg).
    Cached by parameter set (a trim and a continuation cost about 0.2 s)."""
    from parafoil_env.trim import find_trim

    key = (model.params, float(delta_s), steps)
    if key not in _MAX_TURN_RATES:
        glide = next(t for t in find_trim(model, float(delta_s)) if t.stable).state
        turns = continue_turns(model, glide, delta_s, np.linspace(DELTA_A_MAX / steps, DELTA_A_MAX, steps))
        _MAX_TURN_RATES[key] = abs(turns[-1]["omega"])
    return _MAX_TURN_RATES[key]


SPIRAL_BRAKES = tuple(np.linspace(0.0, 1.0, 51))


def steepest_spiral(model, delta_s_values=SPIRAL_BRAKES, settle_s=60.0, average_s=30.0):
    """(delta_s, delta_a, sink rate m/s) of the constant controls that descend fastest once settled
    (the height-loss turn of Sec. V at its steepest): each symmetric brake of `delta_s_values` with
    full asymmetric brake (and with none, for the straight stalled descent) flown from the zero-brake
    glide for `settle_s`, the sink rate averaged over the next `average_s` (time simulation, not the
    turn continuation: beyond about delta_s 0.5 the fast descents are stalled turns the continuation
    from the glide does not reach)."""
    from parafoil_env.model import DT
    from parafoil_env.trim import find_trim

    glide = next(t for t in find_trim(model, 0.0) if t.stable).state
    controls = np.array([(s, a) for s in delta_s_values for a in (0.0, DELTA_A_MAX)])
    settle, total = int(round(settle_s / DT)), int(round((settle_s + average_s) / DT))
    sink = np.empty(len(controls))
    for i, u in enumerate(controls):
        states = np.empty((total + 1, 18))
        states[0] = glide
        steps = model.run_into(states, np.tile(u, (total, 3, 1)), np.zeros(3), DT, np.empty((total, 3)))
        sink[i] = states[settle + 1:, 17].mean() if steps == total else math.nan
    if not np.isfinite(sink).all():
        raise ValueError("a constant-control descent diverged")
    best = int(np.argmax(sink))
    return float(controls[best, 0]), float(controls[best, 1]), float(sink[best])
