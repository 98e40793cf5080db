"""Physics of the 9-DOF model that must hold exactly (to round-off or integrator accuracy)."""

import numpy as np
import pytest
from conftest import random_states

from parafoil_env import ParafoilModel, ParafoilParams, simulate
from parafoil_env import dynamics as dyn

MIRRORED = [1, 3, 5, 6, 8, 9, 11, 12, 14, 16]   # y, phi, psi, p, r of both bodies, v


def _controls(n, seed=1):
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(0, 1, n), rng.uniform(-0.24, 0.24, n)])


def test_structured_solve_equals_the_dense_eq4_solve(model):
    """The fast path (3 x 3 solve for Fc) against A X = B0 + B_da delta_a (Eqs. 4, 21)."""
    states, controls = random_states(20), _controls(20)
    xdot, fc = model.derivatives(states, controls)
    for x, (ds, da), f, c in zip(states, controls, xdot, fc, strict=True):
        a, b0, b_da = model.eq21(x, ds, side=np.sign(da))
        sol = np.linalg.solve(a, b0 + b_da * da)
        assert np.allclose(sol[0:9], f[9:18], rtol=1e-10, atol=1e-10)
        assert np.allclose(sol[9:12], c, rtol=1e-10, atol=1e-8)


def test_batched_equals_single(model):
    states, controls = random_states(5), _controls(5)
    xdot, fc = model.derivatives(states, controls)
    nxt, _ = model.step(states, controls)
    for i in range(5):
        f1, c1 = model.derivatives(states[i], controls[i])
        assert np.allclose(f1, xdot[i], rtol=1e-14, atol=1e-13) and np.allclose(c1, fc[i], rtol=1e-14)
        assert np.allclose(model.step(states[i], controls[i])[0], nxt[i], rtol=1e-14, atol=1e-12)
    big = random_states(300)        # the multi-threaded RK4 path
    many, _ = model.step(big, (0.3, 0.1))
    assert np.allclose(many[123], model.step(big[123], (0.3, 0.1))[0], rtol=1e-14, atol=1e-12)


def test_joint_force_in_a_glide(model, glide):
    _, fc = model.derivatives(glide.state, glide.controls)
    assert 1250 < fc[2] < 1350 and abs(fc[1]) < 1e-9


@pytest.mark.parametrize("controls", [(1.1, 0.0), (-0.1, 0.0), (0.0, 0.3), (np.nan, 0.0), (0.0,)])
def test_bad_controls_raise(model, glide, controls):
    with pytest.raises(ValueError, match="delta|controls"):
        model.derivatives(glide.state, controls)


def test_bad_states_raise(model, glide):
    x = glide.state.copy()
    x[4] = np.inf
    with pytest.raises(ValueError, match="finite"):
        model.step(x, (0.0, 0.0))
    with pytest.raises(ValueError, match="shape"):
        model.derivatives(np.zeros(17), (0.0, 0.0))


def test_the_joint_holds(model):
    """CG positions from C and the attitudes, differentiated along the motion,
    equal the CG velocities of Eqs. 13-14."""
    states, controls = random_states(6), _controls(6)
    xdot, _ = model.derivatives(states, controls)
    eps = 1e-6
    hi = model.outputs(states + eps * xdot, controls)
    lo = model.outputs(states - eps * xdot, controls)
    for i, x in enumerate(states):
        tb, tp, _, _, vb, vp, _ = dyn.body_velocities(x, np.zeros(3), model._P)
        vel_b = np.reshape(tb, (3, 3)).T @ np.array(vb)
        vel_p = np.reshape(tp, (3, 3)).T @ np.array(vp)
        fd_b = [(hi[k][i] - lo[k][i]) / (2 * eps) for k in ("x_b", "y_b", "z_b")]
        fd_p = [(hi[k][i] - lo[k][i]) / (2 * eps) for k in ("x_p", "y_p", "z_p")]
        assert np.allclose(fd_b, vel_b, atol=1e-6) and np.allclose(fd_p, vel_p, atol=1e-6)


