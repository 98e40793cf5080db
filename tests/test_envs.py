"""The Gymnasium environments: API conformance, determinism, vectorisation, robustness."""

import math
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest

import parafoil_env  # noqa: F401  (registers the ids)
from parafoil_env.envs import ENV_IDS
from parafoil_env.envs.core import Simulator
from parafoil_env.envs.engine import actions_from_brakes, brakes_from_actions
from parafoil_env.envs.env import ParafoilVectorEnv
from parafoil_env.wind import dryden_scales, dryden_step

IDS = list(ENV_IDS.values())


def rollout(env, actions, seed):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    rewards = []
    for a in actions:
        obs, r, term, trunc, _ = env.step(a)
        out.append(obs)
        rewards.append(r)
        if term or trunc:
            break
    return np.array(out), np.array(rewards)


@pytest.mark.parametrize("env_id", IDS)
def test_checkers_pass_without_warnings(env_id):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make(env_id).unwrapped)
        sb3_check_env(gym.make(env_id).unwrapped, warn=True)
        gym.make(f"parafoil_env:{env_id}").reset(seed=0)


@pytest.mark.parametrize("env_id", IDS)
def test_same_seed_same_rollout_other_seed_differs(env_id):
    actions = np.random.default_rng(0).uniform(-1, 1, (300, 2)).astype(np.float32)
    a_obs, a_rew = rollout(gym.make(env_id), actions, seed=7)
    b_obs, b_rew = rollout(gym.make(env_id), actions, seed=7)
    c_obs, _ = rollout(gym.make(env_id), actions, seed=8)
    assert np.array_equal(a_obs, b_obs) and np.array_equal(a_rew, b_rew)
    assert not np.array_equal(a_obs[: len(c_obs)], c_obs[: len(a_obs)])


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("air_data", ["steady", "estimated"])
def test_vector_env_equals_scalar_envs_through_autoreset(env_id, air_data):
    n, steps = 3, 260
    kw = {"max_episode_seconds": 2.0, "turbulence_w20": 4.0, "air_data": air_data}
    vec = gym.make_vec(env_id, num_envs=n, autoreset_mode="SAME_STEP", **kw)
    assert isinstance(vec, ParafoilVectorEnv)
    scalars = [gym.make(env_id, **kw) for _ in range(n)]
    actions = np.random.default_rng(1).uniform(-1, 1, (steps, n, 2)).astype(np.float32)
    v_obs, _ = vec.reset(seed=20)
    s_obs = [env.reset(seed=20 + i)[0] for i, env in enumerate(scalars)]
    assert np.array_equal(v_obs, np.array(s_obs))
    resets = 0
    for k in range(steps):
        v_obs, v_rew, v_term, v_trunc, info = vec.step(actions[k])
        for i, env in enumerate(scalars):
            obs, rew, term, trunc, _ = env.step(actions[k, i])
            assert rew == v_rew[i] and term == v_term[i] and trunc == v_trunc[i]
            if term or trunc:
                assert np.array_equal(info["final_obs"][i], obs)
                obs, _ = env.reset()
                resets += 1
            assert np.array_equal(v_obs[i], obs)
    assert resets >= n                     # 2 s episodes: several autoresets


@pytest.mark.parametrize("env_id", IDS)
def test_long_random_rollouts_stay_finite(env_id):
    """About 100,000 random-action steps per task, with turbulence and randomised parameters."""
    vec = gym.make_vec(env_id, num_envs=64, turbulence_w20=6.0, wind_speed=(0.0, 5.0),
                       domain_randomization={"payload_mass": (110, 160), "rigging_deg": (8, 10),
                                             "lift_scale": (0.9, 1.1), "drag_scale": (0.9, 1.1)})
    rng = np.random.default_rng(2)
    vec.reset(seed=3)
    for _ in range(1600):
        obs, rew, term, trunc, _ = vec.step(rng.uniform(-1.2, 1.2, (64, 2)))
        assert np.isfinite(obs).all() and np.isfinite(rew).all()
        assert vec.single_observation_space.contains(obs[0])


