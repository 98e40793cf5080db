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
             "overrides": {"features": ["touchdown"], "action_rate_penalty": 0.1, "n_steps": 64, "batch_size": 64}}
    full = train("ppo_residual", LANDING, timesteps=512, seed=2, output=tmp_path / "full", checkpoint_freq=256, **short)
    part = train("ppo_residual", LANDING, timesteps=512, seed=2, output=tmp_path / "part", checkpoint_freq=256, **short)
    resumed = train("ppo_residual", LANDING, timesteps=512, seed=2, output=tmp_path / "part", checkpoint_freq=10**6,
                    resume=part / "checkpoints" / "rl_model_256_steps.zip", **short)
    a = PPO.load(full / "final_model.zip").policy.state_dict()
    b = PPO.load(resumed / "final_model.zip").policy.state_dict()
    c = PPO.load(part / "checkpoints" / "rl_model_256_steps.zip").policy.state_dict()
    assert all(torch.equal(a[k], b[k]) for k in a)
    assert not all(torch.equal(a[k], c[k]) for k in a)          # it trained after the checkpoint
    assert PPO.load(full / "final_model.zip").observation_space.shape == (22,)     # 18 + reference 2 + features 2
