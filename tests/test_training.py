"""Training and the benchmark on tiny budgets (no timing, no learning claims)."""

import copy
import csv
import json
import math
import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml

from agents import benchmark
from agents.evaluation import CHUNK, evaluate, make_eval_env
from agents.training import load_hyperparams, load_model, train
from baselines.policies import NDIHeadingPolicy
from parafoil_env.envs.tasks.heading import min_time_error

# SAC on a tiny budget: gradient steps from step 100, one per step on small batches (the file's 4 of 256
# made these tests a minute each; what they check does not depend on either)
TINY_SAC = {"learning_starts": 100, "gradient_steps": 1, "batch_size": 64}


def test_unknown_algorithm_env_and_bad_file_give_clear_errors(tmp_path):
    for args, message in ((["--algo", "dqn"], "invalid choice"), (["--algo", "ppo", "--env", "CartPole-v1"],
                                                                  "unknown env id")):
        proc = subprocess.run([sys.executable, "train.py", *args], capture_output=True, text=True)
        assert proc.returncode == 2 and message in proc.stderr
    bad = tmp_path / "bad.yml"
    bad.write_text("Parafoil9DOF-Heading-v0: [unclosed\n")
    with pytest.raises(ValueError, match="malformed"):
        load_hyperparams("ppo", "Parafoil9DOF-Heading-v0", bad)
    bad.write_text("Parafoil9DOF-Heading-v0: {n_envs: two}\n")
    with pytest.raises(ValueError, match="n_envs"):
        load_hyperparams("ppo", "Parafoil9DOF-Heading-v0", bad)
    bad.write_text("Parafoil9DOF-Heading-v0: {not_a_ppo_argument: 1}\n")
    with pytest.raises(ValueError, match="not_a_ppo_argument"):
        train("ppo", timesteps=64, hyperparams=bad, output=tmp_path / "run", progress_bar=False)


def test_train_on_conditions_trains_on_the_benchmarks_conditions_and_a_bad_name_is_refused(tmp_path):
    """`train_on: conditions`: the env's `condition_mix` is the benchmark's four conditions, in the run's
    config.yml (the record of what it trained on); `benchmark` keeps the independent ranges."""
    from agents.evaluation import CONDITIONS, TRAINING_MIX

    file = tmp_path / "conditions.yml"
    file.write_text("Parafoil9DOF-Heading-v0: {base: ppo, train_on: conditions, n_envs: 4, n_steps: 16, "
                    "batch_size: 32, n_eval_episodes: 1, warm_start: null}\n")
    run = train("ppo", timesteps=64, hyperparams=file, output=tmp_path / "run", progress_bar=False)
    env_kwargs = yaml.safe_load((run / "config.yml").read_text())["hyperparameters"]["env_kwargs"]
    assert env_kwargs["condition_mix"] == json.loads(json.dumps(list(CONDITIONS.values())))
    assert not set(TRAINING_MIX) & set(env_kwargs)
    file.write_text("Parafoil9DOF-Heading-v0: {base: ppo, train_on: mismatch}\n")
    with pytest.raises(ValueError, match="train_on must be one of"):
        train("ppo", timesteps=64, hyperparams=file, output=tmp_path / "bad", progress_bar=False)


def test_an_entry_based_on_another_algorithms_takes_its_settings_under_its_own(tmp_path):
    heading = "Parafoil9DOF-Heading-v0"
    hybrid, plain = load_hyperparams("ppo_yawrate", heading), load_hyperparams("ppo", heading)
    own = ("yaw_rate_max_deg", "n_timesteps", "train_on", "warm_start")
    assert {k: v for k, v in hybrid.items() if k not in own} == {k: v for k, v in plain.items() if k not in own}
    assert hybrid["yaw_rate_max_deg"] == 15.0 and hybrid["n_timesteps"] == 3000000 != plain["n_timesteps"]
    assert hybrid["train_on"] == "benchmark" != plain["train_on"]
    assert hybrid["warm_start"] is None and plain["warm_start"]["law"] == "NDI + pumped turns"   # brakes, not yaw rates
    bad = tmp_path / "bad.yml"
    bad.write_text(f"{heading}: {{base: dqn}}\n")
    with pytest.raises(ValueError, match="base must be one of"):
        load_hyperparams("ppo", heading, bad)


def test_a_linear_learning_rate_falls_to_zero_over_the_run_and_loads_with_the_model(tmp_path):
    from stable_baselines3 import PPO

    tiny = {"n_steps": 64, "batch_size": 64, "n_epochs": 1, "learning_rate": "lin_1e-3", "warm_start": None}
    run = train("ppo", timesteps=4 * 2 * 64, n_envs=2, output=tmp_path / "run", progress_bar=False, overrides=tiny)
    rates = [float(r["train/learning_rate"]) for r in csv.DictReader(open(run / "progress.csv"))
             if r.get("train/learning_rate")]
    # each update's rate, progress remaining 3/4, 2/4, 1/4 (SB3 writes a row before the next rollout: the
    # last update's, at 0, is not written)
    assert rates == pytest.approx([7.5e-4, 5e-4, 2.5e-4], abs=1e-12)
    model = PPO.load(run / "final_model.zip")
    assert model.lr_schedule(1.0) == pytest.approx(1e-3) and model.lr_schedule(0.0) == 0.0
    with pytest.raises(ValueError, match="'lin_<start>'"):
        train("ppo", timesteps=64, output=tmp_path / "bad", progress_bar=False, overrides={"clip_range": "lin_x"})


