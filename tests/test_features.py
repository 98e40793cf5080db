"""Observation features computed by the agents from the task's observation (agents/features.py)."""

import math

import gymnasium as gym
import numpy as np
import pytest

import parafoil_env  # noqa: F401
from agents.benchmark import controller_for
from agents.evaluation import evaluate
from agents.features import Features
from agents.training import train
from parafoil_env.envs.tasks.landing import predicted_miss

LANDING = "Parafoil9DOF-LandingZone-v0"


def test_the_touchdown_feature_is_the_glide_terms_prediction_in_the_heading_frame():
    features = Features(LANDING, ["touchdown"])
    env = gym.make_vec(LANDING, num_envs=4, frame_skip=5, wind_speed=(2.0, 6.0), turbulence_w20=7.7,
                       start_height=(150.0, 300.0))
    obs, info = env.reset(seed=3)
    checked = 0
    for k in range(60):
        augmented = features(obs)
        assert augmented.shape == (4, obs.shape[1] + 2) and augmented.dtype == np.float32
        assert np.array_equal(augmented[:, :-2], obs)
        for i, x in enumerate(info["state"]):
            t_go = -x[2] / max(x[17], 0.5)
            north, east = -(x[0] + x[15] * t_go), -(x[1] + x[16] * t_go)      # target (origin) minus touchdown
            forward = math.cos(x[8]) * north + math.sin(x[8]) * east
            right = -math.sin(x[8]) * north + math.cos(x[8]) * east
            # clipped as every observation entry is: at +/- 5 x 200 m
            assert augmented[i, -2:] * 200.0 == pytest.approx(np.clip([forward, right], -1000, 1000), abs=0.05)
            if max(abs(forward), abs(right)) < 1000.0:
                assert np.hypot(*augmented[i, -2:]) * 200.0 == pytest.approx(predicted_miss(x, 0.0, 0.0), abs=0.05)
                checked += 1
        obs, _, term, trunc, info = env.step(np.tile([-1.0, 0.1 if k < 30 else -0.2], (4, 1)))
        assert not (term | trunc).any()
    assert checked > 150        # most rows within the clip
    assert features.space(env.single_observation_space).shape == (obs.shape[1] + 2,)


def test_unknown_or_foreign_features_are_refused():
    with pytest.raises(ValueError, match="unknown observation feature 'wind'"):
        Features(LANDING, ["wind"])
    with pytest.raises(ValueError, match="landing_zone task's observation"):
        Features("Parafoil9DOF-Heading-v0", ["touchdown"])
    assert not Features(LANDING)


def test_an_agent_trained_with_features_is_evaluated_with_them(tmp_path):
    run = train("ppo", LANDING, timesteps=256, n_envs=2, output=tmp_path / "ppo", progress_bar=False,
                overrides={"features": ["touchdown"], "n_steps": 64, "batch_size": 64})
    make = controller_for("ppo", LANDING, run / "final_model.zip", run / "vecnormalize.pkl")
    assert make(None).features.names == ("touchdown",)
    assert make(None).model.observation_space.shape == (20,)
    rows = evaluate(LANDING, make, "nominal", 2, 0)
    assert len(rows) == 2 and all(np.isfinite(r["miss_m"]) for r in rows)


def test_a_residual_run_with_features_checkpoints_and_resumes_exactly(tmp_path):
    """The wrappers (the reference's action, the features, the action-rate penalty) pickle with a
    checkpoint and resume exactly."""
    import torch
    from stable_baselines3 import PPO

    short = {"n_envs": 2, "progress_bar": False,
             "overrides": {"features": ["touchdown", "previous_observation"], "action_rate_penalty": 0.1,
                           "n_steps": 64, "batch_size": 64}}
    full = train("ppo_residual", LANDING, timesteps=512, seed=2, output=tmp_path / "full", checkpoint_freq=256, **short)
    part = train("ppo_residual", LANDING, timesteps=512, seed=2, output=tmp_path / "part", checkpoint_freq=256, **short)
    resumed = train("ppo_residual", LANDING, timesteps=512, seed=2, output=tmp_path / "part", checkpoint_freq=10**6,
                    resume=part / "checkpoints" / "rl_model_256_steps.zip", **short)
    a = PPO.load(full / "final_model.zip").policy.state_dict()
    b = PPO.load(resumed / "final_model.zip").policy.state_dict()
    c = PPO.load(part / "checkpoints" / "rl_model_256_steps.zip").policy.state_dict()
    assert all(torch.equal(a[k], b[k]) for k in a)
    assert not all(torch.equal(a[k], c[k]) for k in a)          # it trained after the checkpoint
    # 18 + reference 2 + touchdown 2 + the previous observation (18 + reference 2)
    assert PPO.load(full / "final_model.zip").observation_space.shape == (42,)


HEADING = "Parafoil9DOF-Heading-v0"


