"""Score training runs against each other (design ablations) on validation scenarios.

    python benchmarks/ablation.py --env Parafoil9DOF-Heading-v0 --runs runs/a runs/b [--episodes 50]

Each run directory's final model (with its normalisation, and its `config.yml` for the algorithm)
is scored with the benchmark's primary score (lower is better) in every condition, on the
validation scenarios (`agents.benchmark.VALIDATION_SEED`, disjoint from the test scenarios), next to
the task's analytic reference. Prints one markdown row per run: mean score per condition.
"""

import argparse
from pathlib import Path

import numpy as np
import yaml

from agents.benchmark import PRIMARY, VALIDATION_SEED, controller_for, reference_name, score
from agents.evaluation import CONDITIONS, REFERENCES, evaluate
from parafoil_env.envs import task_for


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", required=True)
    parser.add_argument("--runs", nargs="+", type=Path, required=True)
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--conditions", nargs="+", default=list(CONDITIONS), choices=list(CONDITIONS))
    args = parser.parse_args()
    task = task_for(args.env).name
    rows = {reference_name(args.env): REFERENCES[task][1]}
    for run in args.runs:
        algo = yaml.safe_load((run / "config.yml").read_text())["algo"]
        rows[str(run)] = controller_for(algo, args.env, run / "final_model.zip", run / "vecnormalize.pkl")
    print(f"{PRIMARY[task]} (mean over {args.episodes} validation scenarios, seeds {VALIDATION_SEED}...)\n")
    print("| controller | " + " | ".join(args.conditions) + " |\n|---|" + "---:|" * len(args.conditions))
    for name, make in rows.items():
        cells = [np.mean(score(evaluate(args.env, make, c, args.episodes, VALIDATION_SEED), PRIMARY[task], task))
                 for c in args.conditions]
        print(f"| {name} | " + " | ".join(f"{v:.3g}" for v in cells) + " |", flush=True)


if __name__ == "__main__":
    main()