def test_a_diverging_run_stops_with_a_clear_message(tmp_path):
    """A learning rate of 1e6 makes PPO's network NaN within a few updates: train.py says the training
    diverged, at which step, and where its last checkpoint is (exit 1, no usage message)."""
    hyper = tmp_path / "diverging.yml"
    hyper.write_text("Parafoil9DOF-Heading-v0: {base: ppo, learning_rate: 1.0e+6, n_steps: 64, batch_size: 64, "
                     "warm_start: null}\n")
    proc = subprocess.run([sys.executable, "train.py", "--algo", "ppo", "--timesteps", "2048", "--n-envs", "2",
                           "--hyperparams", str(hyper), "--output", str(tmp_path / "run"), "--no-progress"],
                          capture_output=True, text=True)
    assert proc.returncode == 1 and "usage:" not in proc.stderr
    assert re.search(r"training stopped at \d+ steps: .*\n.*the training diverged .* last checkpoint: none",
                     proc.stderr), proc.stderr[-2000:]


@pytest.mark.filterwarnings("error::ResourceWarning", "error::pytest.PytestUnraisableExceptionWarning")
def test_training_writes_models_logs_and_checkpoints(tmp_path):
    import gc

    run = train("sac", timesteps=700, n_envs=1, output=tmp_path / "sac", progress_bar=False, checkpoint_freq=500,
                overrides=TINY_SAC)
    gc.collect()                    # the logs are closed when train returns (no unclosed-file warning here)
    for name in ("final_model.zip", "vecnormalize.pkl", "progress.csv", "config.yml"):
        assert (run / name).exists()
    assert list((run / "checkpoints").glob("rl_model_500_steps.zip"))
    # a periodic checkpoint is evaluated with its run's settings
    assert benchmark.training_hyperparameters(run / "checkpoints" / "rl_model_500_steps.zip") == \
        yaml.safe_load((run / "config.yml").read_text())["hyperparameters"]
    # sac.yml's 3-step returns survive a load, without SB3's warning that they are ignored
    from stable_baselines3 import SAC
    from stable_baselines3.common.buffers import NStepReplayBuffer

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model = load_model(SAC, run / "final_model.zip")
    assert isinstance(model.replay_buffer, NStepReplayBuffer)
    assert (model.replay_buffer.n_steps, model.replay_buffer.gamma) == (3, 0.98)


def test_a_run_killed_mid_checkpoint_resumes_from_the_last_whole_one(tmp_path, monkeypatch):
    from agents import training

    calls = []

    def dies_on_the_second_checkpoint(venv):        # after the model's file is written, before the state's
        calls.append(1)
        if len(calls) == 2:
            raise MemoryError("killed")
        return monitor_state(venv)

    monitor_state = training._monitor_state
    monkeypatch.setattr(training, "_monitor_state", dies_on_the_second_checkpoint)
    with pytest.raises(MemoryError):
        train("sac", timesteps=1200, n_envs=1, output=tmp_path / "run", progress_bar=False, checkpoint_freq=500,
              overrides=TINY_SAC)
    checkpoints = tmp_path / "run" / "checkpoints"
    assert training.latest_checkpoint(tmp_path / "run") == checkpoints / "rl_model_500_steps.zip"
    assert not (checkpoints / "rl_model_1000_steps.zip").exists()
    assert (checkpoints / "rl_model_state_500_steps.pkl").exists()
    left = {"rl_model_1000_steps.zip.partial", "rl_model_vecnormalize_1000_steps.pkl",
            "rl_model_replay_buffer_1000_steps.pkl"}
    assert left <= {p.name for p in checkpoints.iterdir()}
    train("sac", timesteps=700, n_envs=1, output=tmp_path / "run", progress_bar=False, checkpoint_freq=10**6,
          overrides=TINY_SAC, resume=checkpoints / "rl_model_500_steps.zip")
    assert sorted(p.name for p in checkpoints.iterdir()) == [
        "rl_model_500_steps.zip", "rl_model_replay_buffer_500_steps.pkl", "rl_model_state_500_steps.pkl",
        "rl_model_vecnormalize_500_steps.pkl"]