def test_the_previous_action_feature_is_the_last_clipped_action_cleared_when_an_episode_begins():
    from agents.training import make_venv

    venv = make_venv(HEADING, 2, {"frame_skip": 5, "max_episode_steps": 3}, seed=0, features=["previous_action"])
    obs = venv.reset()
    assert obs.shape == (2, venv.observation_space.shape[0]) and np.array_equal(obs[:, -2:], np.zeros((2, 2)))
    actions = [np.array([[0.5, -0.25], [1.5, -2.0]]), np.array([[-0.1, 0.3], [0.2, 0.9]]),
               np.array([[0.7, 0.7], [-0.6, 0.4]])]
    for k, action in enumerate(actions):
        venv.step_async(action)
        obs, _, dones, infos = venv.step_wait()
        if k < 2:
            assert not dones.any()
            np.testing.assert_array_equal(obs[:, -2:], np.clip(action, -1, 1).astype(np.float32))
    assert dones.all()                                   # truncated after 3 steps
    for i in range(2):                                   # the episode's last action, then a new episode's zeros
        np.testing.assert_array_equal(infos[i]["terminal_observation"][-2:], action[i].astype(np.float32))
        assert infos[i]["terminal_observation"].shape == obs.shape[1:]
    np.testing.assert_array_equal(obs[:, -2:], np.zeros((2, 2)))


def test_an_agent_with_the_previous_action_is_evaluated_with_its_own_actions(tmp_path):
    run = train("sac", HEADING, timesteps=300, n_envs=2, output=tmp_path / "sac", progress_bar=False,
                overrides={"features": ["previous_action"], "learning_starts": 100, "eval_freq": 10_000})
    agent = controller_for("sac", HEADING, run / "final_model.zip", run / "vecnormalize.pkl")(None)
    assert agent.model.observation_space.shape[0] == gym.make(HEADING).observation_space.shape[0] + 2
    env = gym.make_vec(HEADING, num_envs=3, frame_skip=5)
    obs, _ = env.reset(seed=1)
    start = np.ones(3, dtype=bool)
    first, _ = agent.predict(obs, episode_start=start)
    again, _ = agent.predict(obs, episode_start=start)
    np.testing.assert_array_equal(first, again)          # an episode's start forgets the previous actions
    then, _ = agent.predict(obs, episode_start=~start)   # the same observation after its own first action
    assert not np.allclose(first, then)
    # the same inputs as the training env: its previous action appended (zeros at the start)
    inputs = agent.features(obs, first)
    np.testing.assert_array_equal(inputs[:, -2:], np.clip(first, -1, 1))
    rows = evaluate(HEADING, controller_for("sac", HEADING, run / "final_model.zip", run / "vecnormalize.pkl"),
                    "nominal", 2, 0)
    assert len(rows) == 2 and all(np.isfinite(r["heading_rms_deg"]) for r in rows)


def test_the_previous_observation_feature_is_the_step_befores_and_an_episodes_first_at_its_start():
    from agents.training import make_venv

    venv = make_venv(HEADING, 2, {"frame_skip": 5, "max_episode_steps": 3}, seed=0, features=["previous_observation"])
    n = gym.make(HEADING).observation_space.shape[0]
    assert venv.observation_space.shape == (2 * n,)
    obs = venv.reset()
    np.testing.assert_array_equal(obs[:, n:], obs[:, :n])          # nothing before the first observation
    for k in range(3):
        before = obs[:, :n]
        venv.step_async(np.array([[0.5, -0.5], [0.0, 1.0]]))
        obs, _, dones, infos = venv.step_wait()
        if k < 2:
            assert not dones.any() and not np.array_equal(obs[:, :n], before)
            np.testing.assert_array_equal(obs[:, n:], before)
    assert dones.all()                                   # truncated after 3 steps: the episode's last two, then
    for i in range(2):                                   # the new episode's first observation twice
        np.testing.assert_array_equal(infos[i]["terminal_observation"][n:], before[i])
    np.testing.assert_array_equal(obs[:, n:], obs[:, :n])


def test_an_agent_with_the_previous_observation_sees_what_its_training_env_showed(tmp_path):
    run = train("ppo", HEADING, timesteps=128, n_envs=2, output=tmp_path / "ppo", progress_bar=False,
                overrides={"features": ["previous_observation"], "n_steps": 64, "batch_size": 64, "warm_start": None})
    agent = controller_for("ppo", HEADING, run / "final_model.zip", run / "vecnormalize.pkl")(None)
    seen = []
    predict = agent.model.predict
    agent.model.predict = lambda block, deterministic: (seen.append(block.copy()), predict(block, deterministic))[1]
    from agents.training import make_venv

    venv = make_venv(HEADING, 3, {"frame_skip": 5, "max_episode_steps": 4}, seed=5, features=["previous_observation"])
    n = venv.observation_space.shape[0] // 2
    shown, start = venv.reset(), np.ones(3, dtype=bool)
    for _ in range(6):                                  # across an episode's end (after 4 steps)
        action, _ = agent.predict(shown[:, :n], episode_start=start)
        np.testing.assert_array_equal(seen[-1][:3], agent.norm.normalize_obs(shown).astype(np.float32))
        venv.step_async(action)
        shown, _, start, _ = venv.step_wait()
    assert seen[4][:3].tolist() != seen[5][:3].tolist()


def test_a_remembering_feature_without_its_memory_is_refused():
    obs = np.zeros((3, gym.make(HEADING).observation_space.shape[0]), dtype=np.float32)
    with pytest.raises(ValueError, match="needs the agent's previous observations"):
        Features(HEADING, ["previous_observation"])(obs)
    with pytest.raises(ValueError, match="needs the agent's previous actions"):
        Features(HEADING, ["previous_action"])(obs)
    with pytest.raises(ValueError, match=r"shaped \(2, 15\), not \(3, 15\)"):
        Features(HEADING, ["previous_observation"])(obs, previous_observation=obs[:2])
