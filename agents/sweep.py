"""Sweeps on Ray Tune: the training matrix (algorithms x environments x seeds) and hyperparameter search.

    python -m agents.sweep --algos ppo sac --envs Parafoil9DOF-Heading-v0 --seeds 0 1 2 --timesteps 200000 \\
        --out runs/sweep                                  # a local Ray runtime, nothing to set up
    python -m agents.sweep ... --out /shared/sweep --address HEAD_IP:6379    # join a cluster (`ray start`)
    python -m agents.sweep ... --out runs/sweep --resume  # after Ctrl-C or a crash: finished runs stay
    python -m agents.sweep --optimize --algo ppo --env Parafoil9DOF-Heading-v0 --trials 16 --timesteps 200000 \\
        --out runs/search                                 # Optuna TPE + ASHA; writes runs/search/best_ppo.yml

A trial is one `agents.training.train` run in `DIR/<algo>_<task>_seed<k>/` (the layout `train.py`
writes, so `python -m agents.benchmark --runs DIR` evaluates a sweep). Trials checkpoint with
train.py's own checkpoints; Ray's failure config retries a trial whose worker or node dies, and the
retry resumes from the run directory's newest checkpoint (on storage every node sees). A run that
diverged leaves its message in `diverged.txt`, and its retries end at once with it: a resume is exact,
so training again would diverge again at the same step. Ray Tune's
experiment state lives in `DIR/tune/`; `DIR/sweep.json` lists every trial with its status, final
evaluation and wall-clock. Scheduling and retries are Ray's. A run directory is the record of whether its
run finished: a matrix sweep's `--resume` schedules the cells whose run is unfinished and nothing else
(with Tune's own restore a trial that an interrupt caught was once left INCOMPLETE after the resumed
sweep had ended, on CI); a search's `--resume` restores the Tune experiment, whose searcher state it needs.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np
import yaml

from agents.training import (
    ALGOS,
    BACKENDS,
    TrainingDiverged,
    base_algorithm,
    latest_checkpoint,
    load_hyperparams,
    run_name,
    train,
)

EXPERIMENT = "tune"
MAX_FAILURES = 3
DIVERGED = "diverged.txt"      # in a run directory: the message of its divergence
# Optuna search spaces (rl-zoo3's usual ranges, narrowed to what fits these tasks)
SEARCH_SPACES = {
    "ppo": {"learning_rate": ("loguniform", 1e-4, 1e-3), "n_steps": ("choice", [128, 256, 512]),
            "gamma": ("choice", [0.98, 0.99, 0.995]), "gae_lambda": ("choice", [0.9, 0.95, 0.98]),
            "clip_range": ("choice", [0.1, 0.2, 0.3]), "ent_coef": ("loguniform", 1e-8, 1e-2)},
    "sac": {"learning_rate": ("loguniform", 1e-4, 1e-3), "batch_size": ("choice", [128, 256, 512]),
            "gamma": ("choice", [0.98, 0.99, 0.995]), "tau": ("choice", [0.005, 0.01, 0.02]),
            "train_freq": ("choice", [1, 4, 8])},
}


def run_trial(config):
    """Ray Tune trainable: one training run, resumed from its newest checkpoint when it exists."""
    from ray import tune

    config = flat(config)
    algo, env_id, seed = config["algo"], config["env_id"], config["seed"]
    run = Path(config["out"]) / trial_dir(config, tune.get_context().get_trial_id())
    run.mkdir(parents=True, exist_ok=True)
    with open(run / "attempts.txt", "a") as fh:            # one line per start: retries are visible
        fh.write(f"{time.time():.3f} {os.getpid()}\n")
    if (run / DIVERGED).exists():
        raise TrainingDiverged(f"{(run / DIVERGED).read_text()}\nnot trained again (remove {run} to retrain it)")
    started = time.time()
    timesteps = config["timesteps"]                         # None: the hyperparameter file's budget
    if not finished(run):
        overrides = dict(config.get("overrides") or {})
        if timesteps is not None:
            entry = {**load_hyperparams(algo, env_id, config.get("hyperparams")), **overrides}
            overrides.setdefault("eval_freq", max(1, steps_taken(algo, entry, timesteps)
                                                  // config.get("evaluations", 4)))

        def report(steps, mean_reward):
            tune.report({"eval_mean_reward": mean_reward, "timesteps": steps})

        try:
            train(algo, env_id, timesteps, seed, hyperparams=config.get("hyperparams"), output=run,
                  resume=latest_checkpoint(run), progress_bar=False, overrides=overrides,
                  env_kwargs=config.get("env_kwargs"), threads=int(config["cpus"]), on_evaluation=report,
                  checkpoint_freq=config.get("checkpoint_freq"), backend=config.get("backend", "sb3"))
        except TrainingDiverged as err:
            (run / DIVERGED).write_text(str(err))
            raise
    tune.report({**final_evaluation(run), "trial_wall_s": time.time() - started, "run_dir": str(run)})


def steps_taken(algo, entry, timesteps):
    """The environment steps `train` takes for a budget: PPO learns in whole rollouts (n_envs x n_steps),
    SAC in whole steps of its n_envs (SB3's `learn` stops at the first chunk reaching the budget)."""
    chunk = int(entry.get("n_envs", 1)) * (int(entry.get("n_steps", 2048)) if base_algorithm(algo) == "ppo" else 1)
    return -(-int(timesteps) // chunk) * chunk


def finished(run):
    """Whether a run directory holds a finished training run (`train_time.txt` is train()'s last file)."""
    return (Path(run) / "train_time.txt").exists()


def matrix_cells(args):
    """The matrix sweep's trials: one (algo, env_id, seed) per cell."""
    return [{"algo": a, "env_id": e, "seed": s} for a in args.algos for e in args.envs for s in args.seeds]


def cell_name(cell):
    """A matrix cell's run directory name."""
    return run_name(cell["algo"], cell["env_id"], cell["seed"])


def flat(config):
    """A trial's config with a matrix trial's grid value (algo, env_id, seed) at the top level."""
    return {**config, **config.get("run", {})}


def trial_dir(config, trial_id):
    """The run directory of a trial under the sweep directory: train.py's `<algo>_<task>_seed<k>`
    (search trials, which share algo, env and seed, add their trial id under `trials/`)."""
    name = cell_name(config)
    return f"trials/{name}_{trial_id}" if config.get("search") else name


def final_evaluation(run):
    """The last and the best EvalCallback mean return of a run directory, and its steps."""
    data = np.load(Path(run) / "evaluations.npz")
    means = data["results"].mean(axis=1)
    return {"eval_mean_reward": float(means[-1]), "best_eval_mean_reward": float(means.max()),
            "timesteps": int(data["timesteps"][-1])}


def _space(algo):
    from ray import tune

    kinds = {"loguniform": tune.loguniform, "choice": tune.choice}
    return {key: kinds[kind](*args) for key, (kind, *args) in SEARCH_SPACES[algo].items()}


def make_tuner(args, out, cells=None):
    """The Tuner of a search (the restored one with --resume) or of a matrix sweep over `cells`."""
    from ray import tune
    from ray.tune.schedulers import ASHAScheduler
    from ray.tune.search.optuna import OptunaSearch

    trainable = tune.with_resources(run_trial, {"cpu": args.cpus_per_trial})
    storage = str(out.resolve())
    if args.resume and args.optimize:
        return tune.Tuner.restore(str(out.resolve() / EXPERIMENT), trainable, resume_errored=True)
    common = {"out": storage, "timesteps": args.timesteps, "cpus": args.cpus_per_trial,
              "env_kwargs": json.loads(args.env_kwargs) if args.env_kwargs else None,
              "hyperparams": args.hyperparams, "checkpoint_freq": args.checkpoint_freq, "backend": args.backend}
    run_config = tune.RunConfig(name=EXPERIMENT, storage_path=storage, verbose=0,
                                failure_config=tune.FailureConfig(max_failures=MAX_FAILURES))
    if args.optimize:
        space = {**common, "algo": args.algo, "env_id": args.env, "seed": args.seeds[0], "search": True,
                 "evaluations": 8, "overrides": _space(args.algo)}
        searcher = OptunaSearch(metric="eval_mean_reward", mode="max", seed=args.seeds[0])
        scheduler = ASHAScheduler(time_attr="timesteps", metric="eval_mean_reward", mode="max",
                                  max_t=args.timesteps, grace_period=max(1, args.timesteps // 4))
        tune_config = tune.TuneConfig(search_alg=searcher, scheduler=scheduler, num_samples=args.trials)
        return tune.Tuner(trainable, param_space=space, tune_config=tune_config, run_config=run_config)
    space = {**common, "run": tune.grid_search(cells)}
    return tune.Tuner(trainable, param_space=space, run_config=run_config)


def summarize(results, out, kept=()):
    """DIR/sweep.json: every trial with its status, final evaluation and wall-clock; `kept` rows (the finished
    runs a resumed matrix sweep did not schedule) first. A trial whose run directory is finished is TERMINATED
    with the run's final evaluation, whatever Tune last heard from it."""
    rows = list(kept)
    for result in results:
        if result.config is None:               # a trial an interrupt left unstarted
            continue
        config = flat(result.config)
        metrics = result.metrics or {}
        name = trial_dir(config, metrics.get("trial_id"))
        done = metrics.get("done") or finished(out / name)
        status = "ERROR" if result.error else "TERMINATED" if done else "INCOMPLETE"
        rows.append(row(name, status, config, metrics, out, result.error))
    (out / "sweep.json").write_text(json.dumps(rows, indent=1, default=str))
    return rows


def row(name, status, config, metrics, out, error=None):
    """One trial's sweep.json row; a finished run's evaluations are read from its directory, a diverged
    run's error is its message."""
    if finished(out / name):
        metrics = {**metrics, **final_evaluation(out / name)}
    if (out / name / DIVERGED).exists():
        error = (out / name / DIVERGED).read_text()
    return {"trial": name, "status": status, "algo": config["algo"], "env_id": config["env_id"],
            "seed": config["seed"], "node_ip": metrics.get("node_ip"),
            "eval_mean_reward": metrics.get("eval_mean_reward"),
            "best_eval_mean_reward": metrics.get("best_eval_mean_reward"),
            "timesteps": metrics.get("timesteps"), "wall_s": metrics.get("wall_s", metrics.get("time_total_s")),
            "overrides": {k: v for k, v in (config.get("overrides") or {}).items()},
            "error": None if error is None else str(error)[:500]}


def split_finished(cells, out):
    """A resumed matrix sweep's (kept rows, cells to run): the rows of the cells whose run directory is
    finished, as the previous sweep.json had them (node and wall-clock), their evaluations read again from
    the run; the other cells."""
    path = out / "sweep.json"
    previous = {r["trial"]: r for r in json.loads(path.read_text())} if path.exists() else {}
    kept, unfinished = [], []
    for cell in cells:
        name = cell_name(cell)
        if finished(out / name):
            kept.append(row(name, "TERMINATED", cell, previous.get(name, {}), out))
        else:
            unfinished.append(cell)
    return kept, unfinished


def write_best_yaml(results, args, out):
    """The best configuration of a search as an rl-zoo3-style file that `train.py --hyperparams` reads."""
    best = results.get_best_result(metric="eval_mean_reward", mode="max")
    entry = {**load_hyperparams(args.algo, args.env, args.hyperparams), **best.config["overrides"]}
    path = out / f"best_{args.algo}.yml"
    header = (f"# best of {args.trials} trials (Optuna TPE, ASHA), eval_mean_reward "
              f"{best.metrics['eval_mean_reward']:.4g} at {best.metrics.get('timesteps')} steps\n")
    path.write_text(header + yaml.safe_dump({args.env: entry}, sort_keys=False))
    return path


def parse(argv=None):
    from parafoil_env.envs import ENV_IDS

    ids = list(ENV_IDS.values())
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--algos", nargs="+", default=["ppo", "sac"], choices=ALGOS)
    parser.add_argument("--envs", nargs="+", default=ids[:1], choices=ids)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--timesteps", type=int, help="environment steps per trial (default: the hyperparameter "
                        "file's n_timesteps and eval_freq; a value here evaluates 4 times per trial)")
    parser.add_argument("--env-kwargs", help="JSON merged into every trial's env_kwargs")
    parser.add_argument("--hyperparams", help="rl-zoo3-style YAML (default agents/hyperparams/<algo>.yml)")
    parser.add_argument("--out", type=Path, required=True, help="sweep directory (shared storage on a cluster)")
    parser.add_argument("--address", help="HOST:PORT of a running Ray cluster (default: a local runtime)")
    parser.add_argument("--node-ip", help="this machine's address for Ray (tests: 127.0.0.1)")
    parser.add_argument("--resume", action="store_true", help="continue the sweep in --out (the same "
                        "command): finished runs stay, unfinished ones resume from their checkpoints")
    parser.add_argument("--cpus-per-trial", type=int, default=1, help="CPUs per trial, also its torch threads")
    parser.add_argument("--checkpoint-freq", type=int, help="steps between a trial's checkpoints")
    parser.add_argument("--backend", choices=BACKENDS, default="sb3", help="sb3 (torch) or sbx (JAX), as train.py's")
    parser.add_argument("--optimize", action="store_true", help="hyperparameter search instead of the matrix")
    parser.add_argument("--algo", default="ppo", choices=ALGOS, help="--optimize: the algorithm")
    parser.add_argument("--env", default=ids[0], choices=ids, help="--optimize: the environment")
    parser.add_argument("--trials", type=int, default=8, help="--optimize: number of trials")
    args = parser.parse_args(argv)
    if args.cpus_per_trial < 1 or (args.timesteps is not None and args.timesteps < 1):
        parser.error("--cpus-per-trial and --timesteps must be positive")
    if args.optimize and args.timesteps is None:
        parser.error("--optimize needs --timesteps (the search's budget per trial)")
    if args.hyperparams is not None:        # trials run in Ray's workers, whose working directory is another
        if not Path(args.hyperparams).is_file():
            parser.error(f"--hyperparams: no file {args.hyperparams}")
        args.hyperparams = str(Path(args.hyperparams).resolve())
    return args


def main(argv=None):
    args = parse(argv)
    if args.node_ip:
        # without it Ray on Linux still advertises the interface address to its workers; read on import
        os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")
    import ray

    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    # "local": a runtime of its own; ray.init()'s default joins any Ray instance already running on the machine
    init = {"address": args.address} if args.address else {"address": "local", "num_cpus": os.cpu_count(),
                                                           "include_dashboard": False}
    if args.node_ip:
        init["_node_ip_address"] = args.node_ip
    ray.init(**init, log_to_driver=False)
    try:
        kept, cells = [], None
        if not args.optimize:
            cells = matrix_cells(args)
            if args.resume:
                kept, cells = split_finished(cells, out)
        results = make_tuner(args, out, cells).fit() if args.optimize or cells else []
        rows = summarize(results, out, kept)
        done = sum(r["status"] == "TERMINATED" for r in rows)
        print(f"{done} of {len(rows)} trials finished; {out / 'sweep.json'}")
        if args.optimize and done:
            print(f"best configuration: {write_best_yaml(results, args, out)}")
        elif done < len(rows):
            print(f"continue with: python -m agents.sweep ... --out {out} --resume")
    finally:
        ray.shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
