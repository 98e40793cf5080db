"""NDI heading control (Sec. VI) and the guidance baselines."""

import math

import gymnasium as gym
import numpy as np
import pytest

import parafoil_env  # noqa: F401
from agents.evaluation import evaluate
from baselines.ndi import VARIANTS, NDIVariant, inversion_terms, run_heading
from baselines.policies import LandingPolicy, NDIHeadingPolicy, OrbitPolicy, PumpedTurnNDIPolicy, pumped_delta_s
from parafoil_env import ParafoilModel
from parafoil_env.envs.engine import actions_from_brakes
from parafoil_env.model import DELTA_A_MAX


@pytest.fixture(scope="module")
def ideal(glide):
    return ParafoilModel(delta_a_limit=math.inf), glide.state


def _crossing_time(t, y, level):
    k = int(np.argmax(y >= level))
    return t[k - 1] + (level - y[k - 1]) / (y[k] - y[k - 1]) * (t[k] - t[k - 1])


@pytest.mark.parametrize("omega_r", [5.0, 2.0])
def test_inner_loop_is_first_order_with_time_constant_one_over_omega_r(ideal, omega_r):
    model, x0 = ideal
    step = math.radians(2.0)
    run = run_heading(model, NDIVariant("t", omega_r=omega_r), x0, None, 4.0, r_cmd=lambda t: step)
    tau = _crossing_time(run["t"], run["states"][:, 14] / step, 1 - math.exp(-1))
    assert tau == pytest.approx(1.0 / omega_r, rel=0.1)
    assert run["states"][-1, 14] == pytest.approx(step, rel=0.01)


def test_outer_loop_settles_a_small_heading_step_at_one_over_omega_psi(ideal):
    model, x0 = ideal
    step = math.radians(3.0)
    run = run_heading(model, VARIANTS["paper"], x0, lambda t: step, 8.0)
    assert run["diverged_at"] is None
    tau = _crossing_time(run["t"], run["states"][:, 8] / step, 1 - math.exp(-1))
    assert tau == pytest.approx(1.0 / VARIANTS["paper"].omega_psi, rel=0.2)
    assert abs(run["states"][-1, 8] - step) < math.radians(0.05)


def test_the_paper_row_six_is_the_yaw_acceleration(model, glide):
    """a B0 + a B_da delta_a from Eq. 21 equals the model's dr_p."""
    x = glide.state.copy()
    x[12:15] = 0.05, -0.02, 0.1
    drift, gain_pos, gain_neg = inversion_terms(model, x, 0.0)
    for da, gain in ((0.1, gain_pos), (-0.1, gain_neg)):
        assert model.derivatives(x, (0.0, da))[0][14] == pytest.approx(drift + gain * da, rel=1e-9)
    assert gain_pos > 0 and gain_neg > 0     # right brake, right yaw


@pytest.mark.parametrize("name", ["sat024", "sat040", "rate", "best"])
def test_commands_are_finite_and_within_the_variant_limits(glide, name):
    command = lambda t: math.radians(90.0 if t > 1 else 0.0)  # noqa: E731
    run = run_heading(ParafoilModel(delta_a_limit=0.4), name, glide.state, command, 20.0)
    v = VARIANTS[name]
    assert run["diverged_at"] is None and np.isfinite(run["delta_a"]).all()
    assert np.abs(run["delta_a"]).max() <= v.delta_a_limit + 1e-12
    if v.rate_limit:
        assert np.abs(np.diff(run["delta_a"])).max() <= v.rate_limit * 0.02 + 1e-12
    assert abs(math.degrees(run["states"][-1, 8]) - 90.0) < 2.0


def _episode(env, policy, seed):
    obs, info = env.reset(seed=seed)
    infos, done = [info], False
    while not done:
        action, _ = policy.predict(obs)
        obs, _, term, trunc, info = env.step(action)
        infos.append(info)
        done = term or trunc
    return infos


def _assert_settles_after_each_step(infos):
    commands = np.array([i["heading_command_deg"] for i in infos])
    errors = np.array([i["heading_error_deg"] for i in infos])
    change = np.flatnonzero(np.abs(np.diff(commands)) > 1e-9) + 1
    for start, stop in zip(change, list(change[1:]) + [len(infos)], strict=True):
        settled = errors[start:stop][int(15.0 / 0.1):]            # 15 s after the step
        assert settled.size == 0 or np.abs(settled).max() < 3.0


def test_ndi_policy_settles_after_each_heading_step():
    env = gym.make("Parafoil9DOF-Heading-v0", frame_skip=5)
    _assert_settles_after_each_step(_episode(env, NDIHeadingPolicy(env), seed=3))