def test_resume_continues_like_an_uninterrupted_run(tmp_path):
    """A run resumed in its own directory (train.py --resume, the sweeps' retries) from its checkpoint ends with
    the uninterrupted run's weights, learning curve (progress.csv, evaluations.npz) and best model."""
    import shutil

    import torch
    from stable_baselines3 import SAC

    short = {"n_envs": 1, "overrides": {**TINY_SAC, "eval_freq": 300, "n_eval_episodes": 2}, "progress_bar": False}
    full = train("sac", timesteps=900, seed=3, output=tmp_path / "full", checkpoint_freq=600, **short)
    # the run as if stopped after its checkpoint at 600 steps (its logs go on past it, to be dropped; its best
    # model is the one saved by then, or none yet where the best evaluation came after the checkpoint)
    shutil.copytree(full, tmp_path / "resumed")
    evaluations = np.load(full / "evaluations.npz")
    best_after_checkpoint = evaluations["timesteps"][np.argmax(evaluations["results"].mean(axis=1))] > 600
    for name in ("final_model.zip", "train_time.txt", *(("best_model.zip",) if best_after_checkpoint else ())):
        (tmp_path / "resumed" / name).unlink()
    resumed = train("sac", timesteps=900, seed=3, output=tmp_path / "resumed", checkpoint_freq=10**6,
                    resume=tmp_path / "resumed" / "checkpoints" / "rl_model_600_steps.zip", **short)
    for name in ("final_model.zip", "best_model.zip"):
        a, b = (load_model(SAC, run / name).policy.state_dict() for run in (full, resumed))
        assert all(torch.equal(a[k], b[k]) for k in a)
    one, two = (np.load(run / "evaluations.npz") for run in (full, resumed))
    assert list(one["timesteps"]) == [300, 600, 900] and one.files == two.files
    assert all(np.array_equal(one[k], two[k]) for k in one.files)

    def curve(run):                                  # every column but the wall-clock ones
        with open(run / "progress.csv") as fh:
            return [{k: v for k, v in row.items() if k not in ("time/fps", "time/time_elapsed")}
                    for row in csv.DictReader(fh)]

    assert len(curve(full)) >= 3 and curve(full) == curve(resumed)


def test_quick_benchmark_runs_end_to_end(tmp_path):
    results = benchmark.main(["--quick", "--out", str(tmp_path), "--env", "Parafoil9DOF-LandingZone-v0",
                              "--conditions", "nominal"])
    entry = results["Parafoil9DOF-LandingZone-v0|nominal"]
    assert {"random", "precision guidance + NDI", "ppo-seed0", "sac-seed0", "ppo_residual-seed0",
            "ppo_yawrate-seed0", "sac_residual-seed0"} \
        <= set(entry["controllers"])
    assert set(entry["rl"]) == {"ppo", "sac", "ppo_residual", "ppo_yawrate", "sac_residual"}
    data = json.loads((tmp_path / "benchmark.json").read_text())
    miss = [r["miss_m"] for r in data["Parafoil9DOF-LandingZone-v0|nominal"]["controllers"]["random"]]
    assert len(miss) == 4 and np.isfinite(miss).all()
    assert all((tmp_path / name).exists() for name in ("benchmark.md", "learning_curves.png", "paired_differences.png"))
    record = json.loads((tmp_path / "training_runs.json").read_text())
    assert sorted((e["algo"], e["timesteps"]) for e in record.values()) == \
        [("ppo", 4096), ("ppo_residual", 4096), ("ppo_yawrate", 4096), ("sac", 600), ("sac_residual", 600)]
    assert all(e["train_time"].endswith("steps") and e["env_id"] == "Parafoil9DOF-LandingZone-v0"
               for e in record.values())
    assert "| SAC | landingzone | 0 | 600 |" in (tmp_path / "benchmark.md").read_text()
    assert benchmark.gaps(data) in (tmp_path / "benchmark.md").read_text()
    assert benchmark.paired_differences(data) in (tmp_path / "benchmark.md").read_text()
    assert [Path(run).name for run in data["Parafoil9DOF-LandingZone-v0|nominal"]["rl"]["sac"]["runs"]] == \
        ["sac_landingzone_seed0"]
    # an update of the analytic rows re-evaluates them identically, keeps the learned rows and the trajectory
    # figure, and draws the training runs behind the stored learned rows again
    (tmp_path / "benchmark_trajectories.png").unlink()
    (tmp_path / "learning_curves.png").unlink()
    benchmark.main(["--baselines-only", "--update", "--out", str(tmp_path), "--env", "Parafoil9DOF-LandingZone-v0",
                    "--conditions", "nominal", "--episodes", "4"])
    assert benchmark.close(json.loads((tmp_path / "benchmark.json").read_text()), data, rtol=0.0)
    assert not (tmp_path / "benchmark_trajectories.png").exists()
    assert (tmp_path / "learning_curves.png").exists()
    assert "| SAC | landingzone | 0 | 600 |" in (tmp_path / "benchmark.md").read_text()


def test_the_benchmark_in_two_processes_gives_the_rows_of_one():
    """Entries evaluated in worker processes (the committed PPO agent and the analytic rows) equal, episode by
    episode and to the last digit, those of one process, in the same order."""
    blocks = (["Parafoil9DOF-Heading-v0"], ["nominal", "mismatch"], 1, None, [0], True)
    one = benchmark.benchmark(*blocks, algos=["ppo"], workers=1)
    two = benchmark.benchmark(*blocks, algos=["ppo"], workers=2)
    assert list(one) == list(two) == ["Parafoil9DOF-Heading-v0|nominal", "Parafoil9DOF-Heading-v0|mismatch"]
    assert benchmark.close(one, two, rtol=0.0)
    assert one["Parafoil9DOF-Heading-v0|mismatch"]["rl"]["ppo"]["checkpoints"] == {"ppo-pretrained": "ppo_heading.zip"}
    assert len(one["Parafoil9DOF-Heading-v0|mismatch"]["controllers"]["ppo-pretrained"]) == 1


