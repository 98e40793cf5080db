"""The warm start (agents/warm_start.py): behaviour cloning with DAgger of an analytic law into PPO."""

import json

import numpy as np
import pytest

from agents.training import train
from agents.warm_start import discounted_returns

ENV_ID = "Parafoil9DOF-Heading-v0"
LAW = "NDI + pumped turns"


def test_discounted_returns_restart_after_each_done():
    rewards = np.ones((4, 2))
    dones = np.zeros((4, 2))
    dones[1, 0] = 1.0                                  # row 0's episode ends at step 1
    returns = discounted_returns(rewards, dones, 0.5)
    np.testing.assert_allclose(returns[:, 0], [1.5, 1.0, 1.5, 1.0])
    np.testing.assert_allclose(returns[:, 1], [1.875, 1.75, 1.5, 1.0])


def test_a_warm_start_teaches_the_policy_the_law_on_the_states_it_reaches(tmp_path):
    settings = {"law": LAW, "rounds": 3, "steps": 200, "epochs": 100}
    run = train("ppo", ENV_ID, timesteps=0, n_envs=8, overrides={"warm_start": settings}, output=tmp_path,
                progress_bar=False)
    record = json.loads((run / "warm_start.json").read_text())
    rounds = record["rounds"]
    assert record["env_steps"] == 3 * 200 * 8 and [r["flown_by"] for r in rounds] == ["law", "policy", "policy"]
    untrained, taught = rounds[0]["action_gap_before_fit"], rounds[-1]["action_gap_before_fit"]
    assert taught < 0.5 * untrained, rounds               # on its own states, after two fits
    assert rounds[-1]["actor_mse"] < rounds[0]["actor_mse"]


@pytest.mark.parametrize(("algo", "settings", "backend", "message"), [
    ("sac", {}, "sb3", "teaches a plain PPO policy"),
    ("ppo_residual", {}, "sb3", "teaches a plain PPO policy"),
    ("ppo", {"rouns": 2}, "sb3", "must be a mapping"),
    ("ppo", {"steps": 50}, "sb3", "must exceed"),
    ("ppo", {"epochs": 0}, "sb3", "positive integer"),
    ("ppo", {}, "sbx", "needs the sb3 backend"),
])
def test_bad_warm_start_settings_are_refused(algo, settings, backend, message):
    from agents.warm_start import validate_warm_start

    with pytest.raises(ValueError, match=message):
        validate_warm_start(settings, algo, backend)


def test_an_unknown_law_is_refused(tmp_path):
    with pytest.raises(ValueError, match="is none of the stronger analytic laws"):
        train("ppo", ENV_ID, timesteps=0, n_envs=2, output=tmp_path, progress_bar=False,
              overrides={"warm_start": {"law": "NDI (paper)", "steps": 101, "rounds": 1, "epochs": 1}})


def test_the_quick_benchmark_cuts_the_shipped_warm_start_to_one_short_round():
    from agents.benchmark import quick_warm_start
    from agents.training import load_hyperparams

    shipped = load_hyperparams("ppo", ENV_ID)["warm_start"]
    assert shipped["law"] == LAW
    assert quick_warm_start("ppo", ENV_ID) == {"warm_start": {"law": LAW, "rounds": 1, "steps": 101, "epochs": 1}}
    assert quick_warm_start("sac", ENV_ID) == {} == quick_warm_start("ppo_yawrate", ENV_ID)
