"""The training-only action-rate penalty (agents/shaping.py)."""

import numpy as np
import pytest

from agents.shaping import ActionRatePenalty
from parafoil_env.envs.sb3 import ParafoilSB3VecEnv

LANDING = "Parafoil9DOF-LandingZone-v0"


def _venv():
    venv = ParafoilSB3VecEnv(LANDING, num_envs=3, frame_skip=5, start_height=(15.0, 30.0))
    venv.seed(4)
    return venv


def test_the_penalty_is_the_actions_change_and_nothing_on_an_episodes_first_step():
    plain, shaped = _venv(), ActionRatePenalty(_venv(), 0.3)
    plain.reset()
    shaped.reset()
    rng = np.random.default_rng(0)
    previous = np.full((3, 2), np.nan)
    ended = 0
    for k in range(300):
        actions = rng.uniform(-1.4, 1.4, (3, 2)).astype(np.float32)      # beyond the box: clipped
        _, r_plain, d_plain, _ = plain.step(actions)
        _, r_shaped, d_shaped, _ = shaped.step(actions)
        assert np.array_equal(d_plain, d_shaped)
        applied = np.clip(actions.astype(np.float64), -1.0, 1.0)
        expected = 0.3 * np.nan_to_num(np.abs(applied - previous).sum(axis=1) / 2.0)
        if k == 0:
            assert np.array_equal(r_plain, r_shaped)
        assert r_plain - r_shaped == pytest.approx(expected, abs=1e-5)
        previous = applied.copy()
        previous[d_plain] = np.nan
        ended += int(d_plain.sum())
    assert ended >= 6                  # several episodes ended: their successors' first steps are free
    assert (r_plain - r_shaped).max() > 0.1


def test_a_bad_penalty_weight_is_refused():
    for weight in (-0.1, float("nan")):
        with pytest.raises(ValueError, match="action_rate_penalty"):
            ActionRatePenalty(_venv(), weight)


def test_a_run_with_the_penalty_evaluates_through_the_same_wrappers_at_weight_0(tmp_path):
    """The training env pays the penalty; the EvalCallback's env (the same wrappers, weight 0) does not."""
    from agents.training import make_venv, train

    run = train("ppo", "Parafoil9DOF-Heading-v0", timesteps=256, n_envs=2, output=tmp_path / "run", progress_bar=False,
                overrides={"action_rate_penalty": 0.5, "n_steps": 64, "batch_size": 64, "eval_freq": 128,
                           "n_eval_episodes": 1, "warm_start": None})
    evaluations = np.load(run / "evaluations.npz")
    assert evaluations["results"].shape == (2, 1)
    venv = make_venv("Parafoil9DOF-Heading-v0", 2, {"frame_skip": 5}, 0, action_rate_penalty=0.0)
    assert venv.venv.weight == 0.0
