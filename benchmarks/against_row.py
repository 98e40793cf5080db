"""The benchmark's verdicts against another analytic row of its stored results than the reference.

    python benchmarks/against_row.py --row "NDI + pumped turns" [--results docs/benchmark.json]

In each task and condition of `--results` (`agents.benchmark`'s benchmark.json) that holds the row, the row
takes the reference's place: its IQM and 95 % interval (`agents.benchmark.iqm_ci`), and every learner's
summary computed again against it (`learner_summary`, its paired difference included). Printed: the
benchmark's headline (the goal's rule, `verdict`) and its paired differences against that row. The stored
results are not changed.
"""

import argparse
import json
from pathlib import Path

from agents.benchmark import PRIMARY, algo_of, headline, iqm_ci, learner_summary, paired_differences, score
from parafoil_env.envs import task_for


def rebased(results, row):
    """The entries of `results` holding the analytic row `row`, with it as their reference."""
    out = {}
    for key, entry in results.items():
        if row not in entry["controllers"]:
            continue
        task = task_for(key.split("|")[0]).name
        reference = score(entry["controllers"][row], PRIMARY[task], task)
        iqm, lo, hi = iqm_ci([reference])
        rl = {algo: learner_summary(algo, entry["controllers"], reference, task, summary["checkpoints"])
              for algo, summary in entry["rl"].items()}
        out[key] = {"controllers": entry["controllers"], "rl": rl,
                    "reference": {"name": row, "iqm": iqm, "ci95": [lo, hi]}}
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--row", required=True, help="an analytic row's name, as benchmark.md lists it")
    parser.add_argument("--results", type=Path, default=Path("docs/benchmark.json"))
    args = parser.parse_args()
    stored = json.loads(args.results.read_text())
    analytic = {name for entry in stored.values() for name in entry["controllers"] if algo_of(name) is None}
    if args.row not in analytic:
        parser.error(f"no analytic row {args.row!r} in {args.results}: {sorted(analytic)}")
    results = rebased(stored, args.row)
    print(headline(results))
    print(paired_differences(results))


if __name__ == "__main__":
    main()
