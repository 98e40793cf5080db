"""The falling ceiling on PPO's exploration noise (agents/exploration.py)."""

import csv

import numpy as np
import pytest
from stable_baselines3 import PPO

from agents.training import train

HEADING = "Parafoil9DOF-Heading-v0"
TINY = {"n_steps": 64, "batch_size": 64, "n_epochs": 1, "policy_kwargs": {"log_std_init": -1.0}, "warm_start": None}


def test_the_noise_cap_falls_linearly_over_the_run_and_holds_the_policy_below_it(tmp_path):
    runs = {}
    for name, extra in (("plain", {}), ("capped", {"exploration_noise": {"final_log_std": -3.0}})):
        runs[name] = train("ppo", HEADING, timesteps=4 * 2 * 64, n_envs=2, seed=0, output=tmp_path / name,
                           progress_bar=False, overrides={**TINY, **extra})
    caps = [float(r["train/log_std_cap"]) for r in csv.DictReader(open(runs["capped"] / "progress.csv"))
            if r.get("train/log_std_cap")]
    # one cap per rollout, progress remaining 1, 3/4, 2/4, 1/4: from log_std_init towards final_log_std
    assert caps == pytest.approx([-1.0, -1.5, -2.0, -2.5], abs=1e-12)
    log_std = {name: PPO.load(run / "final_model.zip").policy.log_std.detach().numpy() for name, run in runs.items()}
    # the last rollout was flown at the last cap; one update (Adam, a step of about 3e-4 per minibatch) after it
    assert np.all(log_std["capped"] < -2.5 + 0.01)
    assert np.all(log_std["plain"] > -1.1)          # without the cap the noise stays where it began


@pytest.mark.parametrize("settings, algo, extra, match", [
    ({"final_log_std": -2.0}, "sac", {"learning_starts": 10}, "not sac's"),
    ({"final_log_std": -2.0}, "ppo", {"backend": "sbx", "warm_start": None}, "backend 'sbx'"),
    ({"final_log_std": 0.0}, "ppo", {}, "at most log_std_init"),
    ({"final_log_std": float("nan")}, "ppo", {}, "finite final_log_std"),
    ({"final": -2.0}, "ppo", {}, "final_log_std: f"),
    ({"final_log_std": -2.0}, "ppo", {"use_sde": True}, "use_sde"),
])
def test_bad_noise_schedules_are_refused(tmp_path, settings, algo, extra, match):
    extra = dict(extra)
    backend = extra.pop("backend", "sb3")
    with pytest.raises(ValueError, match=match):
        train(algo, HEADING, timesteps=10, output=tmp_path / "run", progress_bar=False, backend=backend,
              overrides={**TINY, **extra, "exploration_noise": settings})
