"""The record of training runs (`docs/training_runs.json`) and the learning curves drawn from it.

    python -m agents.run_record add runs/final/sac_landingzone_seed*     # add or refresh runs
    python -m agents.run_record plot                                      # docs/learning_curves.png
    python -m agents.run_record plot --prefix runs/final/sac_landingzone runs/probe/sac_landingzone \
        --out docs/sac_landing_to_1.2M.png                                # a budget study

Run directories (`runs/`) are not committed; the record keeps what the docs cite of each run: its
algorithm, task, seed, budget, wall-clock, resolved hyperparameters and its EvalCallback curve (return
and wall-clock at every evaluation), keyed by the run's path.
"""

from __future__ import annotations

import argparse
import csv
import json
import re
from pathlib import Path

import numpy as np
import yaml

from agents.training import ALGOS
from parafoil_env.envs import task_for

RECORD = Path(__file__).parent.parent / "docs" / "training_runs.json"


def run_entry(run):
    """The record of one run directory (config.yml, progress.csv, train_time.txt)."""
    run = Path(run)
    config = yaml.safe_load((run / "config.yml").read_text())
    with open(run / "progress.csv") as fh:
        data = list(csv.DictReader(fh))
    evals = [r for r in data if r.get("eval/mean_reward")]
    timed = [r for r in data if r.get("time/time_elapsed")]
    steps = [int(float(r["time/total_timesteps"])) for r in evals]
    # SB3 logs evaluations and timings on different rows: the wall-clock at an evaluation's step
    wall = np.interp(steps, [float(r["time/total_timesteps"]) for r in timed],
                     [float(r["time/time_elapsed"]) for r in timed]) if timed else []
    done = run / "train_time.txt"
    hyper = config["hyperparameters"]
    return {"algo": config["algo"], "env_id": config["env_id"], "seed": config["seed"],
            "timesteps": config["timesteps"],
            "train_time": done.read_text().strip() if done.exists()
            else f"stopped at {steps[-1] if steps else 0} steps (no train_time.txt)",
            "eval_timesteps": steps, "eval_mean_return": [float(r["eval/mean_reward"]) for r in evals],
            "eval_wall_s": [round(float(w), 1) for w in wall], "hyperparameters": hyper,
            "backend": config.get("backend", "sb3")}


def load(path=RECORD):
    path = Path(path)
    return json.loads(path.read_text()) if path.exists() else {}


def add(runs, path=RECORD):
    """Add (or refresh) the runs' entries in the record at `path`; returns the record."""
    record = load(path)
    for run in runs:
        record[str(Path(run))] = run_entry(run)
    Path(path).write_text(json.dumps(record, indent=1) + "\n")
    return record


def trained(entry):
    """(seconds, steps) of a finished run's training ('X s for N steps'); None for a stopped run."""
    match = re.fullmatch(r"([\d.]+) s for (\d+) steps", entry["train_time"])
    return (float(match[1]), int(match[2])) if match else None


def wall_clock_s(entry):
    """Seconds at each evaluation: logged, or (entries recorded before 0.2.0) at the run's mean rate
    (train_time; a resumed run's rate over the steps it trained); None if neither is known."""
    if entry.get("eval_wall_s"):
        return np.array(entry["eval_wall_s"])
    if (done := trained(entry)) is None:
        return None
    return np.array(entry["eval_timesteps"]) * done[0] / done[1]


def runs_under(record, prefixes=("runs/final/",)):
    """{env_id: [(prefix index, entry)]} of the record's entries whose key starts with one of `prefixes`."""
    by_env = {}
    for key, entry in record.items():
        for index, prefix in enumerate(prefixes):
            if key.startswith(prefix):
                by_env.setdefault(entry["env_id"], []).append((index, entry))
                break
    return by_env


def plot(record, path, prefixes=("runs/final/",)):
    """Evaluation return against environment steps and wall-clock, every run under `prefixes` (one line
    style per prefix, one colour per algorithm)."""
    import matplotlib.pyplot as plt

    colors = dict(zip(ALGOS, ("tab:blue", "tab:red", "tab:green", "tab:purple", "tab:orange"), strict=True))
    by_env = runs_under(record, prefixes)
    fig, axes = plt.subplots(len(by_env), 2, figsize=(11, 3.2 * len(by_env)), squeeze=False)
    for row, (env_id, entries) in enumerate(sorted(by_env.items())):
        labelled = set()
        for index, entry in sorted(entries, key=lambda e: (e[0], ALGOS.index(e[1]["algo"]), e[1]["seed"])):
            algo = entry["algo"]
            name = algo.upper() if len(prefixes) == 1 else f"{algo.upper()} {prefixes[index]}"
            label = None if name in labelled else name
            labelled.add(name)
            style = {"color": colors[algo], "alpha": 0.7, "label": label, "ls": ("-", "--", ":", "-.")[index % 4]}
            axes[row, 0].plot(entry["eval_timesteps"], entry["eval_mean_return"], **style)
            if (wall := wall_clock_s(entry)) is not None:
                axes[row, 1].plot(wall / 60, entry["eval_mean_return"], **style)
        axes[row, 0].set_ylabel(f"{task_for(env_id).short_name()}\neval return")
        axes[row, 0].set_xlabel("environment steps")
        axes[row, 1].set_xlabel("wall-clock (min, one core of the 2-core machine)")
        for ax in axes[row]:
            ax.grid(alpha=0.3)
            if ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=8)
    fig.suptitle("Learning curves (EvalCallback: deterministic policy, 16 fixed episodes of the training mix)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def training_times(record, prefixes=("runs/final/",)):
    """Markdown table of the steps and wall-clock of the finished runs under `prefixes`."""
    lines = ["| algorithm | task | seed | steps | wall-clock (min) |", "|---|---|---:|---:|---:|"]
    for env_id, entries in sorted(runs_under(record, prefixes).items()):
        for _, entry in sorted(entries, key=lambda e: (ALGOS.index(e[1]["algo"]), e[1]["seed"])):
            if (done := trained(entry)) is not None:
                lines.append(f"| {entry['algo'].upper()} | {task_for(env_id).short_name()} | {entry['seed']} | "
                             f"{done[1]} | {done[0] / 60:.1f} |")
    return "\n".join(lines) + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--record", type=Path, default=RECORD)
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("add", help="add or refresh run directories").add_argument("runs", nargs="+", type=Path)
    drawing = sub.add_parser("plot", help="learning curves of the runs under --prefix")
    drawing.add_argument("--prefix", nargs="+", default=["runs/final/"], help="record keys' prefixes, one line "
                         "style each")
    drawing.add_argument("--out", type=Path, default=RECORD.with_name("learning_curves.png"))
    args = parser.parse_args(argv)
    if args.command == "add":
        record = add(args.runs, args.record)
        print(f"{len(args.runs)} runs added; {len(record)} in {args.record}")
    else:
        import matplotlib

        matplotlib.use("Agg")
        plot(load(args.record), args.out, args.prefix)
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
