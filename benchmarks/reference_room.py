"""How much of the analytic reference's score the benchmark's hard conditions cost it: a learner's room.

    python benchmarks/reference_room.py [--env Parafoil9DOF-Heading-v0 ...] [--episodes 50]
                                        [--base-seed 100000] [--results docs/benchmark.json] [--workers 2]

On each task's test scenarios (the benchmark's seeds, or others with `--base-seed`: the same commands or
targets and steady winds), the task's reference (`agents.evaluation.REFERENCES`: NDI, the orbit guidance,
the precision landing guidance) is flown in each condition and beside it with what makes that condition hard taken away:
in `wind+turbulence` and `strong` the turbulence (the steady wind kept), in `mismatch` the model error
(`plant="known"`: NDI inverts each episode's own plant and the landing guidance plans with it). The
paired per-scenario difference is what the condition costs the reference; a controller that undid all
of it would score about the oracle's IQM. On landing, a third column: the guidance that identifies the
plant in flight from its own sensors (`plant="identified"`, `baselines.plant_identification`, a bank over
the `mismatch` ranges), in every condition, and its paired mean difference from the reference: how much
of the room an analytic adaptation takes without an oracle (and what it costs where the plant is the
nominal one). Printed beside the stored rows (`--results`): the reference's interval, whose lower end a
learner's whole interval must lie below to count as better, and the learners' IQMs.
"""

import argparse
import json
import os
from pathlib import Path

import numpy as np

from agents.benchmark import BASE_SEED, PRIMARY, VALIDATION_SEED, iqm_ci, reference_name, score
from agents.evaluation import CONDITIONS, MISMATCH, REFERENCES, evaluate, in_processes
from baselines.landing import PrecisionLandingPolicy
from parafoil_env.envs import ENV_IDS, task_for

EASIER = {   # condition -> (what is taken away, the env options, the reference's plant)
    "wind+turbulence": ("no turbulence", {**CONDITIONS["wind+turbulence"], "turbulence_w20": 0.0}, "nominal"),
    "strong": ("no turbulence", {**CONDITIONS["strong"], "turbulence_w20": 0.0}, "nominal"),
    "mismatch": ("plant known", CONDITIONS["mismatch"], "known"),
}

# task -> (label, the reference adapting to the plant from its sensors)
ADAPTED = {"landing_zone": ("plant identified",
                            lambda env: PrecisionLandingPolicy(env, plant="identified", plant_ranges=MISMATCH))}


def scores(env_id, condition, make_controller, n, base_seed):
    """A controller's per-scenario primary score in a condition (a name of `CONDITIONS` or env options)."""
    task = task_for(env_id).name
    return score(evaluate(env_id, make_controller, condition, n, base_seed), PRIMARY[task], task)


def reference_scores(env_id, condition, plant, n, base_seed):
    """The reference's per-scenario primary score in a condition, its NDI and guidance on `plant`."""
    return scores(env_id, condition, lambda env: REFERENCES[task_for(env_id).name][1](env, plant), n, base_seed)


def fmt(iqm, lo, hi):
    return f"{iqm:.3g} [{lo:.3g}, {hi:.3g}]"


def condition_scores(env_id, condition, n, base_seed):
    """Per-scenario scores in a condition: (the reference, the reference with the difficulty taken away or
    None, the task's adapting reference or None)."""
    hard = reference_scores(env_id, condition, "nominal", n, base_seed)
    easy = reference_scores(env_id, EASIER[condition][1], EASIER[condition][2], n, base_seed) \
        if condition in EASIER else None
    adapted = ADAPTED.get(task_for(env_id).name)
    return hard, easy, scores(env_id, condition, adapted[1], n, base_seed) if adapted else None


def room_table(env_id, stored, n, base_seed, workers=1):
    """Markdown lines: per condition the reference, the reference with the difficulty taken away, the
    paired mean cost and the stored learners' IQMs (the conditions evaluated in `workers` processes)."""
    task = task_for(env_id).name
    reference = reference_name(env_id)
    algos = sorted({a for c in CONDITIONS for a in stored[f"{env_id}|{c}"]["rl"]})
    adapted = ADAPTED.get(task)
    extra = [f"{adapted[0]} (paired mean difference)"] if adapted else []
    scenarios = {BASE_SEED: "the test scenarios", VALIDATION_SEED: "the validation scenarios"}.get(
        base_seed, "the scenarios")
    columns = ["condition", reference, "the same, the condition's difficulty taken away", "paired mean cost",
               *extra, *algos]
    lines = [f"{env_id}: {PRIMARY[task]} IQM [95 % interval] over {scenarios} (seeds {base_seed}...)", "",
             "| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    evaluated = in_processes(condition_scores, [(env_id, c, n, base_seed) for c in CONDITIONS], workers)
    for condition, (hard, easy, own) in zip(CONDITIONS, evaluated, strict=True):
        entry = stored[f"{env_id}|{condition}"]
        kept = score(entry["controllers"][reference], PRIMARY[task], task)
        if kept.shape != hard.shape or not np.allclose(hard, kept, rtol=1e-9):
            raise RuntimeError(f"the reference's rows in {condition} differ from the stored ones ({kept.size} "
                               f"episodes stored, {hard.size} here): other scenarios, episodes or code")
        cells = [fmt(*iqm_ci([hard]))]
        if easy is not None:
            cells += [f"{EASIER[condition][0]}: {fmt(*iqm_ci([easy]))}", f"{np.mean(hard - easy):+.3g}"]
        else:
            cells += ["-", "-"]
        if own is not None:
            cells.append(f"{fmt(*iqm_ci([own]))} ({np.mean(own - hard):+.3g})")
        cells += [f"{entry['rl'][a]['iqm']:.3g}" if a in entry["rl"] else "-" for a in algos]
        lines.append(f"| {condition} | " + " | ".join(cells) + " |")
    return lines


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", nargs="+", default=list(ENV_IDS.values()))
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--base-seed", type=int, default=BASE_SEED)
    parser.add_argument("--results", type=Path, default=Path("docs/benchmark.json"))
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                        help="processes evaluating the conditions (default one per core; the same table)")
    args = parser.parse_args()
    stored = json.loads(args.results.read_text())
    for env_id in args.env:
        print("\n".join(room_table(env_id, stored, args.episodes, args.base_seed, args.workers)) + "\n", flush=True)


if __name__ == "__main__":
    main()