def test_ndi_with_the_plant_known_inverts_each_episodes_own_plant():
    heavy = {"payload_mass": (160.0, 160.0), "lift_scale": (0.95, 0.95), "rigging_deg": (10.0, 10.0)}
    traces = {}
    for plant in ("nominal", "known"):
        env = gym.make("Parafoil9DOF-Heading-v0", frame_skip=5, domain_randomization=heavy)
        policy = NDIHeadingPolicy(env, plant=plant)
        infos = _episode(env, policy, seed=3)
        sim = env.unwrapped.engine.sim
        assert sim.row_models[0].params.payload_mass == 160.0
        assert policy.controllers[0].model is (sim.row_models[0] if plant == "known" else sim.model)
        _assert_settles_after_each_step(infos)                            # either way
        traces[plant] = np.array([i["heading_error_deg"] for i in infos])
    assert np.abs(traces["known"] - traces["nominal"]).max() > 0.01      # the inversion's model changed the flight
    with pytest.raises(ValueError, match="plant"):
        NDIHeadingPolicy(env, plant="exact")


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_orbit_policy_loses_the_height_inside_the_circle(seed):
    env = gym.make("Parafoil9DOF-HeightLoss-v0", frame_skip=5)
    final = _episode(env, OrbitPolicy(env), seed)[-1]
    assert final["is_success"] and final["max_distance_m"] <= 100.0


def test_orbit_with_estimated_wind_holds_the_circle_where_the_heading_orbit_drifts():
    """In 6-8 m/s of wind the full-brake canopy (4.9 m/s of airspeed) cannot circle over the
    ground: the estimated-wind orbit brakes less and flies ground courses."""
    kwargs = {"frame_skip": 5, "wind_speed": (6.0, 8.0)}
    env = gym.make("Parafoil9DOF-HeightLoss-v0", **kwargs)
    estimated = [_episode(env, OrbitPolicy(env, wind="estimated"), seed)[-1] for seed in range(3)]
    by_heading = [_episode(env, OrbitPolicy(env), seed)[-1] for seed in range(3)]
    assert all(f["is_success"] for f in estimated)
    assert max(f["max_distance_m"] for f in estimated) < min(f["max_distance_m"] for f in by_heading)


def test_landing_policy_lands_near_the_target_without_wind():
    env = gym.make("Parafoil9DOF-LandingZone-v0", frame_skip=5, wind_speed=(0.0, 0.0))
    misses = [_episode(env, LandingPolicy(env), seed)[-1]["distance_m"] for seed in range(5)]
    assert np.median(misses) < 50.0 and max(misses) < 120.0



def _turned_deg(env, delta_s_of_state, seconds=10.0):
    """Heading turned (deg) at full asymmetric brake from the glide, the symmetric brake a function of the state."""
    env.reset(seed=1)
    sim, errors = env.unwrapped.engine.sim, []
    for _ in range(int(round(seconds / 0.1))):
        _, _, _, _, info = env.step(actions_from_brakes(np.array([[delta_s_of_state(sim.X[0]), DELTA_A_MAX]]))[0])
        errors.append(math.radians(info["heading_error_deg"]))
    errors = np.unwrap(errors)
    return math.degrees(errors[0] - errors[-1])


def test_pumping_the_symmetric_brake_with_the_canopy_pitch_rate_turns_faster_than_the_steady_turn():
    env = gym.make("Parafoil9DOF-Heading-v0", frame_skip=5, command_interval=(30.0, 30.0))
    steady = _turned_deg(env, lambda x: 0.0)
    pumped = _turned_deg(env, pumped_delta_s)
    against = _turned_deg(env, lambda x: 1.0 - pumped_delta_s(x))        # the same pump out of phase
    assert 100.0 < steady < 140.0                                      # about 16 deg/s once rolled in
    assert pumped > steady + 10.0 and against < steady                 # in phase it adds turn, out of phase it costs
    assert pumped_delta_s(np.stack([np.zeros(18), np.eye(18)[13]])).tolist() == [0.0, 1.0]


def test_pumped_turn_ndi_turns_far_from_the_command_and_is_ndi_near_it():
    env = gym.make("Parafoil9DOF-Heading-v0", frame_skip=5)
    env.reset(seed=4)
    pumped, ndi = PumpedTurnNDIPolicy(env), NDIHeadingPolicy(env, wind="estimated")
    engine, phases = env.unwrapped.engine, set()
    for _ in range(400):
        x, delta_s = engine.sim.X[0].copy(), engine.sim.B[0, 0]
        error = math.remainder(engine.task_var("command_rad")[0] - x[8], 2.0 * math.pi)
        action, _ = pumped.predict(np.zeros(1))
        ndi_action, _ = ndi.predict(np.zeros(1))
        if abs(error) > math.radians(30.0):
            bang = actions_from_brakes(np.array([[pumped_delta_s(x), math.copysign(DELTA_A_MAX, error)]]))[0]
            np.testing.assert_allclose(action, bang)
            phases.add("turn")
        else:
            assert action[0] == ndi_action[0] == -1.0                     # no symmetric brake
            if delta_s == 0.0:                                            # the pump released: NDI's own law
                np.testing.assert_allclose(action, ndi_action, atol=1e-9)
                phases.add("ndi")
        env.step(action)
    assert phases == {"turn", "ndi"}


def test_pumped_turn_ndi_scores_below_ndi_on_heading_commands():
    score = {name: np.mean([r["heading_excess_deg"] for r in evaluate("Parafoil9DOF-Heading-v0", make, "nominal",
                                                                       4, 200)])
             for name, make in (("ndi", lambda e: NDIHeadingPolicy(e, wind="estimated")),
                                ("pumped", lambda e: PumpedTurnNDIPolicy(e)))}
    assert score["pumped"] < score["ndi"] - 0.5, score
