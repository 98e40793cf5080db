"""A run's learning curve in the benchmark's own score: every checkpoint on the validation scenarios.

    python benchmarks/checkpoint_curve.py --env Parafoil9DOF-LandingZone-v0 --runs runs/a runs/b \\
        [--episodes 50] [--from-steps 1000000] [--json curve.json] [--plot curve.png]

The EvalCallback's return (16 episodes of the training mixture, the training reward) is a coarse guide to
where a curve flattens; this scores each periodic checkpoint (`<run>/checkpoints/rl_model_<k>_steps.zip`
with its normalisation) and the final model with the benchmark's primary score (lower is better) in
every condition, on the validation scenarios (`agents.benchmark.VALIDATION_SEED`, disjoint from the test
scenarios), as `benchmarks/ablation.py` scores final models. Prints one markdown row per checkpoint:
the mean per condition and over the conditions. Where the learning rate falls over the run (`lin_...`), a
checkpoint is not what a shorter budget would give (its rate has not reached 0 there).
"""

import argparse
import json
from pathlib import Path

import numpy as np
import yaml

from agents.benchmark import PRIMARY, VALIDATION_SEED, controller_for, validation_scores
from agents.evaluation import CONDITIONS
from agents.training import CHECKPOINT, checkpoint_paths
from parafoil_env.envs import task_for


def checkpoints(run, from_steps=0):
    """[(steps, model zip, vecnormalize pkl)] of a run's periodic checkpoints from `from_steps` and its final
    model, by steps."""
    found = []
    for model in (Path(run) / "checkpoints").glob("rl_model_*_steps.zip"):
        match = CHECKPOINT.search(model.name)
        if match is None or int(match.group(1)) < from_steps:
            continue
        norm = checkpoint_paths(model.parent, match.group(1))["vecnormalize"]
        if norm.exists():
            found.append((int(match.group(1)), model, norm))
    config = yaml.safe_load((Path(run) / "config.yml").read_text())
    if (Path(run) / "final_model.zip").exists():
        found.append((int(config["timesteps"]), Path(run) / "final_model.zip", Path(run) / "vecnormalize.pkl"))
    return sorted(found, key=lambda c: c[0]), config["algo"]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", required=True)
    parser.add_argument("--runs", nargs="+", type=Path, required=True)
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--from-steps", type=int, default=0, help="skip the checkpoints before this step")
    parser.add_argument("--json", type=Path, help="write {run: [[steps, score per condition...], ...]}")
    parser.add_argument("--plot", type=Path, help="draw the mean over the conditions against steps")
    args = parser.parse_args()
    task = task_for(args.env).name
    print(f"{PRIMARY[task]}: mean over {args.episodes} validation scenarios (seeds {VALIDATION_SEED}...)\n")
    print(f"| run | steps | {' | '.join(CONDITIONS)} | mean |\n|---|---:|" + "---:|" * (len(CONDITIONS) + 1))
    curves = {}
    for run in args.runs:
        found, algo = checkpoints(run, args.from_steps)
        if not found:
            raise SystemExit(f"{run}: no checkpoints from step {args.from_steps} and no final model")
        for steps, model, norm in found:
            make = controller_for(algo, args.env, model, norm)
            cells = [float(row.mean()) for row in validation_scores(args.env, make, args.episodes)]
            curves.setdefault(str(run), []).append([steps, *cells])
            print(f"| {run} | {steps} | " + " | ".join(f"{v:.3g}" for v in cells) + f" | {np.mean(cells):.4g} |",
                  flush=True)
    if args.json:
        args.json.write_text(json.dumps({"env_id": args.env, "episodes": args.episodes, "conditions": list(CONDITIONS),
                                         "validation_seed": VALIDATION_SEED, "curves": curves}, indent=1) + "\n")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 4))
        for run, rows in curves.items():
            rows = np.array(rows)
            ax.plot(rows[:, 0] / 1e6, rows[:, 1:].mean(axis=1), marker="o", label=Path(run).name)
        ax.set_xlabel("environment steps (millions)")
        ax.set_ylabel(f"{PRIMARY[task]}, mean over the conditions")
        ax.set_title(f"{args.env}: checkpoints on {args.episodes} validation scenarios")
        ax.grid(alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)


if __name__ == "__main__":
    main()