def test_bad_input_raises():
    env = gym.make("Parafoil9DOF-Heading-v0")
    env.reset(seed=0)
    for bad in ([np.nan, 0.0], [0.0, np.inf]):
        with pytest.raises(ValueError, match="finite"):
            env.step(np.array(bad, dtype=np.float32))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3, dtype=np.float32))
    for kwargs, error in (({"frame_skip": 0}, ValueError), ({"reward_weights": {"nope": 1}}, ValueError),
                          ({"domain_randomization": {"span": (1, 2)}}, ValueError),
                          ({"wind_speed": (3, 1)}, ValueError), ({"bogus": 1}, TypeError),
                          ({"command_interval": (30, 15)}, ValueError), ({"brake_rate": -1}, ValueError)):
        with pytest.raises(error):
            gym.make("Parafoil9DOF-Heading-v0", **kwargs)


def test_out_of_box_actions_are_clipped_and_brakes_rate_limited():
    env = gym.make("Parafoil9DOF-Heading-v0").unwrapped
    env.reset(seed=0)
    for k in range(1, 4):
        _, _, _, _, info = env.step(np.array([5.0, -5.0], dtype=np.float32))
        assert info["brakes"] == pytest.approx([0.02 * k, -0.24 * 0.02 * k])
    free = gym.make("Parafoil9DOF-Heading-v0", brake_rate=None).unwrapped
    free.reset(seed=0)
    assert free.step(np.array([1.0, 1.0], dtype=np.float32))[4]["brakes"] == pytest.approx([1.0, 0.24])


def test_brakes_and_actions_map_both_ways():
    """a = (-1, -1) is no symmetric brake and full left asymmetric brake; the two maps invert each other."""
    expected = np.array([[0.0, -0.24], [1.0, 0.12]])
    assert brakes_from_actions(np.array([[-1.0, -1.0], [1.0, 0.5]])) == pytest.approx(expected)
    brakes = np.array([[0.3, 0.1], [0.58, -0.24]])
    assert actions_from_brakes(brakes).dtype == np.float32
    assert brakes_from_actions(actions_from_brakes(brakes)) == pytest.approx(brakes, rel=1e-6)
    env = gym.make("Parafoil9DOF-Heading-v0", brake_rate=None).unwrapped
    env.reset(seed=0)
    assert env.step(actions_from_brakes((0.3, 0.1)))[4]["brakes"] == pytest.approx([0.3, 0.1], rel=1e-6)


def test_reward_terms_sum_to_the_reward():
    env = gym.make("Parafoil9DOF-LandingZone-v0")
    env.reset(seed=0)
    for _ in range(50):
        _, r, _, _, info = env.step(env.action_space.sample())
        assert r == pytest.approx(sum(v for k, v in info.items() if k.startswith("reward_")))


def test_the_glide_term_telescopes_to_the_change_of_the_predicted_miss():
    """Off by default; weighted 1 its sum over an episode is the predicted miss's reduction / 10 m."""
    from parafoil_env.envs.tasks.landing import predicted_miss

    env = gym.make("Parafoil9DOF-LandingZone-v0", reward_weights={"glide": 1.0}, wind_speed=(3.0, 3.0))
    _, info = env.reset(seed=1)
    assert gym.make("Parafoil9DOF-LandingZone-v0").unwrapped.engine.weights["glide"] == 0.0
    total, first, term = 0.0, predicted_miss(info["state"], 0.0, 0.0), False
    while not term:
        _, _, term, trunc, info = env.step(np.array([-1.0, 0.1]))
        total += info["reward_glide"]
        assert not trunc
    assert total == pytest.approx((first - predicted_miss(info["state"], 0.0, 0.0)) / 10.0, rel=1e-9)
    # at touchdown the joint is a few metres above the ground: the prediction is the miss within metres
    assert predicted_miss(info["state"], 0.0, 0.0) == pytest.approx(info["distance_m"], abs=5.0)