def test_each_runs_checkpoint_is_chosen_on_the_validation_scenarios(tmp_path, monkeypatch):
    env_id = "Parafoil9DOF-Heading-v0"
    run = tmp_path / benchmark.run_name("sac", env_id, 0)
    run.mkdir()
    for name in ("best_model.zip", "best_vecnormalize.pkl", "final_model.zip", "vecnormalize.pkl"):
        (run / name).write_text(name)
    excess, calls = {"best_model.zip": 2.0, "final_model.zip": 1.0}, []

    def fake_evaluate(env_id, make, condition, n_episodes, base_seed, frame_skip):
        calls.append(base_seed)
        return [{"heading_excess_deg": excess[make]}] * n_episodes

    monkeypatch.setattr(benchmark, "controller_for", lambda algo, env_id, model, norm: Path(model).name)
    monkeypatch.setattr(benchmark, "evaluate", fake_evaluate)

    def chosen(checkpoint="validation"):
        return [Path(m).name for _, m, _ in benchmark.find_models(tmp_path, "sac", env_id, [0], False, checkpoint, 3)]

    n_conditions = len(benchmark.CONDITIONS)
    assert chosen() == ["final_model.zip"] and calls == [benchmark.VALIDATION_SEED] * 2 * n_conditions
    assert chosen() == ["final_model.zip"] and len(calls) == 2 * n_conditions      # cached in validation.json
    excess["best_model.zip"] = 0.5
    (run / "best_model.zip").write_text("trained again")
    assert chosen() == ["best_model.zip"] and len(calls) == 3 * n_conditions      # a changed file: evaluated again
    assert chosen("final") == ["final_model.zip"] and chosen("best") == ["best_model.zip"]
    assert len(calls) == 3 * n_conditions
    (run / "best_model.zip").unlink()
    assert chosen("best") == ["final_model.zip"]                                   # the one the run has


def test_the_number_of_test_scenarios_does_not_change_how_checkpoints_are_chosen(tmp_path, monkeypatch):
    """More test scenarios (`--episodes`) tighten the intervals on the same agents: the table, the figure and
    the pretrained export choose on VALIDATION_EPISODES validation scenarios unless told otherwise."""
    asked = []

    def recording(runs, algo, env_id, seeds, pretrained, checkpoint="validation", n_validation=None):
        asked.append(n_validation)
        return []

    monkeypatch.setattr(benchmark, "find_models", recording)
    monkeypatch.setattr(benchmark, "trajectory_figure", lambda *a, n_validation=None, **k: asked.append(n_validation))
    common = ["--env", "Parafoil9DOF-Heading-v0", "--conditions", "nominal", "--algos", "ppo", "--workers", "1",
              "--runs", str(tmp_path), "--seeds", "0", "--out", str(tmp_path / "out"), "--export-pretrained"]
    benchmark.main(common + ["--episodes", "1"])
    assert asked == [benchmark.VALIDATION_EPISODES] * 3
    asked.clear()
    benchmark.main(common + ["--episodes", "1", "--validation-episodes", "7"])
    assert asked == [7] * 3
    with pytest.raises(SystemExit):
        benchmark.main(common + ["--validation-episodes", "0"])


def test_an_update_replaces_only_the_evaluated_algorithms_rows():
    def entry(rows):
        return {"controllers": rows, "rl": {a: {"iqm": v} for a, v in (("ppo", 1.0), ("sac", 2.0))
                                            if f"{a}-seed0" in rows},
                "reference": {"name": "guidance", "iqm": 0.5, "ci95": [0.4, 0.6]}}

    stored = {"task|nominal": entry({"guidance": [{"miss_m": math.nan}], "ppo-seed0": [{"miss_m": 3.0}],
                                     "sac-seed0": [{"miss_m": 9.0}]})}
    update = {"task|nominal": entry({"guidance": [{"miss_m": math.nan}], "sac-seed0": [{"miss_m": 4.0}],
                                     "sac-seed1": [{"miss_m": 5.0}]})}
    update["task|nominal"]["rl"] = {"sac": {"iqm": 4.5}}
    merged = benchmark.merge(stored, update, ["sac"])["task|nominal"]
    assert list(merged["controllers"]) == ["guidance", "ppo-seed0", "sac-seed0", "sac-seed1"]
    assert merged["controllers"]["ppo-seed0"] == [{"miss_m": 3.0}] and merged["controllers"]["sac-seed0"] == \
        [{"miss_m": 4.0}]
    assert merged["rl"] == {"ppo": {"iqm": 1.0}, "sac": {"iqm": 4.5}}
    update["task|nominal"]["controllers"]["guidance"] = [{"miss_m": 1.0 + 1e-12}]      # another machine's rounding
    stored["task|nominal"]["controllers"]["guidance"] = [{"miss_m": 1.0}]
    assert benchmark.merge(stored, update, ["sac"])["task|nominal"]["controllers"]["guidance"] == [{"miss_m": 1.0}]
    update["task|nominal"]["controllers"]["guidance"] = [{"miss_m": 1.001}]
    with pytest.raises(ValueError, match="guidance"):
        benchmark.merge(stored, update, ["sac"])
    # an analytic row the stored results lack is added after theirs; an update of the analytic rows alone
    # keeps every learner
    update["task|nominal"]["controllers"] = {"guidance": [{"miss_m": 1.0}], "stronger law": [{"miss_m": 0.5}]}
    update["task|nominal"]["rl"] = {}
    merged = benchmark.merge(stored, update, [])["task|nominal"]
    assert list(merged["controllers"]) == ["guidance", "stronger law", "ppo-seed0", "sac-seed0"]
    assert merged["controllers"]["stronger law"] == [{"miss_m": 0.5}] and merged["rl"] == stored["task|nominal"]["rl"]


