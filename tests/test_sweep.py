"""Sweeps on a real two-node Ray cluster on this machine (loopback only), tiny budgets."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"
ray = pytest.importorskip("ray")
from ray.cluster_utils import Cluster  # noqa: E402

pytestmark = pytest.mark.xdist_group("ray")     # one worker runs them all on one cluster (-n 2 --dist loadgroup)

ROOT = Path(__file__).resolve().parents[1]
LOOPBACK = "127.0.0.1"
HEADING = "Parafoil9DOF-Heading-v0"
FAST_FAILURE_DETECTION = {"health_check_initial_delay_ms": 0, "health_check_period_ms": 500,
                          "health_check_failure_threshold": 2}


@pytest.fixture(scope="module")
def cluster():
    c = Cluster(initialize_head=True, head_node_args={
        "num_cpus": 1, "node_ip_address": LOOPBACK, "include_dashboard": False,
        "_system_config": FAST_FAILURE_DETECTION})
    c.add_node(num_cpus=1, node_ip_address=LOOPBACK)
    c.wait_for_nodes()
    yield c
    c.shutdown()


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    """`--hyperparams` of the shipped PPO heading entry with 2 evaluation episodes instead of 16 (the
    evaluations were most of a trial's time), 16 envs instead of 64 (one 2048-step rollout) and its warm start
    cut to one short round (`--quick`'s); the node-removal test keeps the rest of the shipped entry."""
    return shipped_heading_file(tmp_path_factory.mktemp("hyperparams"), n_eval_episodes=2, n_envs=16)


def shipped_heading_file(folder, **changes):
    """`--hyperparams` of the shipped PPO heading entry, its warm start cut as `--quick` cuts it, with `changes`."""
    from agents.benchmark import quick_warm_start
    from agents.training import load_hyperparams

    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "ppo.yml"
    entry = {**load_hyperparams("ppo", HEADING), **quick_warm_start("ppo", HEADING), **changes}
    path.write_text(yaml.safe_dump({HEADING: entry}))
    return ("--hyperparams", str(path))


HANG_GUARD_S = 600                                # no sweep here should run this long; loaded machines take minutes


def sweep_command(cluster, out, *args):
    return [sys.executable, "-m", "agents.sweep", "--address", cluster.address, "--node-ip", LOOPBACK,
            "--out", str(out), *args]


def run_sweep(cluster, out, *args):
    proc = subprocess.run(sweep_command(cluster, out, *args), cwd=ROOT, capture_output=True, text=True,
                          timeout=HANG_GUARD_S, env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads((out / "sweep.json").read_text())


def attempts(run):
    return len((run / "attempts.txt").read_text().splitlines())


def test_a_local_sweep_starts_its_own_runtime_on_loopback(cluster, quick, tmp_path):
    """Without --address the sweep starts a runtime of its own even while another Ray instance runs here
    (Ray's default would join it), and `--node-ip 127.0.0.1` keeps it on loopback without the variable set."""
    env = {k: v for k, v in os.environ.items() if k != "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"}
    command = [sys.executable, "-m", "agents.sweep", "--algos", "ppo", "--envs", HEADING, "--seeds", "0",
               "--timesteps", "2000", "--node-ip", LOOPBACK, "--out", str(tmp_path), *quick]
    proc = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=HANG_GUARD_S,
                          env={**env, "PYTHONPATH": str(ROOT)})
    assert proc.returncode == 0, proc.stderr[-3000:]
    rows = json.loads((tmp_path / "sweep.json").read_text())
    assert [(r["status"], r["node_ip"]) for r in rows] == [("TERMINATED", LOOPBACK)]


def test_matrix_sweep_writes_every_run_directory_and_metrics(cluster, quick, tmp_path):
    from agents.benchmark import find_models

    rows = run_sweep(cluster, tmp_path, *quick, "--algos", "ppo", "--envs", HEADING, "--seeds", "0", "1",
                     "--timesteps", "2048")
    assert [r["status"] for r in rows] == ["TERMINATED"] * 2
    assert {r["trial"] for r in rows} == {"ppo_heading_seed0", "ppo_heading_seed1"}
    assert all(r["eval_mean_reward"] < 0 and r["timesteps"] >= 2048 and r["wall_s"] > 0 for r in rows)
    for seed in (0, 1):
        run = tmp_path / f"ppo_heading_seed{seed}"
        assert (run / "final_model.zip").exists() and (run / "progress.csv").exists()
        # 4 evaluations over the one 2048-step rollout of the budget, not one per 512 vector steps
        assert len(np.load(run / "evaluations.npz")["timesteps"]) == 4
    # the benchmark reads a sweep directly (the final models: choosing on validation is test_training's)
    assert find_models(tmp_path, "ppo", HEADING, [0, 1], False, checkpoint="final") == [
        (f"ppo-seed{s}", tmp_path / f"ppo_heading_seed{s}" / "final_model.zip",
         tmp_path / f"ppo_heading_seed{s}" / "vecnormalize.pkl") for s in (0, 1)]


def test_a_node_removed_mid_sweep_loses_no_trial(cluster, tmp_path):
    from agents.training import latest_checkpoint

    extra = cluster.add_node(num_cpus=1, node_ip_address=LOOPBACK)
    cluster.wait_for_nodes()
    proc = subprocess.Popen(sweep_command(cluster, tmp_path, "--algos", "ppo", "--envs", HEADING, "--seeds",
                                          "0", "1", "2", "--timesteps", "12288", "--checkpoint-freq", "4096",
                                          *shipped_heading_file(tmp_path / "hyperparams")),
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "PYTHONPATH": str(ROOT)})
    runs = [tmp_path / f"ppo_heading_seed{s}" for s in range(3)]
    deadline = time.time() + 300
    # every trial has checkpointed (so all three are training, one on each node) and none has finished
    while not all(latest_checkpoint(r) for r in runs) and time.time() < deadline:
        time.sleep(0.1)
    assert not any((r / "train_time.txt").exists() for r in runs)
    cluster.remove_node(extra)
    _, err = proc.communicate(timeout=HANG_GUARD_S)
    assert proc.returncode == 0, err[-3000:]
    rows = json.loads((tmp_path / "sweep.json").read_text())
    assert [r["status"] for r in rows] == ["TERMINATED"] * 3
    assert all((r / "final_model.zip").exists() for r in runs)
    assert sum(attempts(r) for r in runs) > 3         # the trial on the removed node was retried


def test_resume_after_an_interrupt_reruns_nothing_finished(cluster, quick, tmp_path):
    """--resume trusts the run directories: a finished cell is not started again (its row kept, node and all),
    the unfinished ones train."""
    args = (*quick, "--algos", "ppo", "--envs", HEADING, "--seeds", "0", "1", "2", "--timesteps", "4096")
    proc = subprocess.Popen(sweep_command(cluster, tmp_path, *args), cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env={**os.environ, "PYTHONPATH": str(ROOT)})
    runs = [tmp_path / f"ppo_heading_seed{s}" for s in range(3)]
    deadline = time.time() + HANG_GUARD_S
    # train_time.txt is a run's last file (after the final model and its normalisation): a model still being
    # written would change its mtime after it is read
    while not any((r / "train_time.txt").exists() for r in runs) and time.time() < deadline:
        time.sleep(0.1)
    finished = {r: (r / "final_model.zip").stat().st_mtime for r in runs if (r / "train_time.txt").exists()}
    time.sleep(2.0)                                   # they report to Tune; the third trial is starting
    proc.send_signal(signal.SIGINT)                   # Ctrl-C: Tune stops the trials
    proc.communicate(timeout=HANG_GUARD_S)
    assert 1 <= len(finished) < 3 and not all((r / "final_model.zip").exists() for r in runs)
    interrupted = {r["trial"]: r for r in json.loads((tmp_path / "sweep.json").read_text())}
    rows = run_sweep(cluster, tmp_path, *args, "--resume")
    assert sorted((r["trial"], r["status"]) for r in rows) == [(r.name, "TERMINATED") for r in runs]
    for run, mtime in finished.items():               # finished trials were not trained again
        assert attempts(run) == 1 and (run / "final_model.zip").stat().st_mtime == mtime
        kept = next(r for r in rows if r["trial"] == run.name)
        assert kept == interrupted[run.name] and kept["node_ip"] == LOOPBACK
    assert all((r / "final_model.zip").exists() for r in runs)


def test_the_retries_of_a_diverged_trial_do_not_train_again(cluster, tmp_path):
    """PPO at a learning rate of 1e6 diverges; Tune retries the trial (its failure config), and each retry
    ends at once with the run's message instead of training to the same divergence again."""
    from agents.sweep import MAX_FAILURES

    hyper = tmp_path / "diverging.yml"
    hyper.write_text(f"{HEADING}: {{base: ppo, learning_rate: 1.0e+6, n_steps: 64, batch_size: 64, n_envs: 2, "
                     "n_eval_episodes: 2, warm_start: null}\n")
    rows = run_sweep(cluster, tmp_path / "sweep", "--algos", "ppo", "--envs", HEADING, "--seeds", "0",
                     "--timesteps", "2048", "--hyperparams", str(hyper))
    assert [r["status"] for r in rows] == ["ERROR"]
    assert rows[0]["error"].startswith("training stopped at ") and "the training diverged" in rows[0]["error"]
    run = tmp_path / "sweep" / "ppo_heading_seed0"
    starts = [float(line.split()[0]) for line in (run / "attempts.txt").read_text().splitlines()]
    assert len(starts) == 1 + MAX_FAILURES                   # retried ...
    assert (run / "config.yml").stat().st_mtime < starts[1]   # ... and train() (which writes it first) ran once


def test_a_relative_hyperparameter_file_reaches_the_trials(tmp_path, monkeypatch):
    """Trials run in Ray's workers, in another working directory: the file is passed on as an absolute path,
    and a missing one is an error before anything starts."""
    from agents.sweep import parse

    monkeypatch.chdir(tmp_path)
    Path("mine.yml").write_text("{}")
    assert parse(["--out", "sweep", "--hyperparams", "mine.yml"]).hyperparams == str((tmp_path / "mine.yml").resolve())
    with pytest.raises(SystemExit):
        parse(["--out", "sweep", "--hyperparams", "missing.yml"])


def test_search_writes_a_yaml_that_train_reads(cluster, quick, tmp_path):
    from agents.training import load_hyperparams

    rows = run_sweep(cluster, tmp_path, *quick, "--optimize", "--algo", "ppo", "--env", HEADING, "--trials", "2",
                     "--timesteps", "4096")
    assert len(rows) == 2 and all(r["status"] == "TERMINATED" for r in rows)
    assert len({json.dumps(r["overrides"], sort_keys=True) for r in rows}) == 2      # two sampled configs
    entry = load_hyperparams("ppo", HEADING, tmp_path / "best_ppo.yml")
    best = max(rows, key=lambda r: r["eval_mean_reward"])
    assert all(entry[k] == v for k, v in best["overrides"].items())
