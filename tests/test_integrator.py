"""Fixed-step RK4 at 50 Hz against a tight-tolerance adaptive reference."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from parafoil_env import Schedule, simulate

FULL_BRAKE = Schedule.ramps((5.0, 1.0, 0.0), (30.0, 0.0, 0.0))     # Figs. 5-6
DURATION = 40.0
KINKS = (0.0, 5.0, 6.0, 30.0, 31.0, DURATION)


@pytest.fixture(scope="module")
def reference(model, glide):
    """DOP853 at rtol 1e-11, restarted at each corner of the brake ramps."""
    def rhs(t, x):
        return model.derivatives(x, FULL_BRAKE(t))[0]
    ts, xs, x = [], [], glide.state
    for t0, t1 in zip(KINKS[:-1], KINKS[1:], strict=True):
        grid = np.linspace(t0, t1, int(round((t1 - t0) / 0.04)) + 1)
        sol = solve_ivp(rhs, (t0, t1), x, method="DOP853", rtol=1e-11, atol=1e-11, t_eval=grid)
        ts.append(sol.t[:-1])
        xs.append(sol.y.T[:-1])
        x = sol.y[:, -1]
    t = np.concatenate(ts + [[DURATION]])
    states = np.vstack(xs + [x])
    return t, np.degrees(model.outputs(states, np.array([FULL_BRAKE(ti) for ti in t]))["alpha_p"])


def _alpha_error(model, glide, reference, dt):
    traj = simulate(model, glide.state, FULL_BRAKE, DURATION, dt=dt)
    t_ref, alpha_ref = reference
    idx = np.rint(t_ref / dt).astype(int)
    return np.abs(np.degrees(traj["alpha_p"][idx]) - alpha_ref).max()


def test_rk4_at_50hz_matches_the_reference(model, glide, reference):
    assert np.ptp(reference[1]) > 25.0                        # the manoeuvre stalls the canopy
    assert _alpha_error(model, glide, reference, 0.02) < 0.01


def test_rk4_converges_at_fourth_order(model, glide, reference):
    errors = [_alpha_error(model, glide, reference, dt) for dt in (0.04, 0.02, 0.01)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 3.5) & (orders < 4.5)), orders


def test_schedule_and_feedback_controls(model, glide):
    ramp = Schedule.ramps((1.0, 0.0, 0.24))
    assert ramp(0.5) == (0.0, 0.0) and ramp(1.5) == pytest.approx((0.0, 0.12)) and ramp(9) == (0.0, 0.24)
    held = simulate(model, glide.state, lambda t, x: ramp(t), 3.0)
    exact = simulate(model, glide.state, ramp, 3.0)
    assert np.allclose(held["delta_a"], exact["delta_a"])
    assert 0 < np.abs(held.states[-1] - exact.states[-1]).max() < 0.05   # hold vs stage sampling
    with pytest.raises(ValueError, match="multiple"):
        simulate(model, glide.state, (0.0, 0.0), 1.01, dt=0.02)
    with pytest.raises(ValueError, match="delta_a"):
        Schedule((0.0, 1.0), (0.0, 0.0), (0.0, 0.5))
