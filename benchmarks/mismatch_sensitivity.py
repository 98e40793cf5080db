"""Which plant parameters a learner loses or gains on in `mismatch`, from a benchmark's stored rows.

    python benchmarks/mismatch_sensitivity.py docs/heading_conditions_200/benchmark.json --base-seed 100050 \
        [--env Parafoil9DOF-Heading-v0 ...] [--plot FILE]

The `mismatch` condition draws each scenario's payload mass, rigging angle, lift and drag scales from
`agents.evaluation.MISMATCH` while the reference keeps the nominal model. The plants are drawn again here
the way the benchmark drew them (the same env, the same scenario seeds: `--base-seed` must be the one the
results were evaluated at), and each learner's per-scenario excess over the reference (its seeds' mean score
minus the reference's, in the primary score's unit) is fitted by least squares on the four parameters, each
scaled to 0 at the low end and 1 at the high end of its range: a coefficient is how much the excess changes
across that parameter's whole range with the other three held. 95 % intervals from 2000 bootstrap draws of the
scenarios. The reference's own score is fitted the same way beside it (what the plant costs the reference).
"""

import argparse
import json
from pathlib import Path

import numpy as np

from agents.benchmark import BASE_SEED, PRIMARY, algo_label, algo_of, interval_panel, score
from agents.evaluation import MISMATCH, make_eval_env
from parafoil_env.envs import ENV_IDS, task_for

PARAMETERS = tuple(MISMATCH)          # payload_mass, rigging_deg, lift_scale, drag_scale


def plants(env_id, n_episodes, base_seed):
    """(n_episodes, 4) the plant parameters of the benchmark's `mismatch` scenarios, in PARAMETERS' order."""
    env = make_eval_env(env_id, n_episodes, "mismatch")
    env.reset(seed=base_seed)
    models = env.unwrapped.engine.sim.row_models
    env.close()
    return np.array([[getattr(m.params, k) for k in PARAMETERS] for m in models])


def range_fit(values, y, n_boot=2000, seed=0):
    """Least-squares coefficients of `y` on `values` (n, k), each column scaled to its MISMATCH range, with an
    intercept: (k,) coefficients and their (2, k) 95 % bootstrap interval over the rows."""
    lo, hi = np.array([MISMATCH[k] for k in PARAMETERS]).T
    design = np.column_stack([np.ones(len(y)), (values - lo) / (hi - lo)])

    def fit(rows):
        return np.linalg.lstsq(design[rows], y[rows], rcond=None)[0][1:]

    rng = np.random.default_rng(seed)
    boots = np.array([fit(rng.integers(0, len(y), len(y))) for _ in range(n_boot)])
    return fit(np.arange(len(y))), np.percentile(boots, [2.5, 97.5], axis=0)


def sensitivity(entry, env_id, values):
    """{label: (coefficients, interval)} for the reference's score and each learner's excess over it."""
    task = task_for(env_id).name
    reference = score(entry["controllers"][entry["reference"]["name"]], PRIMARY[task], task)
    if len(reference) != len(values):
        raise ValueError(f"{len(reference)} stored scenarios, {len(values)} plants drawn: --base-seed and the "
                         "results must be the same benchmark's")
    fits = {entry["reference"]["name"]: range_fit(values, reference)}
    for algo in entry["rl"]:
        seeds = [score(rows, PRIMARY[task], task) for label, rows in entry["controllers"].items()
                 if algo_of(label) == algo]
        fits[f"{algo_label(algo)} - reference"] = range_fit(values, np.mean(seeds, axis=0) - reference)
    return fits


def table(fits, unit):
    lines = [f"| {unit} across the range | " + " | ".join(f"{k} {MISMATCH[k][0]:g}-{MISMATCH[k][1]:g}"
                                                          for k in PARAMETERS) + " |",
             "|---|" + "---|" * len(PARAMETERS)]
    for label, (coefficients, (lo, hi)) in fits.items():
        lines.append(f"| {label} | " + " | ".join(f"{c:+.3g} [{a:+.3g}, {b:+.3g}]"
                                                 for c, a, b in zip(coefficients, lo, hi, strict=True)) + " |")
    return "\n".join(lines)


def plot(all_fits, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(all_fits), figsize=(5 * len(all_fits), 3.5), squeeze=False)
    for ax, (env_id, fits) in zip(axes[0], all_fits.items(), strict=True):
        rows = range(len(PARAMETERS))
        interval_panel(ax, PARAMETERS, {label: (rows, c, lo, hi) for label, (c, (lo, hi)) in fits.items()})
        task = task_for(env_id)
        ax.set_xlabel(f"{PRIMARY[task.name]} across the parameter's range")
        ax.set_title(f"{task.short_name()}, mismatch")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("results", type=Path, help="an agents.benchmark benchmark.json with `mismatch` entries")
    parser.add_argument("--base-seed", type=int, default=BASE_SEED, help="the results' first test scenario")
    parser.add_argument("--env", nargs="+", default=None, choices=ENV_IDS,
                        help="tasks (default: every task with a `mismatch` entry)")
    parser.add_argument("--plot", type=Path, help="a figure of the coefficients")
    args = parser.parse_args(argv)
    results = json.loads(args.results.read_text())
    env_ids = args.env or [key.split("|")[0] for key in results if key.endswith("|mismatch")]
    all_fits = {}
    for env_id in env_ids:
        entry = results.get(f"{env_id}|mismatch")
        if entry is None:
            parser.error(f"{args.results} has no {env_id}|mismatch entry")
        n = len(entry["controllers"][entry["reference"]["name"]])
        all_fits[env_id] = sensitivity(entry, env_id, plants(env_id, n, args.base_seed))
        task = task_for(env_id)
        print(f"### {task.short_name()}, mismatch, {n} scenarios from seed {args.base_seed}\n")
        print(table(all_fits[env_id], PRIMARY[task.name]) + "\n")
    if args.plot:
        plot(all_fits, args.plot)
    return all_fits


if __name__ == "__main__":
    main()
