"""How much of NDI's heading score the benchmark's hard conditions cost it: the room a learner has.

    python benchmarks/heading_room.py [--episodes 50] [--base-seed 100000] [--results docs/benchmark.json]

On the benchmark's heading test scenarios (the same seeds, commands and steady winds), NDI (best, the
benchmark's reference) is flown in each condition and beside it with what makes that condition hard
taken away: in `wind+turbulence` and `strong` the turbulence (the steady wind kept), in `mismatch`
the model error (NDI inverts each episode's own plant, `EnginePolicy(plant="known")`). The paired
per-scenario difference is what the condition costs NDI; a controller that undid all of it would score
about the oracle's IQM. Printed beside the stored rows (`--results`): NDI's interval, whose lower end
a learner's whole interval must lie below to count as better, and the learners' IQMs.
"""

import argparse
import json
from pathlib import Path

import numpy as np

from agents.benchmark import BASE_SEED, PRIMARY, iqm_ci, score
from agents.evaluation import CONDITIONS, evaluate
from baselines.policies import NDIHeadingPolicy

ENV_ID = "Parafoil9DOF-Heading-v0"
ORACLES = {   # condition -> (what is taken away, the env options, the NDI policy)
    "wind+turbulence": ("no turbulence", {**CONDITIONS["wind+turbulence"], "turbulence_w20": 0.0}, "nominal"),
    "strong": ("no turbulence", {**CONDITIONS["strong"], "turbulence_w20": 0.0}, "nominal"),
    "mismatch": ("plant known", CONDITIONS["mismatch"], "known"),
}


def heading_scores(condition, plant, n, base_seed):
    """NDI (best, estimated wind)'s per-scenario heading score in a condition (a name or env options)."""
    rows = evaluate(ENV_ID, lambda env: NDIHeadingPolicy(env, "best", wind="estimated", plant=plant),
                    condition, n, base_seed)
    return score(rows, PRIMARY["heading"], "heading")


def fmt(iqm, lo, hi):
    return f"{iqm:.3g} [{lo:.3g}, {hi:.3g}]"


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--base-seed", type=int, default=BASE_SEED)
    parser.add_argument("--results", type=Path, default=Path("docs/benchmark.json"))
    args = parser.parse_args()
    stored = json.loads(args.results.read_text())
    algos = sorted({a for c in CONDITIONS for a in stored[f"{ENV_ID}|{c}"]["rl"]})
    print(f"heading_excess_deg IQM [95 % interval] over the test scenarios (seeds {args.base_seed}...)\n")
    print("| condition | NDI (best) | NDI, the condition's difficulty taken away | paired mean cost (deg) | "
          + " | ".join(algos) + " |")
    print("|---|---|---|---|" + "---|" * len(algos))
    for condition in CONDITIONS:
        ndi = heading_scores(condition, "nominal", args.episodes, args.base_seed)
        entry = stored[f"{ENV_ID}|{condition}"]
        if not np.allclose(ndi, score(entry["controllers"]["NDI (best)"], PRIMARY["heading"], "heading"), rtol=1e-9):
            raise RuntimeError(f"NDI's rows in {condition} differ from the stored ones: other scenarios or code")
        cells = [fmt(*iqm_ci([ndi]))]
        if condition in ORACLES:
            label, options, plant = ORACLES[condition]
            easy = heading_scores(options, plant, args.episodes, args.base_seed)
            cells += [f"{label}: {fmt(*iqm_ci([easy]))}", f"{np.mean(ndi - easy):+.3g}"]
        else:
            cells += ["-", "-"]
        cells += [f"{entry['rl'][a]['iqm']:.3g}" if a in entry["rl"] else "-" for a in algos]
        print(f"| {condition} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