def test_an_update_without_the_runs_or_their_record_writes_no_training_section(tmp_path):
    """Stored learned rows whose runs are not on this machine, in a results folder with no record of
    them: no section, no figure, no empty record (it once stopped an update after its evaluations)."""
    results = {"task|nominal": {"rl": {"ppo": {"runs": [str(tmp_path / "absent" / "ppo_heading_seed0")]}}}}
    assert benchmark.training_runs_section(results, tmp_path) == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_a_learners_summary_is_its_seeds_rows_recomputed_and_seeds_of_two_results_pool():
    """The committed heading `strong` rows' `rl` entries are `learner_summary` of their own rows to the last
    digit; `pool_seeds` of two results is the summary of all their seeds, and refuses a seed in both or another
    reference."""
    stored = json.loads((Path(__file__).parent.parent / "docs" / "benchmark.json").read_text())
    strong = {"Parafoil9DOF-Heading-v0|strong": stored["Parafoil9DOF-Heading-v0|strong"]}
    entry = strong["Parafoil9DOF-Heading-v0|strong"]
    ref = benchmark.score(entry["controllers"][entry["reference"]["name"]], "heading_excess_deg", "heading")
    for algo, rl in entry["rl"].items():
        summary = benchmark.learner_summary(algo, entry["controllers"], ref, "heading", rl["checkpoints"])
        assert benchmark.close(summary, {k: v for k, v in rl.items() if k != "runs"}, rtol=0.0)
    later = copy.deepcopy(strong)
    entry = later["Parafoil9DOF-Heading-v0|strong"]
    entry["controllers"] = {re.sub(r"^ppo-seed(\d)$", lambda m: f"ppo-seed{int(m[1]) + 5}", name): rows
                            for name, rows in entry["controllers"].items()}
    entry["rl"]["ppo"]["checkpoints"] = {f"ppo-seed{k + 5}": "final_model.zip" for k in range(5)}
    pooled = benchmark.pool_seeds([strong, later], "ppo")["Parafoil9DOF-Heading-v0|strong"]
    per_seed = [benchmark.score(rows, "heading_excess_deg", "heading") for name, rows in entry["controllers"].items()
                if name.startswith("ppo-seed")]
    assert pooled["rl"]["ppo"]["seeds"] == 10 and set(pooled["rl"]) == {"ppo"}
    assert pooled["rl"]["ppo"]["iqm"] == benchmark.iqm_ci(per_seed + per_seed)[0]
    assert len(pooled["rl"]["ppo"]["runs"]) == 10 and "sac-seed0" not in pooled["controllers"]
    with pytest.raises(ValueError, match="ppo-seed0 is in more than one"):
        benchmark.pool_seeds([strong, strong], "ppo")
    entry["reference"] = {**entry["reference"], "iqm": entry["reference"]["iqm"] + 0.1}
    with pytest.raises(ValueError, match="different references"):
        benchmark.pool_seeds([strong, later], "ppo")


def test_the_distance_to_better_is_below_zero_exactly_where_the_verdict_is_better():
    reference = {"name": "NDI", "iqm": 0.5, "ci95": [0.4, 0.6]}
    rl = {"ppo": {"iqm": 0.35, "ci95": [0.3, 0.39]}, "sac": {"iqm": 0.6, "ci95": [0.5, 0.7]},
          "ppo_residual": {"iqm": 0.49, "ci95": [0.42, 0.55]},
          "ppo_yawrate": {"iqm": 0.37, "ci95": [0.33, 0.4]}}        # its interval ends where the reference's begins
    results = {"Parafoil9DOF-Heading-v0|strong": {"rl": rl, "reference": reference}}
    assert [benchmark.verdict(r, reference) for r in rl.values()] == ["better", "tie", "within 5 %", "tie"]
    assert [round(benchmark.gap_to_better(r, reference), 12) for r in rl.values()] == [-0.01, 0.3, 0.15, 0.0]
    header, _, row = benchmark.gaps(results).splitlines()
    assert header == "| task | condition | score | PPO | SAC | PPO residual | PPO yaw-rate |"
    assert row == "| heading | strong | heading_excess_deg | -0.01 | +0.3 | +0.15 | +0 |"


