"""Pool one learner's training seeds from several benchmark results on the same test scenarios.

    python benchmarks/pool_seeds.py --algo ppo --out docs/heading_conditions_10_seeds \
        docs/benchmark.json docs/heading_conditions_seeds_5_9/benchmark.json

Each input is an `agents.benchmark` output (`benchmark.json`) of the same scenarios (`--base-seed`) whose
analytic reference agrees (`agents.benchmark.close`); every seed of `--algo` must come from one input. Writes
`benchmark.json`, `benchmark.md` (headline, distance to 'better', paired differences, every row) and
`paired_differences.png` of the pooled seeds: the verdicts of more seeds than one benchmark run trained,
without evaluating them again.
"""

import argparse
import json
from pathlib import Path

import matplotlib

from agents.benchmark import BASE_SEED, markdown, paired_figure, pool_seeds, report_head


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("results", nargs="+", type=Path, help="benchmark.json files")
    parser.add_argument("--algo", required=True)
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--base-seed", type=int, default=BASE_SEED, help="the inputs' first test scenario")
    args = parser.parse_args(argv)
    pooled = pool_seeds([json.loads(path.read_text()) for path in args.results], args.algo)
    if not pooled:
        parser.error(f"the first input has no rows of {args.algo}")
    first = next(iter(pooled.values()))
    n_episodes = len(first["controllers"][first["reference"]["name"]])
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "benchmark.json").write_text(json.dumps(pooled, indent=1, default=float))
    sources = ", ".join(f"`{path}`" for path in args.results)
    (args.out / "benchmark.md").write_text(f"# Benchmark, {args.algo} seeds pooled\n\nFrom {sources} "
                                           f"(`benchmarks/pool_seeds.py`).\n\n{report_head(pooled)}"
                                           f"{markdown(pooled, n_episodes, args.base_seed)}")
    matplotlib.use("Agg")
    paired_figure(pooled, args.out / "paired_differences.png")
    print(report_head(pooled))


if __name__ == "__main__":
    main()