def test_the_precision_term_is_the_square_root_of_the_heading_term():
    """Off by default; -sqrt(|error| / pi) per step (the info's terms are weighted): the heading term's
    -|error| / pi, steeper near zero (at 5 deg of error 0.17 against 0.028)."""
    env = gym.make("Parafoil9DOF-Heading-v0", reward_weights={"precision": 2.0})
    assert gym.make("Parafoil9DOF-Heading-v0").unwrapped.engine.weights["precision"] == 0.0
    env.reset(seed=4)
    for k in range(300):
        _, reward, _, _, info = env.step(np.array([-1.0, 0.5 if k < 100 else 0.0]))
        error = abs(math.radians(info["heading_error_deg"]))
        assert info["reward_precision"] == pytest.approx(-2.0 * math.sqrt(error / math.pi))
        assert info["reward_precision"] == pytest.approx(-2.0 * math.sqrt(-info["reward_heading"]))
        assert reward == pytest.approx(info["reward_heading"] + info["reward_effort"] + info["reward_precision"])


def test_the_landing_precision_term_is_the_square_root_of_the_miss_term_at_touchdown():
    """Off by default; weighted 3, 0 in flight and -3 sqrt(distance / success radius) at touchdown."""
    env = gym.make("Parafoil9DOF-LandingZone-v0", reward_weights={"precision": 3.0})
    assert gym.make("Parafoil9DOF-LandingZone-v0").unwrapped.engine.weights["precision"] == 0.0
    env.reset(seed=2)
    term = False
    while not term:
        _, _, term, trunc, info = env.step(np.array([-1.0, 0.1]))
        assert not trunc
        if not term:
            assert info["reward_precision"] == 0.0
    assert info["reward_precision"] == pytest.approx(-3.0 * math.sqrt(info["distance_m"] / 50.0), rel=1e-12)
    assert info["reward_precision"] == pytest.approx(-3.0 * math.sqrt(-info["reward_miss"] / 10.0), rel=1e-12)


def test_steady_wind_carries_the_glide():
    """Zero action in a steady wind: same air-relative motion, ground track shifted by wind x time."""
    sims = []
    for wind in ((0.0, 0.0, 0.0), (3.0, -2.0, 0.0)):
        sim = Simulator(1)
        sim.reset_row(0, np.random.default_rng(0), 500.0, 0.3, wind=wind)
        for _ in range(500):
            sim.advance(np.zeros((1, 2)))
        sims.append(sim)
    shift = sims[1].X[0, :2] - sims[0].X[0, :2]
    assert shift == pytest.approx([30.0, -20.0], abs=1e-6)
    assert np.allclose(sims[1].X[0, 3:15], sims[0].X[0, 3:15], atol=1e-9)


def test_dryden_turbulence_has_the_handbook_intensity():
    w20, height, speed, dt = 6.0, 150.0, 10.0, 0.02
    sigma_u, sigma_w, l_u, l_w = dryden_scales(height, w20)
    assert sigma_w == pytest.approx(0.6) and l_w == pytest.approx(150.0)
    state = np.zeros(5)
    noise = np.random.default_rng(4).standard_normal((400_000, 3))
    samples = np.array([dryden_step(state, n, speed, height, w20, dt) for n in noise])[20_000:]
    assert samples.std(axis=0) == pytest.approx([sigma_u, sigma_u, sigma_w], rel=0.12)


def test_turbulence_range_is_drawn_per_episode_and_a_fixed_intensity_draws_nothing():
    ranged = gym.make_vec("Parafoil9DOF-Heading-v0", num_envs=64, turbulence_w20=(2.0, 9.0))
    ranged.reset(seed=3)
    w20 = ranged.unwrapped.engine.sim.W20
    assert np.all((w20 >= 2.0) & (w20 <= 9.0)) and np.unique(w20).size == 64
    fixed, plain = (gym.make_vec("Parafoil9DOF-LandingZone-v0", num_envs=4, turbulence_w20=w)
                    for w in (6.0, (6.0, 6.0)))
    fixed.reset(seed=5)
    plain.reset(seed=5)
    assert np.array_equal(fixed.unwrapped.engine.sim.X, plain.unwrapped.engine.sim.X)    # same scenarios
    for bad in ((3.0, 1.0), (-1.0, 2.0), "strong", (1.0, float("nan"))):
        with pytest.raises(ValueError, match="turbulence_w20"):
            gym.make_vec("Parafoil9DOF-Heading-v0", num_envs=2, turbulence_w20=bad)