def test_the_paired_difference_resolves_what_the_scenarios_hide_from_two_intervals():
    """A learner 0.1 better than the reference on every one of 50 scenarios whose difficulty spreads over 0-10:
    the two IQMs' intervals overlap (the headline's 'within 5 %'), the paired interval lies below 0 ('better');
    the reference as its own one seed differs by exactly 0, and a constant shift of +1 by exactly +1 ('worse')."""
    rng = np.random.default_rng(7)
    reference = rng.uniform(0.0, 10.0, 50)
    per_seed = [reference - 0.1 + rng.normal(0.0, 0.01, 50) for _ in range(5)]
    iqm, lo, hi = benchmark.iqm_ci(per_seed)
    ref_iqm, ref_lo, ref_hi = benchmark.iqm_ci([reference])
    rl = {"iqm": iqm, "ci95": [lo, hi]}
    assert benchmark.verdict(rl, {"iqm": ref_iqm, "ci95": [ref_lo, ref_hi]}) == "within 5 %"
    difference, d_lo, d_hi = benchmark.paired_difference(per_seed, reference)
    # within about 0.02 of -0.1: the pooled seeds' trimmed quarter does not cut at the same scenario as the reference's
    assert -0.13 < d_lo < difference < d_hi < -0.07 and d_hi - d_lo < 0.05 * (hi - lo)
    assert benchmark.paired_verdict({"paired": {"difference": difference, "ci95": [d_lo, d_hi]}}) == "better"
    assert benchmark.paired_difference([reference], reference) == (0.0, 0.0, 0.0)
    shifted = benchmark.paired_difference([reference + 1.0], reference)
    assert np.allclose(shifted, 1.0, atol=1e-12)
    assert benchmark.paired_verdict({"paired": {"difference": shifted[0], "ci95": list(shifted[1:])}}) == "worse"
    assert benchmark.paired_difference([reference[:1] + 1.0], reference[:1]) == (1.0, 1.0, 1.0)  # one scenario
    with pytest.raises(ValueError, match="one row of 50 scenarios per seed"):
        benchmark.paired_difference([reference[:49]], reference)
    results = {"Parafoil9DOF-Heading-v0|strong": {"rl": {"ppo": {"paired": {"difference": -0.35,
                                                                            "ci95": [-0.573, 0.0262]}}}}}
    assert benchmark.paired_differences(results).splitlines()[-1] == \
        "| heading | strong | heading_excess_deg | -0.35 [-0.573, +0.0262]: tie |"


def test_enjoy_renders_a_rollout(tmp_path):
    from PIL import Image

    from agents import enjoy

    for algo in ("ppo", "ppo_yawrate"):             # a hybrid flies with its analytic part bound to the env
        run = train(algo, timesteps=256, n_envs=2, output=tmp_path / algo, progress_bar=False,
                    overrides={"batch_size": 64})            # a divisor of the 2 x 128-step rollout
        enjoy.main(["--algo", algo, "--model", str(run / "final_model.zip"), "--out", str(tmp_path / f"{algo}.png")])
        image = np.asarray(Image.open(tmp_path / f"{algo}.png"))
        assert image.ndim == 3 and image.std() > 0


def test_ctrl_c_saves_a_checkpoint_and_returns(tmp_path, monkeypatch):
    from stable_baselines3.common.callbacks import BaseCallback

    from agents import training

    class Interrupt(BaseCallback):
        def _on_step(self):
            if self.num_timesteps >= 300:
                raise KeyboardInterrupt
            return True

    monkeypatch.setattr(training, "_checkpoint_callback", lambda freq, directory: Interrupt())
    run = train("sac", timesteps=2000, output=tmp_path / "run", progress_bar=False)
    saved = list((run / "checkpoints").glob("rl_model_*_steps.zip"))
    assert len(saved) == 1 and not (run / "final_model.zip").exists()
    assert list((run / "checkpoints").glob("rl_model_vecnormalize_*_steps.pkl"))


def test_min_time_error_turns_at_the_rate_limit_and_scores_ndi_above_zero():
    rate = math.radians(16.36)
    command = np.r_[np.zeros(10), np.full(200, 90.0)]
    ideal = min_time_error(command, 0.0, 0.1, rate, 1.0)
    arrival = (np.flatnonzero(ideal[10:] == 0.0)[0] + 1) * 0.1
    assert 90.0 / 16.36 + 0.5 <= arrival <= 90.0 / 16.36 + 1.1             # ramp up, cruise, ramp down
    assert np.all(np.diff(ideal[10:]) <= 1e-12) and ideal.min() >= 0.0      # no overshoot
    assert np.all(min_time_error(np.full(50, 30.0), 0.0, 0.1, rate, 1.0) == 0.0)
    # the short way round: a 190 deg jump is a 170 deg turn the other way
    assert min_time_error(np.r_[0.0, 190.0], 0.0, 0.1, rate, 1.0)[1] == pytest.approx(-170.0, abs=0.2)
    rows = evaluate("Parafoil9DOF-Heading-v0", lambda e: NDIHeadingPolicy(e), "nominal", 4, 100_000)
    assert all(0.0 < r["heading_excess_deg"] < 15.0 for r in rows)


