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


def _reference_simulate(model, x0, control, duration, dt=0.02, wind=None):
    """The step-by-step definition of `simulate`: `model.step` per 50 Hz step, a Schedule
    sampled at the RK4 stages, a feedback law held over the step."""
    n = int(round(duration / dt))
    x, states, controls = np.array(x0, dtype=float), [np.array(x0, dtype=float)], []
    for k in range(n):
        t = k * dt
        u = control(t, x)
        controls.append(u)
        stages = np.array([u, control(t + 0.5 * dt, x), control(t + dt, x)]) if isinstance(control, Schedule) \
            else None
        x, _ = model.step(x, u, dt, wind=wind, stage_controls=stages)
        states.append(x)
    return np.array(states), np.array(controls)


def test_simulate_equals_the_step_by_step_definition_to_the_last_digit(model, glide):
    schedule = Schedule.ramps((5.0, 1.0, 0.0), (12.0, 0.0, 0.2))

    def law(t, x):
        return 0.3, min(max(0.5 * (0.3 - x[8]), -0.24), 0.24)

    for control, wind in ((schedule, None), (law, None), (law, np.array([3.0, -2.0, 0.5])), (schedule, [1.0, 2, 0])):
        traj = simulate(model, glide.state, control, 20.0, wind=wind)
        states, controls = _reference_simulate(model, glide.state, control, 20.0, wind=wind)
        assert np.array_equal(traj.states, states) and np.array_equal(traj.controls[:-1], controls)


def test_simulate_rejects_bad_laws_and_reports_divergence(model, glide):
    for bad in ((1.5, 0.0), (0.0, np.nan), (0.0,), "no"):
        with pytest.raises(ValueError, match="delta|controls"):
            simulate(model, glide.state, lambda t, x, u=bad: u, 1.0)
    with pytest.raises(ValueError, match="read-only"):
        simulate(model, glide.state, lambda t, x: x.__setitem__(0, 1.0), 1.0)
    x = glide.state.copy()
    x[15] = 1e200                                  # overflows within a step
    with pytest.raises(FloatingPointError, match="diverged"):
        simulate(model, x, (0.0, 0.0), 1.0)
    with pytest.raises(ValueError, match="finite"):
        simulate(model, np.full(18, np.nan), (0.0, 0.0), 1.0)


def test_parallel_batched_derivatives_equal_the_single_state_ones(model):
    from conftest import random_states

    states = random_states(256, seed=3)             # above the threshold of the multi-threaded path
    controls = np.column_stack([np.linspace(0, 1, 256), np.linspace(-0.24, 0.24, 256)])
    xdot, fc = model.derivatives(states, controls)
    for i in (0, 77, 255):
        f1, c1 = model.derivatives(states[i], controls[i])
        assert np.array_equal(f1, xdot[i]) and np.array_equal(c1, fc[i])


def test_single_state_step_checks_its_input(model, glide):
    nxt, fc = model.step(glide.state, (0.2, 0.1))
    batch, fcb = model.step(glide.state[None, :], np.array([[0.2, 0.1]]))
    assert np.array_equal(nxt, batch[0]) and np.array_equal(fc, fcb[0])
    bad_state = glide.state.copy()
    bad_state[3] = np.nan
    for args, match in (((bad_state, (0.0, 0.0)), "finite"), ((glide.state, (0.0, np.inf)), "finite"),
                        ((glide.state, (1.2, 0.0)), "delta_s"), ((glide.state, (0.0, -0.3)), "delta_a"),
                        ((glide.state[:17], (0.0, 0.0)), "shape"), ((glide.state, (0.0, 0.0, 0.0)), "shape")):
        with pytest.raises(ValueError, match=match):
            model.step(*args)
    for dt in (0.0, -0.02, np.nan, np.inf):
        with pytest.raises(ValueError, match="dt"):
            model.step(glide.state, (0.0, 0.0), dt=dt)