def test_a_condition_mix_draws_one_whole_condition_per_episode():
    """`condition_mix`: each episode takes one entry's wind range, turbulence and plant together (so calm air
    with the nominal plant happens, which the ranges drawn independently never give); one entry is the
    plain keywords to the last digit; the keywords beside a mix, or a malformed mix, are refused."""
    mix = [{}, {"wind_speed": (2.0, 5.0), "turbulence_w20": 7.7},
           {"domain_randomization": {"payload_mass": (110.0, 160.0)}}]
    env = gym.make_vec("Parafoil9DOF-Heading-v0", num_envs=300, condition_mix=mix)
    env.reset(seed=2)
    sim = env.unwrapped.engine.sim
    speed = np.linalg.norm(sim.W, axis=1)
    mass = np.array([m.params.payload_mass for m in sim.row_models])
    nominal_mass = sim.model.params.payload_mass
    calm, windy, heavy = (speed == 0) & (sim.W20 == 0), (speed >= 2.0) & (sim.W20 == 7.7), mass != nominal_mass
    assert np.all(calm | windy) and not np.any(windy & heavy)         # the gusts never come with another plant
    assert np.all(speed[windy] <= 5.0) and np.all((mass[heavy] >= 110.0) & (mass[heavy] <= 160.0))
    shares = np.array([(calm & ~heavy).sum(), windy.sum(), heavy.sum()]) / 300
    assert np.all(np.abs(shares - 1 / 3) < 0.1)                       # each entry as likely
    single, plain = (gym.make_vec("Parafoil9DOF-Heading-v0", num_envs=4, frame_skip=5, **kw)
                     for kw in ({"condition_mix": [mix[1]]}, mix[1]))
    actions = np.random.default_rng(0).uniform(-1, 1, (40, 4, 2))
    for e in (single, plain):
        e.reset(seed=9)
        for a in actions:
            e.step(a)
    assert np.array_equal(single.unwrapped.engine.sim.X, plain.unwrapped.engine.sim.X)
    for bad, match in (({"condition_mix": mix, "wind_speed": (0.0, 1.0)}, "inside its entries"),
                       ({"condition_mix": mix, "turbulence_w20": 3.0}, "inside its entries"),
                       ({"condition_mix": []}, "non-empty list"), ({"condition_mix": {"wind_speed": (0, 1)}}, "list"),
                       ({"condition_mix": [{"wind": (0, 1)}]}, "keys from"),
                       ({"condition_mix": [{"wind_speed": (3.0, 1.0)}]}, "wind_speed"),
                       ({"condition_mix": [{"turbulence_w20": -1.0}]}, "turbulence_w20")):
        with pytest.raises(ValueError, match=match):
            gym.make_vec("Parafoil9DOF-Heading-v0", num_envs=2, **bad)


def test_the_observed_air_data_are_relative_to_the_air_asked_for():
    """air_data: "local", the local air (steady wind plus gusts): the canopy weathervanes into it, so in
    turbulence those angles stay near the glide's while the angles to the steady wind ("steady") carry the
    gusts; "estimated", the sensors' low-passed estimate of the steady wind, the analytic controllers' own
    estimate, carries the gusts too. Without turbulence all three are the same."""
    from baselines.policies import NDIHeadingPolicy

    def air_data(kind, w20, steps=60):
        env = gym.make_vec("Parafoil9DOF-Heading-v0", num_envs=8, frame_skip=5, wind_speed=(0.0, 8.0),
                           turbulence_w20=w20, air_data=kind)
        ndi = NDIHeadingPolicy(env, wind="estimated")
        obs, _ = env.reset(seed=11)
        rows = []
        for _ in range(steps):
            ndi.predict(obs)                         # updates its wind estimate from the sensors
            if kind == "estimated":
                assert np.array_equal(env.unwrapped.engine.wind_estimator.estimate, ndi.estimator.estimate)
            obs, *_ = env.step(np.zeros((8, 2), dtype=np.float32))
            rows.append(obs[:, 5:8].copy())          # alpha_p, beta_p, airspeed
        return np.array(rows)

    kinds = ("steady", "local", "estimated")
    calm = [air_data(kind, 0.0) for kind in kinds]
    assert np.array_equal(calm[0], calm[1]) and np.array_equal(calm[0], calm[2])
    steady, local, estimated = (air_data(kind, 15.4) for kind in kinds)
    spread = lambda a: a[10:].std(axis=(0, 1))                             # noqa: E731
    assert np.all(spread(local)[:2] < 0.5 * spread(steady)[:2])            # alpha and beta
    assert np.all(spread(local)[:2] < 0.5 * spread(estimated)[:2])
    assert not np.allclose(steady, estimated)
    with pytest.raises(ValueError, match="air_data"):
        gym.make_vec("Parafoil9DOF-Heading-v0", num_envs=2, air_data="gps")