def test_a_zero_residual_flies_the_reference_controller_exactly():
    from agents.evaluation import REFERENCES
    from agents.hybrid import ResidualVecEnv
    from parafoil_env.envs.sb3 import ParafoilSB3VecEnv

    env_id = "Parafoil9DOF-HeightLoss-v0"
    alone = ParafoilSB3VecEnv(env_id, num_envs=3, frame_skip=5, wind_speed=(4.0, 7.0))
    hybrid = ResidualVecEnv(ParafoilSB3VecEnv(env_id, num_envs=3, frame_skip=5, wind_speed=(4.0, 7.0)), 0.3)
    alone.seed(7)
    hybrid.seed(7)
    reference = REFERENCES["height_loss"][1](alone)
    obs, augmented = alone.reset(), hybrid.reset()
    assert augmented.shape == (3, obs.shape[1] + 2) and hybrid.observation_space.contains(augmented[0])
    for _ in range(200):
        action, _ = reference.predict(obs)
        np.testing.assert_array_equal(augmented[:, -2:], action)         # the reference's action is observed
        obs, r1, d1, _ = alone.step(action)
        augmented, r2, d2, _ = hybrid.step(np.zeros((3, 2)))
        np.testing.assert_array_equal(augmented[:, :-2], obs)
        np.testing.assert_array_equal(r1, r2)
    with pytest.raises(ValueError, match="residual"):
        train("ppo", timesteps=64, overrides={"residual_scale": 0.3}, progress_bar=False)


def test_a_zero_residual_on_a_stronger_law_flies_that_law_exactly():
    from agents.evaluation import STRONGER
    from agents.hybrid import ResidualVecEnv
    from parafoil_env.envs.sb3 import ParafoilSB3VecEnv

    env_id, law = "Parafoil9DOF-Heading-v0", "NDI + pumped turns"
    alone = ParafoilSB3VecEnv(env_id, num_envs=3, frame_skip=5)
    hybrid = ResidualVecEnv(ParafoilSB3VecEnv(env_id, num_envs=3, frame_skip=5), 1.0, on=law)
    alone.seed(5)
    hybrid.seed(5)
    reference = STRONGER["heading"][law](alone)
    obs, augmented = alone.reset(), hybrid.reset()
    pumped = 0
    for _ in range(200):
        action, _ = reference.predict(obs)
        np.testing.assert_array_equal(augmented[:, -2:], action)
        pumped += int(np.sum(action[:, 0] > -1.0))                   # the law's symmetric brake, not NDI's none
        obs, r1, _, _ = alone.step(action)
        augmented, r2, _, _ = hybrid.step(np.zeros((3, 2)))
        np.testing.assert_array_equal(r1, r2)
    assert pumped > 0
    with pytest.raises(ValueError, match="is none of the stronger analytic laws"):
        ResidualVecEnv(ParafoilSB3VecEnv(env_id, num_envs=1), 1.0, on="NDI (best)")
    with pytest.raises(ValueError, match="residual_on belongs"):
        train("ppo", env_id, timesteps=64, overrides={"residual_on": law}, progress_bar=False)


def test_the_yaw_rate_hybrid_flies_the_commanded_yaw_rate_through_ndis_inner_loop():
    from agents.hybrid import YawRateVecEnv
    from parafoil_env.envs.sb3 import ParafoilSB3VecEnv

    commands = np.array([[-1.0, 0.5], [-1.0, -0.8], [1.0, 0.3]])       # (delta_s as the env's, r_cmd / 15 deg/s)
    heavy = {"domain_randomization": {"payload_mass": (160.0, 160.0), "lift_scale": (0.95, 0.95)}}
    for plant in ({}, heavy):             # the inversion keeps the nominal model: the rate loop absorbs the mismatch
        hybrid = YawRateVecEnv(ParafoilSB3VecEnv("Parafoil9DOF-Heading-v0", num_envs=3, frame_skip=5, **plant),
                               math.radians(15.0))
        hybrid.seed(5)
        hybrid.reset()
        for _ in range(150):                                               # 15 s
            hybrid.step(commands)
        sim = hybrid.venv.engine.sim
        np.testing.assert_allclose(np.degrees(sim.X[:, 14]), 15.0 * commands[:, 1], rtol=0.02)
        np.testing.assert_array_equal(sim.B[:, 0], [0.0, 0.0, 1.0])
        assert np.all(np.sign(sim.B[:, 1]) == np.sign(commands[:, 1]))    # right brake for a right turn
    with pytest.raises(ValueError, match="yaw_rate_max_deg"):
        train("ppo", timesteps=64, overrides={"yaw_rate_max_deg": 15.0}, progress_bar=False)
    with pytest.raises(ValueError, match="positive"):
        YawRateVecEnv(ParafoilSB3VecEnv("Parafoil9DOF-Heading-v0", num_envs=1), 0.0)


def test_an_agents_episode_does_not_depend_on_the_batch_it_is_evaluated_in(tmp_path):
    from agents.benchmark import controller_for

    run = train("ppo", "Parafoil9DOF-LandingZone-v0", 512, n_envs=4, output=tmp_path / "ppo", progress_bar=False,
                overrides={"n_steps": 128, "batch_size": 256})
    # the file's landing agent sees the touchdown feature: the benchmark's controller adds it
    agent = controller_for("ppo", "Parafoil9DOF-LandingZone-v0", run / "final_model.zip", run / "vecnormalize.pkl")
    agent = agent(None)
    many = evaluate("Parafoil9DOF-LandingZone-v0", lambda env: agent, "strong", 70, 100_000)
    few = evaluate("Parafoil9DOF-LandingZone-v0", lambda env: agent, "strong", 3, 100_000)
    assert many[:3] == few and evaluate("Parafoil9DOF-LandingZone-v0", lambda env: agent, "strong", 70, 100_000) \
        == many


