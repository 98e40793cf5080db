"""How much of a validation score is the scenario sample: runs' checkpoints on more validation scenarios.

    python benchmarks/validation_noise.py --env Parafoil9DOF-Heading-v0 --runs runs/final/ppo_heading_seed0 ... \\
        [--episodes 200] [--rule-episodes 50]

The checkpoint rule and the ablations' adoption rules compare mean primary scores over the conditions on the
first `--rule-episodes` validation scenarios (`agents.benchmark.validation_score`). This scores each run's
EvalCallback best and final model on `--episodes` of them (the first `--rule-episodes` are the rule's own) and
prints, with the standard error of each mean from its per-episode scores (the conditions independent):
each checkpoint's score on the rule's scenarios and on all; each run's best-minus-final difference, paired
scenario by scenario (what the checkpoint rule decides on); and the mean over the runs of each run's chosen
checkpoint, the runs averaged scenario by scenario (what an adoption rule compares against).
"""

import argparse
from pathlib import Path

import numpy as np
import yaml

from agents.benchmark import (
    PRIMARY,
    VALIDATION_EPISODES,
    VALIDATION_SEED,
    controller_for,
    saved_checkpoints,
    validation_scores,
)
from parafoil_env.envs import task_for


def mean_and_error(per_condition):
    """Mean over the conditions of the per-condition mean, and its standard error (conditions independent)."""
    per_condition = np.asarray(per_condition, dtype=float)
    variance = sum(row.var(ddof=1) / row.size for row in per_condition) / len(per_condition) ** 2
    return float(per_condition.mean()), float(np.sqrt(variance))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", required=True)
    parser.add_argument("--runs", nargs="+", type=Path, required=True)
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--rule-episodes", type=int, default=VALIDATION_EPISODES)
    args = parser.parse_args()
    if not 2 <= args.rule_episodes <= args.episodes:
        parser.error("need 2 <= --rule-episodes <= --episodes")
    task = task_for(args.env).name
    n, k = args.episodes, args.rule_episodes
    print(f"{PRIMARY[task]}: mean over the conditions +- standard error, validation scenarios {VALIDATION_SEED}...\n")
    print(f"| run | checkpoint | first {k} | all {n} |\n|---|---|---:|---:|")
    chosen = []
    differences = []
    for run in args.runs:
        algo = yaml.safe_load((run / "config.yml").read_text())["algo"]
        scores = {}
        for name, (model, norm) in saved_checkpoints(run).items():
            scores[name] = validation_scores(args.env, controller_for(algo, args.env, model, norm), n)
            cells = [mean_and_error(scores[name][:, :m]) for m in (k, n)]
            print(f"| {run} | {name} | " + " | ".join(f"{m:.3f} +- {e:.3f}" for m, e in cells) + " |", flush=True)
        if not scores:
            raise SystemExit(f"{run}: neither a best nor a final model with its normalisation")
        chosen.append(min(scores.values(), key=lambda s: s[:, :k].mean()))
        if len(scores) == 2:
            differences.append((run, scores["best"] - scores["final"]))
    print(f"\n| run | best - final, first {k} | all {n} |\n|---|---:|---:|")
    for run, difference in differences:
        cells = [mean_and_error(difference[:, :m]) for m in (k, n)]
        print(f"| {run} | " + " | ".join(f"{m:+.3f} +- {e:.3f}" for m, e in cells) + " |")
    together = np.mean(chosen, axis=0)
    cells = [mean_and_error(together[:, :m]) for m in (k, n)]
    listed = (f"{m:.3f} +- {e:.3f} ({100 * e / m:.1f} %) on {c}" for (m, e), c in zip(cells, (k, n), strict=True))
    print(f"\nmean of the {len(chosen)} runs' chosen checkpoints (chosen on the first {k}): " + ", ".join(listed))


if __name__ == "__main__":
    main()