def test_joint_force_is_internal(model):
    """Sum of both bodies' momentum rates = aerodynamic + gravity + apparent-mass forces."""
    states, controls = random_states(6), _controls(6)
    xdot, _ = model.derivatives(states, controls)
    loads = model.aerodynamic_loads(states, controls)
    P = model._P
    mf = P[dyn.MF:dyn.MF + 3]
    rcb = np.array([0.0, 0.0, P[dyn.RB]])
    rcp = np.array([P[dyn.RCPX], 0.0, P[dyn.RCPZ]])
    for i, x in enumerate(states):
        tb, tp, _, _, vb, vp, _ = dyn.body_velocities(x, np.zeros(3), P)
        tb, tp, vb, vp = np.reshape(tb, (3, 3)), np.reshape(tp, (3, 3)), np.array(vb), np.array(vp)
        ob, op, vc = x[9:12], x[12:15], x[15:18]
        dob, dop, dvc = xdot[i, 9:12], xdot[i, 12:15], xdot[i, 15:18]
        vb_dot = -np.cross(ob, tb @ vc) + tb @ dvc + np.cross(dob, rcb)     # body-frame rates of vb, vp
        vp_dot = -np.cross(op, tp @ vc) + tp @ dvc + np.cross(dop, rcp)
        momentum_rate = (P[dyn.MB] * tb.T @ (vb_dot + np.cross(ob, vb))
                         + P[dyn.MP] * tp.T @ (vp_dot + np.cross(op, vp)))
        apparent = -(mf * vp_dot + np.cross(op, mf * vp))
        external = (tb.T @ loads["payload_force"][i] + tp.T @ (loads["canopy_force"][i] + apparent)
                    + np.array([0.0, 0.0, (P[dyn.MB] + P[dyn.MP]) * P[dyn.G]]))
        assert np.allclose(momentum_rate, external, rtol=1e-10, atol=1e-8)


def test_mirror_symmetry(model, glide):
    right = simulate(model, glide.state, (0.2, 0.15), 20.0)
    left = simulate(model, glide.state, (0.2, -0.15), 20.0)
    mirrored = left.states.copy()
    mirrored[:, MIRRORED] *= -1
    assert np.abs(right.states[-1, MIRRORED]).max() > 1.0        # it did turn
    assert np.allclose(right.states, mirrored, rtol=1e-10, atol=1e-9)


def _swing_state():
    x = np.zeros(18)
    x[[3, 4, 6, 7]] = 0.3, -0.2, -0.15, 0.25
    x[9:15] = 0.02, -0.03, 0.0, 0.01, 0.04, -0.02
    x[15:18] = 5.0, 1.0, 2.0
    return x


def test_energy_is_conserved_without_aerodynamics(conservative_model):
    """Aero off, Munk on: energy conserved to RK4 accuracy, error / 16 per dt / 2.

    10 s, not 60 s: without aerodynamics the system falls freely (0.6 g, the
    apparent mass carrying no weight), and by 50 s the speed (300 m/s) makes the
    Munk moment, stiff in proportion to V^2, too fast for any 50 Hz step
    (docs/MODEL.md)."""
    x0 = _swing_state()
    e0 = conservative_model.mechanical_energy(x0)
    errors = []
    for dt in (0.02, 0.01):
        traj = simulate(conservative_model, x0, (0.0, 0.0), 10.0, dt=dt)
        errors.append(np.abs(conservative_model.mechanical_energy(traj.states) - e0).max())
    assert np.degrees(np.abs(traj.states[:, 4]).max()) > 30          # it swung
    assert errors[0] < 5e-3 * abs(e0)
    assert 13.0 < errors[0] / errors[1] < 19.0


def test_without_munk_energy_drifts_at_the_munk_power():
    """docs/MODEL.md: without the Munk moment, dE/dt = Omega_p . (vp x MF vp)."""
    m = ParafoilModel(ParafoilParams.paper().replace(aerodynamics=False))
    x = _swing_state()
    f, _ = m.derivatives(x, (0.0, 0.0))
    eps = 1e-6
    rate = (m.mechanical_energy(x + eps * f) - m.mechanical_energy(x - eps * f)) / (2 * eps)
    vp = np.array(dyn.body_velocities(x, np.zeros(3), m._P)[5])
    munk_power = x[12:15] @ np.cross(vp, m._P[dyn.MF:dyn.MF + 3] * vp)
    assert abs(munk_power) > 1.0
    assert rate == pytest.approx(munk_power, rel=1e-6)


def test_delta_a_split_of_eq21_is_exact(model, glide):
    a, b0, b_pos = model.eq21(glide.state, 0.0, side=1)
    _, _, b_neg = model.eq21(glide.state, 0.0, side=-1)
    for da, b_da in ((0.2, b_pos), (-0.2, b_neg)):
        f, _ = model.derivatives(glide.state, (0.0, da))
        assert np.allclose(np.linalg.solve(a, b0 + b_da * da)[:9], f[9:], atol=1e-10)
