"""Score training runs against each other (design ablations) on validation scenarios.

    python benchmarks/ablation.py --env Parafoil9DOF-Heading-v0 --runs runs/a runs/b [--episodes 50]
    python benchmarks/ablation.py ... --metric brake_travel unsettled_steps   # and these columns' means
    python benchmarks/ablation.py ... --checkpoint validation   # each run's checkpoint as the benchmark chooses it

Each run directory's final model (`--checkpoint`: or the EvalCallback's best, or of the two the one the
benchmark chooses on the first 50 validation scenarios; with its normalisation, and its `config.yml` for
the algorithm) is scored with the benchmark's primary score (lower is better) in every condition, on the
validation scenarios (`agents.benchmark.VALIDATION_SEED`, disjoint from the test scenarios), next to
the task's analytic reference. Prints one markdown row per run: mean score per condition, then the
mean of each `--metric` column of the evaluation's rows (`agents.evaluation`) per condition.
"""

import argparse
from pathlib import Path

import numpy as np
import yaml

from agents.benchmark import (
    CHECKPOINTS,
    PRIMARY,
    VALIDATION_SEED,
    chosen_checkpoint,
    controller_for,
    reference_name,
    score,
)
from agents.evaluation import CONDITIONS, REFERENCES, evaluate
from parafoil_env.envs import task_for


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", required=True)
    parser.add_argument("--runs", nargs="+", type=Path, required=True)
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--metric", nargs="+", default=[], help="columns of the evaluation rows, after the score")
    parser.add_argument("--conditions", nargs="+", default=list(CONDITIONS), choices=list(CONDITIONS))
    parser.add_argument("--checkpoint", default="final", choices=[*CHECKPOINTS, "validation"])
    args = parser.parse_args()
    task = task_for(args.env).name
    rows = {reference_name(args.env): REFERENCES[task][1]}
    for run in args.runs:
        algo = yaml.safe_load((run / "config.yml").read_text())["algo"]
        chosen = chosen_checkpoint(run, algo, args.env, args.checkpoint)
        if chosen is None:
            parser.error(f"{run} holds neither a best nor a final model with its normalisation")
        rows[f"{run} ({chosen[0].name})"] = controller_for(algo, args.env, *chosen)
    columns = [PRIMARY[task], *args.metric]
    header = " | ".join(f"{c} {m}" if args.metric else c for m in columns for c in args.conditions)
    print(f"{', '.join(columns)}: mean over {args.episodes} validation scenarios (seeds {VALIDATION_SEED}...)\n")
    print(f"| controller | {header} |\n|---|" + "---:|" * (len(columns) * len(args.conditions)))
    for name, make in rows.items():
        evaluated = [evaluate(args.env, make, c, args.episodes, VALIDATION_SEED) for c in args.conditions]
        cells = [np.mean(score(r, PRIMARY[task], task) if m == PRIMARY[task] else [row[m] for row in r])
                 for m in columns for r in evaluated]
        print(f"| {name} | " + " | ".join(f"{v:.3g}" for v in cells) + " |", flush=True)


if __name__ == "__main__":
    main()