def test_an_agent_is_evaluated_with_the_air_data_it_was_trained_on(tmp_path):
    from agents.evaluation import AgentFactory

    heading = "Parafoil9DOF-Heading-v0"
    run = train("ppo", heading, 256, n_envs=2, output=tmp_path / "ppo", progress_bar=False,
                overrides={"n_steps": 64, "batch_size": 128, "n_epochs": 1, "warm_start": None},
                env_kwargs={"air_data": "local"})
    make = benchmark.controller_for("ppo", heading, run / "final_model.zip", run / "vecnormalize.pkl")
    assert make.env_options == {"air_data": "local"}
    seen = []
    spy = AgentFactory(lambda env: seen.append(env.unwrapped.engine.air_data) or make(env), make.env_options)
    local = evaluate(heading, spy, "strong", 2, 300_000)
    steady = evaluate(heading, make.make, "strong", 2, 300_000)       # the same agent, the default air data
    assert seen == ["local"] and local != steady


def test_sbx_backend_trains_resumes_exactly_and_evaluates_like_the_model(tmp_path):
    from agents.evaluation import SB3Controller
    from agents.training import backend_of

    short = {"n_envs": 2, "overrides": TINY_SAC, "progress_bar": False, "backend": "sbx"}
    full = train("sac", timesteps=800, seed=3, output=tmp_path / "full", checkpoint_freq=400, **short)
    resumed = train("sac", timesteps=800, seed=3, output=tmp_path / "resumed",      # as interrupted at 400
                    resume=full / "checkpoints" / "rl_model_400_steps.zip", checkpoint_freq=10**6, **short)
    assert backend_of(full / "final_model.zip") == "sbx" and "backend: sbx" in (full / "config.yml").read_text()
    a = SB3Controller("sac", full / "final_model.zip", full / "vecnormalize.pkl")
    b = SB3Controller("sac", resumed / "final_model.zip", resumed / "vecnormalize.pkl")
    checkpoint = SB3Controller("sac", full / "checkpoints" / "rl_model_400_steps.zip")
    obs = np.random.default_rng(0).normal(size=(5, a.model.observation_space.shape[0])).astype(np.float32)
    np.testing.assert_array_equal(a.predict(obs)[0], b.predict(obs)[0])       # resumed = uninterrupted
    assert not np.allclose(a.model.predict(obs, deterministic=True)[0],       # and it trained after 400 steps
                           checkpoint.model.predict(obs, deterministic=True)[0])
    block = np.zeros((CHUNK, obs.shape[1]), dtype=np.float32)  # the controller's block (XLA's rounding depends on it)
    block[:5] = a.norm.normalize_obs(obs)
    np.testing.assert_array_equal(a.predict(obs)[0], a.model.predict(block, deterministic=True)[0][:5])
    with pytest.raises(ValueError, match="backend"):
        train("sac", timesteps=10, progress_bar=False, backend="jax")


def test_a_sac_residual_trains_on_sacs_settings_and_adds_its_action_to_ndis(tmp_path):
    from agents.hybrid import ResidualController
    from agents.training import algorithms

    heading = "Parafoil9DOF-Heading-v0"
    run = train("sac_residual", heading, timesteps=300, n_envs=2, output=tmp_path / "run", progress_bar=False,
                backend="sbx", overrides={**TINY_SAC, "eval_freq": 10_000})
    settings = yaml.safe_load((run / "config.yml").read_text())["hyperparameters"]
    assert settings["residual_scale"] == 1.0                             # sac_residual.yml on sac.yml's entry
    assert settings["actor_smoothness"] == load_hyperparams("sac", heading)["actor_smoothness"]
    make = benchmark.controller_for("sac_residual", heading, run / "final_model.zip", run / "vecnormalize.pkl")
    env = make_eval_env(heading, 3, "nominal", env_options=make.env_options)
    obs, _ = env.reset(seed=4)
    hybrid = make(env)
    assert isinstance(hybrid, ResidualController) and isinstance(hybrid.agent.model, algorithms("sbx")["sac"])
    reference, _ = NDIHeadingPolicy(env, "best", wind="estimated").predict(obs)
    residual, _ = hybrid.agent.predict(np.concatenate([obs, reference], axis=1).astype(np.float32))
    action, _ = hybrid.predict(obs)
    np.testing.assert_array_equal(action, np.clip(reference + residual, -1.0, 1.0).astype(np.float32))
    assert not np.allclose(action, reference)                            # the untrained residual is not zero
    with pytest.raises(ValueError, match="not of ppo_residual"):
        train("ppo_residual", heading, timesteps=10, output=tmp_path / "ppo", progress_bar=False,
              overrides={"actor_smoothness": {"weight": 1.0, "noise": 0.1}})