def test_pickle_round_trip_continues_identically():
    env = gym.make("Parafoil9DOF-HeightLoss-v0")
    env.reset(seed=5)
    for _ in range(10):
        env.step(np.array([0.0, 0.5], dtype=np.float32))
    clone = pickle.loads(pickle.dumps(env))
    a = np.array([0.2, -0.3], dtype=np.float32)
    assert np.array_equal(env.step(a)[0], clone.step(a)[0])


def test_async_vector_env_runs():
    vec = gym.vector.AsyncVectorEnv([lambda: gym.make("parafoil_env:Parafoil9DOF-Heading-v0")] * 2)   # any start method
    obs, _ = vec.reset(seed=0)
    obs, *_ = vec.step(np.zeros((2, 2), dtype=np.float32))
    vec.close()
    assert obs.shape == (2, 15) and np.isfinite(obs).all()


def test_sb3_vec_env_adapter():
    from stable_baselines3.common.vec_env import VecEnv

    from parafoil_env.envs.sb3 import ParafoilSB3VecEnv

    venv = ParafoilSB3VecEnv("Parafoil9DOF-HeightLoss-v0", num_envs=4, max_episode_seconds=1.0)
    assert isinstance(venv, VecEnv)
    venv.seed(11)
    first = venv.reset()
    scalar = gym.make("Parafoil9DOF-HeightLoss-v0", max_episode_seconds=1.0)
    assert np.array_equal(first[2], scalar.reset(seed=13)[0])
    for _ in range(50):
        obs, rew, done, infos = venv.step(np.zeros((4, 2)))
    assert done.all() and all(info["TimeLimit.truncated"] for info in infos)
    assert all("terminal_observation" in info for info in infos)


def test_rgb_render_and_video(tmp_path):
    env = gym.make("Parafoil9DOF-LandingZone-v0", render_mode="rgb_array", max_episode_seconds=0.2)
    env.reset(seed=0)
    env.step(env.action_space.sample())
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3 and frame.std() > 0
    pytest.importorskip("moviepy")
    video = gym.wrappers.RecordVideo(gym.make("Parafoil9DOF-Heading-v0", render_mode="rgb_array",
                                              max_episode_seconds=0.2), str(tmp_path / "video"), disable_logger=True)
    video.reset(seed=0)
    done = False
    while not done:
        _, _, term, trunc, _ = video.step(video.action_space.sample())
        done = term or trunc
    video.close()
    assert list((tmp_path / "video").glob("*.mp4"))


def test_heading_command_changes_every_15_to_30_s():
    env = gym.make("Parafoil9DOF-Heading-v0", frame_skip=5).unwrapped
    env.reset(seed=1)
    commands = []
    for _ in range(1500):          # 150 s
        commands.append(env.step(np.zeros(2, dtype=np.float32))[4]["heading_command_deg"])
    changes = np.flatnonzero(np.abs(np.diff(commands)) > 1e-9)
    gaps = np.diff(changes) * 0.1
    assert 4 <= changes.size <= 10 and gaps.min() >= 15.0 - 1e-6 and gaps.max() <= 30.0 + 1e-6
    assert math.isclose(env.engine.dt, 0.1)


def test_sb3_subproc_vec_env_runs():
    from stable_baselines3.common.vec_env import SubprocVecEnv

    venv = SubprocVecEnv([lambda: gym.make("parafoil_env:Parafoil9DOF-LandingZone-v0")] * 2)   # imports in the child
    venv.seed(0)
    obs = venv.reset()
    obs, rewards, dones, infos = venv.step(np.zeros((2, 2), dtype=np.float32))
    venv.close()
    assert obs.shape == (2, 18) and np.isfinite(rewards).all() and "state" in infos[0]
