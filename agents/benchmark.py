"""The benchmark: random, NDI, guidance, PPO and SAC on the three tasks in four conditions.

    python -m agents.benchmark                  # trained runs in runs/, 50 scenarios, writes docs/
    python -m agents.benchmark --pretrained     # the committed agents in agents/pretrained/
    python -m agents.benchmark --quick          # train tiny agents and run everything end to end

Every controller meets the same scenario seeds (paired comparisons). For RL the
interquartile mean (IQM) over all training-seed x scenario scores is given with a
95% stratified-bootstrap interval, the IQM's paired difference to the task's analytic baseline
(its interval drawn over the shared scenarios), and the probability that RL beats the baseline on a
paired scenario.
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import os
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.stats import trim_mean

from agents import run_record
from agents.evaluation import (
    CONDITIONS,
    FRAME_SKIP,
    REFERENCES,
    STRONGER,
    AgentFactory,
    RandomController,
    SB3Controller,
    env_options_of,
    evaluate,
    in_processes,
    make_eval_env,
    observation_options,
)
from agents.features import Features
from agents.hybrid import ResidualController, YawRateController
from agents.training import ALGOS, base_algorithm, load_hyperparams, run_name
from baselines.landing import PrecisionLandingPolicy
from baselines.policies import LandingPolicy, NDIHeadingPolicy, OrbitPolicy
from parafoil_env.envs import ENV_IDS, task_for

BASE_SEED = 100_000           # test scenario seeds, disjoint from training and EvalCallback seeds
VALIDATION_SEED = 300_000     # validation scenarios: choosing the pretrained seed, ablations (never the test set)
VALIDATION_EPISODES = 50      # how many of them choose each run's checkpoint and the pretrained seed
# the score each task is ranked by (lower is better) and the columns of its table
PRIMARY = {"heading": "heading_excess_deg", "height_loss": "time_s", "landing_zone": "miss_m"}
COLUMNS = {
    "heading": ["return", "heading_excess_deg", "heading_rms_deg", "settling_s", "overshoot_deg", "mean_abs_delta_a",
                "brake_travel"],
    "height_loss": ["return", "success", "time_s", "max_distance_m"],
    "landing_zone": ["return", "success", "miss_m", "cep50_m", "cep90_m", "touchdown_vertical_m_s",
                     "touchdown_horizontal_m_s"],
}


def analytic_controllers(env_id):
    """The analytic rows of a task; the first after `random` is the reference RL is ranked against
    (`evaluation.REFERENCES`: the wind estimated from the sensors). The oracle rows read the
    environment's steady wind (an upper reference no real system has)."""
    task = task_for(env_id).name
    name, reference = REFERENCES[task]
    out = {"random": lambda env: RandomController(env), name: reference}
    if task == "heading":
        out["NDI (paper)"] = lambda env: NDIHeadingPolicy(env, "paper", wind="estimated")
        out["NDI (best, oracle wind)"] = lambda env: NDIHeadingPolicy(env, "best")
    elif task == "height_loss":
        out["orbit by heading (oracle wind)"] = lambda env: OrbitPolicy(env)
    else:
        out["precision guidance (oracle wind)"] = lambda env: PrecisionLandingPolicy(env, wind="oracle")
        out["T-approach (oracle wind)"] = lambda env: LandingPolicy(env)
    out.update(STRONGER.get(task, {}))
    return out


def reference_name(env_id):
    return REFERENCES[task_for(env_id).name][0]


def pretrained_path(algo, env_id):
    """agents/pretrained/<algo>_<task> (add .zip for the model, .pkl for its normalisation)."""
    return Path(__file__).parent / "pretrained" / f"{algo}_{task_for(env_id).short_name()}"


def training_hyperparameters(model_path):
    """The resolved hyperparameters of a model's training run: its run's config.yml (beside it, or the run's
    for a periodic checkpoint in <run>/checkpoints/), or <pretrained>.yml."""
    import yaml

    model_path = Path(model_path)
    run = model_path.parent.parent if model_path.parent.name == "checkpoints" else model_path.parent
    for config in (run / "config.yml", model_path.with_suffix(".yml")):
        if config.exists():
            return yaml.safe_load(config.read_text())["hyperparameters"]
    raise FileNotFoundError(f"no config.yml beside {model_path} to read its training settings from")


def controller_for(algo, env_id, model, norm):
    """env -> controller for a trained agent, with the observation features it was trained on (a
    residual hybrid flies on its reference, a yaw-rate hybrid through NDI's inner loop)."""
    hyperparameters = training_hyperparameters(model)
    features = Features(env_id, hyperparameters.get("features", ()))
    options = observation_options(hyperparameters.get("env_kwargs"))
    if algo.endswith("_residual"):
        scale, on = float(hyperparameters["residual_scale"]), hyperparameters.get("residual_on")
        return AgentFactory(lambda env: ResidualController(env, algo, model, norm, scale, env_id, features, on),
                            options)
    if algo.endswith("_yawrate"):
        yaw_rate_max = math.radians(hyperparameters["yaw_rate_max_deg"])
        return AgentFactory(lambda env: YawRateController(env, algo, model, norm, yaw_rate_max, features), options)
    agent = SB3Controller(algo, model, norm, features)
    return AgentFactory(lambda env: copy.copy(agent), options)  # the model shared, the previous actions not


def algo_label(algo):
    """A table's name of a learned algorithm ('ppo_yawrate' -> 'PPO yaw-rate')."""
    base, _, hybrid = algo.partition("_")
    return base.upper() + {"": "", "residual": " residual", "yawrate": " yaw-rate"}[hybrid]


def algo_of(label):
    """The learned algorithm of a controller label ('sac-seed2' -> 'sac'); None for an analytic controller."""
    head = label.split("-")[0]
    return head if head in ALGOS else None


CHECKPOINTS = {"best": ("best_model.zip", "best_vecnormalize.pkl"), "final": ("final_model.zip", "vecnormalize.pkl")}


def find_models(runs, algo, env_id, seeds, pretrained, checkpoint="validation", n_validation=VALIDATION_EPISODES):
    """[(label, model zip, vecnormalize pkl)] of the trained agents to evaluate: per run the
    `checkpoint` ("best": EvalCallback's best, "final", or "validation": of the two, the one with
    the better `validation_score` on `n_validation` scenarios); a run without the one asked for uses
    the one it has."""
    if pretrained:
        base = pretrained_path(algo, env_id)
        return [(f"{algo}-pretrained", base.with_suffix(".zip"), base.with_suffix(".pkl"))] \
            if base.with_suffix(".zip").exists() else []
    found = []
    for seed in seeds:
        chosen = chosen_checkpoint(Path(runs) / run_name(algo, env_id, seed), algo, env_id, checkpoint, n_validation)
        if chosen:
            found.append((f"{algo}-seed{seed}", *chosen))
    return found


def saved_checkpoints(run):
    """{name: (model zip, vecnormalize pkl)} of the `CHECKPOINTS` a run directory holds with both files."""
    return {name: (run / model, run / norm) for name, (model, norm) in CHECKPOINTS.items()
            if (run / model).exists() and (run / norm).exists()}


def chosen_checkpoint(run, algo, env_id, checkpoint="validation", n_validation=VALIDATION_EPISODES):
    """(model zip, vecnormalize pkl) of one run directory by `find_models`' rule, None if it holds
    no model with its normalisation."""
    saved = saved_checkpoints(run)
    if checkpoint in saved:
        return saved[checkpoint]
    if len(saved) < 2:
        return next(iter(saved.values()), None)
    return min(saved.values(), key=lambda m: validation_score(env_id, algo, *m, n_validation))


def validation_scores(env_id, make_controller, n_episodes, frame_skip=FRAME_SKIP):
    """Per-episode primary scores on the first `n_episodes` validation scenarios (seeds VALIDATION_SEED...),
    one row per condition (CONDITIONS' order)."""
    task = task_for(env_id).name
    return np.array([score(evaluate(env_id, make_controller, condition, n_episodes, VALIDATION_SEED, frame_skip),
                           PRIMARY[task], task) for condition in CONDITIONS])


def validation_score(env_id, algo, model, norm, n_episodes, frame_skip=FRAME_SKIP):
    """Mean primary score over every condition on the validation scenarios (seeds VALIDATION_SEED...,
    disjoint from the test scenarios), cached in the run's validation.json under the checkpoint's
    name, keyed by its files' SHA-256, the number of scenarios and the frame skip."""
    import hashlib

    cache_path = Path(model).with_name("validation.json")
    cache = json.loads(cache_path.read_text()) if cache_path.exists() else {}
    key = {"sha256": [hashlib.sha256(Path(f).read_bytes()).hexdigest() for f in (model, norm)],
           "episodes": n_episodes, "validation_seed": VALIDATION_SEED, "frame_skip": frame_skip}
    cached = cache.get(Path(model).name, {})
    if {k: cached.get(k) for k in key} != key:
        make = controller_for(algo, env_id, model, norm)
        value = float(validation_scores(env_id, make, n_episodes, frame_skip).mean())
        cache[Path(model).name] = cached = {**key, "score": value}
        cache_path.write_text(json.dumps(cache, indent=1))
    return cached["score"]


def score(rows, key, task):
    """Per-episode scores, lower is better (failures of height loss count as the time limit)."""
    if task == "height_loss":
        return np.array([r["time_s"] if r["success"] else HEIGHT_LOSS_LIMIT_S for r in rows])
    return np.array([r[key] for r in rows], dtype=float)


def iqm_ci(per_seed, n_boot=2000, seed=0):
    """IQM over pooled seed x episode scores and its 95% stratified-bootstrap interval."""
    rng = np.random.default_rng(seed)
    pooled = np.concatenate(per_seed)
    boots = []
    for _ in range(n_boot):
        sample = np.concatenate([s[rng.integers(0, s.size, s.size)] for s in per_seed])
        boots.append(trim_mean(sample, 0.25))
    return float(trim_mean(pooled, 0.25)), float(np.percentile(boots, 2.5)), float(np.percentile(boots, 97.5))


def paired_difference(per_seed, reference_scores, n_boot=2000, seed=0):
    """The learner's IQM over its pooled seed x scenario scores minus the reference's IQM, with a 95 %
    percentile-bootstrap interval that draws the scenarios, the same draw for every seed and for the
    reference (the rows are paired: the same scenario seeds), so what makes a scenario hard for both
    cancels. Entirely below 0: the learner is better on these scenarios."""
    scores = np.stack(per_seed)
    if scores.shape[1:] != np.shape(reference_scores):
        raise ValueError(f"paired scores need one row of {np.size(reference_scores)} scenarios per seed, "
                         f"got {scores.shape}")

    def difference(scenarios):                    # scenarios: (..., n) indices, one draw per leading index
        learner = np.moveaxis(scores[:, scenarios], 0, -2)
        return trim_mean(learner.reshape(*scenarios.shape[:-1], -1), 0.25, axis=-1) \
            - trim_mean(reference_scores[scenarios], 0.25, axis=-1)

    n = scores.shape[1]
    boots = difference(np.random.default_rng(seed).integers(0, n, (n_boot, n)))   # one scenario holds too
    return float(difference(np.arange(n))), float(np.percentile(boots, 2.5)), float(np.percentile(boots, 97.5))


def landing_extras(rows):
    miss = np.array([r["miss_m"] for r in rows])
    return {"cep50_m": float(np.percentile(miss, 50)), "cep90_m": float(np.percentile(miss, 90))}


def table_row(name, rows, task):
    cells = {}
    for col in COLUMNS[task]:
        if col in ("cep50_m", "cep90_m"):
            cells[col] = landing_extras(rows)[col]
        elif col == "success":
            cells[col] = float(np.mean([r["success"] for r in rows]))
        else:
            vals = np.array([r[col] for r in rows], dtype=float)
            cells[col] = float(np.nanmean(vals)) if np.isfinite(vals).any() else math.nan
    return name, cells


def evaluate_block(env_id, condition, models, n_episodes, base_seed, frame_skip):
    """The benchmark's entry for one task and condition: every analytic controller and every agent of
    `models` ({algo: [(label, model zip, vecnormalize pkl)]}) on the same scenarios."""
    task = task_for(env_id).name
    entry = {"controllers": {}, "rl": {}}
    for name, make in analytic_controllers(env_id).items():
        entry["controllers"][name] = evaluate(env_id, make, condition, n_episodes, base_seed, frame_skip)
    ref = score(entry["controllers"][reference_name(env_id)], PRIMARY[task], task)
    iqm, lo, hi = iqm_ci([ref])
    entry["reference"] = {"name": reference_name(env_id), "iqm": iqm, "ci95": [lo, hi]}
    for algo, found in models.items():
        for label, model, norm in found:
            entry["controllers"][label] = evaluate(env_id, controller_for(algo, env_id, model, norm), condition,
                                                   n_episodes, base_seed, frame_skip)
        if found:
            entry["rl"][algo] = learner_summary(algo, entry["controllers"], ref, task,
                                                {label: Path(model).name for label, model, _ in found})
    return entry


def learner_summary(algo, controllers, reference_scores, task, checkpoints):
    """The `rl` entry of `algo` from its seeds' rows among `controllers` ({label: rows}): IQM of the pooled
    primary scores with its interval, its `paired_difference` to the reference's `reference_scores`, the mean
    over seeds of the fraction of scenarios it beats them on, the pooled table row, and each seed's
    `checkpoints` file."""
    labels = [label for label in controllers if algo_of(label) == algo]
    per_seed = [score(controllers[label], PRIMARY[task], task) for label in labels]
    iqm, lo, hi = iqm_ci(per_seed)
    difference, d_lo, d_hi = paired_difference(per_seed, reference_scores)
    pooled_rows = [row for label in labels for row in controllers[label]]
    return {"iqm": iqm, "ci95": [lo, hi], "paired": {"difference": difference, "ci95": [d_lo, d_hi]},
            "p_beats_reference": float(np.mean([np.mean(s < reference_scores) for s in per_seed])),
            "seeds": len(per_seed), "pooled": table_row(algo, pooled_rows, task)[1], "checkpoints": checkpoints}


def pool_seeds(stored, algo):
    """One benchmark result from several (`stored`: results on the same scenarios, their analytic reference
    equal by `close`) with the seeds of `algo` from all of them pooled: each (task, condition) where every
    result has `algo`, the first's analytic rows, every seed's rows (a seed label in two results is an error)
    and their `learner_summary`."""
    pooled = {}
    for key, entry in stored[0].items():
        if not all(algo in other.get(key, {}).get("rl", {}) for other in stored):
            continue
        controllers = {name: rows for name, rows in entry["controllers"].items() if algo_of(name) is None}
        checkpoints, runs = {}, []
        for other in stored:
            if not close(other[key]["reference"], entry["reference"]):
                raise ValueError(f"{key}: the results were scored against different references")
            for name, rows in other[key]["controllers"].items():
                if algo_of(name) == algo:
                    if name in controllers:
                        raise ValueError(f"{key}: {name} is in more than one of the results")
                    controllers[name] = rows
            checkpoints.update(other[key]["rl"][algo]["checkpoints"])
            runs += other[key]["rl"][algo].get("runs", [])
        task = task_for(key.split("|")[0]).name
        ref = score(controllers[entry["reference"]["name"]], PRIMARY[task], task)
        rl = learner_summary(algo, controllers, ref, task, checkpoints)
        pooled[key] = {"controllers": controllers, "rl": {algo: {**rl, "runs": runs} if runs else rl},
                       "reference": entry["reference"]}
    return pooled


def benchmark(env_ids, conditions, n_episodes, runs, seeds, pretrained, frame_skip=FRAME_SKIP, base_seed=BASE_SEED,
              baselines_only=False, algos=ALGOS, checkpoint="validation", workers=1, n_validation=VALIDATION_EPISODES):
    """Per-episode rows of every controller (the analytic ones and the `algos`, each run's `checkpoint`
    as `find_models` picks it on `n_validation` validation scenarios, whatever the number of test
    scenarios) on the same scenarios (seeds base_seed, base_seed + 1, ...); the (task, condition)
    entries evaluated in `workers` processes, the same rows as in one."""
    blocks = []
    for env_id in env_ids:
        models = {} if baselines_only else {
            algo: find_models(runs, algo, env_id, seeds, pretrained, checkpoint, n_validation) for algo in algos}
        blocks += [(env_id, condition, models, n_episodes, base_seed, frame_skip) for condition in conditions]
    results = {}
    for (env_id, condition, models, *_), entry in zip(blocks, in_processes(evaluate_block, blocks, workers),
                                                      strict=True):
        if not pretrained:       # the training runs behind each learned row: its curves and times
            for algo, rl in entry["rl"].items():
                rl["runs"] = [str(Path(model).parent) for _, model, _ in models[algo]]
        results[f"{env_id}|{condition}"] = entry
    return results


def training_runs(results):
    """The run directories behind the learned rows of `results` (stored rows included after an update:
    each row names its own), in order of first appearance."""
    return list(dict.fromkeys(run for entry in results.values() for rl in entry["rl"].values()
                              for run in rl.get("runs", ())))


def quick_warm_start(algo, env_id):
    """`--quick`'s overrides: an entry's warm start cut to one round just long enough (its law kept)."""
    from agents.warm_start import TAIL

    warm = load_hyperparams(algo, env_id).get("warm_start")
    return {} if warm is None else {"warm_start": {**warm, "rounds": 1, "steps": TAIL + 1, "epochs": 1}}


def training_runs_section(results, out):
    """The 'Training runs' section of benchmark.md, and out/learning_curves.png: the learned rows' runs as
    out/training_runs.json records them, refreshed from the runs on this machine. Empty, and no figure, where
    the record holds none of them (analytic or pretrained rows only, or an update on a machine without the
    runs and with no record)."""
    runs = training_runs(results)
    present = [run for run in runs if Path(run, "progress.csv").exists()]
    path = out / "training_runs.json"
    record = run_record.add(present, path) if present else run_record.load(path)
    shown = {run: record[run] for run in runs if run in record}
    if not shown:
        return ""
    prefixes = tuple(dict.fromkeys(f"{Path(run).parent}/" for run in shown))
    run_record.plot(shown, out / "learning_curves.png", prefixes)
    return "\n## Training runs\n\n" + run_record.training_times(shown, prefixes)


HEIGHT_LOSS_LIMIT_S = task_for("height_loss").max_episode_seconds


def markdown(results, n_episodes, base_seed=BASE_SEED):
    lines = [f"Each row: mean over {n_episodes} fixed scenarios (seeds {base_seed}...). RL rows per training seed; "
             "the IQM line pools seeds x scenarios of the primary score (lower is better; height loss: time to "
             f"lose the height, failures counted as {HEIGHT_LOSS_LIMIT_S:g} s) with a 95% stratified-bootstrap "
             "interval, and "
             "P(beat) is the fraction of paired scenarios where RL scores better than the analytic reference.\n"]
    for key, entry in results.items():
        env_id, condition = key.split("|")
        task = task_for(env_id).name
        cols = COLUMNS[task]
        lines.append(f"\n### {env_id}, {condition}\n")
        lines.append("| controller | " + " | ".join(cols) + " |")
        lines.append("|---|" + "---:|" * len(cols))
        for name, rows in entry["controllers"].items():
            _, cells = table_row(name, rows, task)
            lines.append(f"| {name} | " + " | ".join(f"{cells[c]:.3g}" for c in cols) + " |")
        for algo, rl in entry["rl"].items():
            lines.append(f"| **{algo.upper()} IQM ({rl['seeds']} seeds)**: {PRIMARY[task]} {rl['iqm']:.3g} "
                         f"[{rl['ci95'][0]:.3g}, {rl['ci95'][1]:.3g}], P(beat {reference_name(env_id)}) = "
                         f"{rl['p_beats_reference']:.2f} |" + " |" * len(cols))
        if entry["rl"]:        # rows stored before the choice on validation used the EvalCallback's best
            lines.append("\nCheckpoints: " + "; ".join(
                ", ".join(f"{label} {name}" for label, name in rl["checkpoints"].items()) if "checkpoints" in rl
                else f"{algo} best_model.zip" for algo, rl in entry["rl"].items()) + "\n")
    return "\n".join(lines) + "\n"


GAPS_NOTE = ("Each learner's 95 % interval's top minus the reference's interval's bottom, in the primary "
             "score's unit: below 0 the verdict is 'better'.")


def gap_to_better(rl, reference):
    """How far `rl` is from 'better' by `verdict`'s rule: the top of its 95 % interval minus the bottom of
    the reference's (below 0: better)."""
    return rl["ci95"][1] - reference["ci95"][0]


def verdict(rl, reference):
    """'better' / 'worse' where the 95 % intervals of the IQMs do not overlap, else 'within 5 %' of
    the reference's IQM or 'tie' (lower scores are better)."""
    if gap_to_better(rl, reference) < 0:
        return "better"
    if rl["ci95"][0] > reference["ci95"][1]:
        return "worse"
    return "within 5 %" if abs(rl["iqm"] - reference["iqm"]) <= 0.05 * abs(reference["iqm"]) else "tie"


def paired_verdict(rl):
    """'better' / 'worse' where the interval of the paired difference (`paired_difference`) excludes 0,
    else 'tie'."""
    lo, hi = rl["paired"]["ci95"]
    return "better" if hi < 0 else "worse" if lo > 0 else "tie"


def algos_in(results):
    """The algorithms with rows in `results`, in ALGOS's order."""
    return [a for a in ALGOS if any(a in e["rl"] for e in results.values())]


def learner_table(results, cell, align="---:"):
    """One line per task and condition, one column per algorithm: `cell(rl, entry)` of each algorithm's `rl`
    entry ('-' where it has none)."""
    algos = algos_in(results)
    lines = ["| task | condition | score | " + " | ".join(algo_label(a) for a in algos) + " |",
             "|---|---|---|" + f"{align}|" * len(algos)]
    for key, entry in results.items():
        env_id, condition = key.split("|")
        task = task_for(env_id)
        cells = ["-" if (rl := entry["rl"].get(a)) is None else cell(rl, entry) for a in algos]
        lines.append(f"| {task.short_name()} | {condition} | {PRIMARY[task.name]} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def gaps(results):
    """Each algorithm's `gap_to_better` per task and condition, in the primary score's unit."""
    return learner_table(results, lambda rl, entry: f"{gap_to_better(rl, entry['reference']):+.3g}")


PAIRED_NOTE = ("Each learner's IQM minus the reference's on the same scenarios, with a 95 % interval that "
               "draws the scenarios together for the learner's seeds and the reference (the rows are paired), "
               "and its verdict: better or worse where the interval excludes 0. The headline's verdict compares "
               "the two IQMs' own intervals, as the goal is written, and ignores the pairing.")


def paired_differences(results):
    """Each algorithm's paired difference to the reference per task and condition, its interval and
    `paired_verdict`."""
    def cell(rl, _):
        d, (lo, hi) = rl["paired"]["difference"], rl["paired"]["ci95"]
        return f"{d:+.3g} [{lo:+.3g}, {hi:+.3g}]: {paired_verdict(rl)}"

    return learner_table(results, cell, align="---")


def headline(results):
    """One line per task and condition: the reference's and each algorithm's IQM [95 % CI] of the
    primary score, with the verdict against the reference (and CEP50 / CEP90 for landing)."""
    algos = algos_in(results)
    lines = ["| task | condition | score (lower is better) | reference | "
             + " | ".join(algo_label(a) for a in algos) + " |",
             "|---|---|---|---|" + "---|" * len(algos)]
    for key, entry in results.items():
        env_id, condition = key.split("|")
        task = task_for(env_id).name

        def cell(stats, cells, task=task):
            text = f"{stats['iqm']:.3g} [{stats['ci95'][0]:.3g}, {stats['ci95'][1]:.3g}]"
            if task == "landing_zone":
                text += f", CEP {cells['cep50_m']:.3g} / {cells['cep90_m']:.3g} m"
            return text

        ref = entry["reference"]
        cells = [cell(ref, table_row(ref["name"], entry["controllers"][ref["name"]], task)[1])]
        for algo in algos:
            rl = entry["rl"].get(algo)
            cells.append("-" if rl is None else f"{cell(rl, rl['pooled'])}: {verdict(rl, ref)} ({rl['seeds']} seeds)")
        lines.append(f"| {task_for(env_id).short_name()} | {condition} | {PRIMARY[task]} | {ref['name']}: "
                     + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def report_head(results):
    """`benchmark.md`'s sections above its full tables: the headline, each learner's distance to 'better'
    and its paired difference to the reference."""
    return f"## Headline: IQM [95 % CI], verdict against the reference\n\n{headline(results)}\n" \
        f"## Distance to 'better'\n\n{GAPS_NOTE}\n\n{gaps(results)}\n" \
        f"## Paired difference to the reference\n\n{PAIRED_NOTE}\n\n{paired_differences(results)}\n## All rows\n\n"


def close(a, b, rtol=1e-6):
    """Equal as stored up to `rtol` in every number (NaN equal to NaN): another machine's rounding passes
    (the landing guidance's misses move by about 1e-11 m between two x86-64 machines)."""
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(close(a[k], b[k], rtol) for k in a)
    if isinstance(a, list | tuple):
        return isinstance(b, list | tuple) and len(a) == len(b) and \
            all(close(x, y, rtol) for x, y in zip(a, b, strict=True))
    numbers = all(isinstance(v, int | float) and not isinstance(v, bool) for v in (a, b))
    if numbers:
        return (math.isnan(a) and math.isnan(b)) or math.isclose(a, b, rel_tol=rtol, abs_tol=1e-9)
    return a == b


def merge(stored, results, algos):
    """`stored` with the rows of `results` (an evaluation of some tasks, conditions and `algos`) in place
    of its own: the analytic rows evaluated again must equal the stored ones (the same scenarios and
    code; `close`), else the stored learned rows would be compared against another reference. The
    stored analytic rows are kept; an analytic row new to `stored` is added after them."""
    merged = dict(stored)
    for key, entry in results.items():
        if key not in stored:
            merged[key] = entry
            continue
        old = stored[key]
        analytic = [name for name in entry["controllers"] if algo_of(name) is None]
        changed = [name for name in analytic
                   if name in old["controllers"] and not close(old["controllers"][name], entry["controllers"][name])]
        if changed or not close(old["reference"], entry["reference"]):
            raise ValueError(f"{key}: the analytic rows {changed or [old['reference']['name']]} differ from the "
                             "stored ones; evaluate every controller again instead of updating")
        controllers = {name: rows for name, rows in old["controllers"].items() if algo_of(name) not in algos}
        controllers.update((name, rows) for name, rows in entry["controllers"].items()
                           if algo_of(name) or name not in old["controllers"])
        # analytic rows first in their stored order, then the learned ones by algorithm and label
        order = sorted(controllers, key=lambda name: (-1, "") if algo_of(name) is None
                       else (ALGOS.index(algo_of(name)), name))
        rl = {**old["rl"], **entry["rl"]}
        merged[key] = {"controllers": {name: controllers[name] for name in order},
                       "rl": {algo: rl[algo] for algo in ALGOS if algo in rl}, "reference": old["reference"]}
    return merged


def trajectory_figure(env_ids, runs, seeds, pretrained, path, frame_skip=FRAME_SKIP, base_seed=BASE_SEED,
                      baselines_only=False, checkpoint="validation", n_validation=VALIDATION_EPISODES):
    """Ground tracks (and heading for the heading task) of every controller on scenario 0."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(env_ids), figsize=(5.5 * len(env_ids), 5), squeeze=False)
    for ax, env_id in zip(axes[0], env_ids, strict=True):
        makers = dict(analytic_controllers(env_id))
        for algo in () if baselines_only else ALGOS:
            for label, model, norm in find_models(runs, algo, env_id, seeds, pretrained, checkpoint,
                                                         n_validation)[:1]:
                makers[label] = controller_for(algo, env_id, model, norm)
        for name, make in makers.items():
            env = make_eval_env(env_id, 1, "nominal", frame_skip, env_options_of(make))
            ctl = make(env)
            obs, info = env.reset(seed=base_seed)
            track = [info["state"][0, :3].copy()]
            start = np.ones(1, dtype=bool)
            while True:
                action, _ = ctl.predict(obs, episode_start=start)
                start[:] = False
                obs, _, term, trunc, info = env.step(action)
                if term[0] or trunc[0]:
                    track.append(info["final_info"]["state"][0, :3])
                    break
                track.append(info["state"][0, :3].copy())
            track = np.array(track)
            ax.plot(track[:, 1], track[:, 0], label=name, lw=1.0)
        target = env.unwrapped.engine.target(0)
        if target is not None:
            ax.plot(target[1], target[0], "k*", ms=12, label="target / zone centre")
        ax.set_title(f"{task_for(env_id).short_name()}, scenario {base_seed}")
        ax.set_xlabel("east (m)")
        ax.set_ylabel("north (m)")
        ax.axis("equal")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def interval_panel(ax, categories, series, colors=None):
    """Horizontal 95 % intervals on `ax`, one row per category and one offset marker per series
    ({label: (row indices into `categories`, values, lows, highs)}), a line at 0; `colors` ({label: colour})
    keeps a series' colour across panels."""
    for k, (label, (rows, values, lows, highs)) in enumerate(series.items()):
        values, lows, highs = (np.asarray(a, dtype=float) for a in (values, lows, highs))
        y = np.asarray(rows) + (k - (len(series) - 1) / 2) * 0.8 / len(series)
        ax.errorbar(values, y, xerr=[values - lows, highs - values], fmt="o", ms=4, capsize=2,
                    color=(colors or {}).get(label, f"C{k}"), label=label)
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_yticks(range(len(categories)), categories)
    ax.invert_yaxis()
    ax.grid(alpha=0.3)


def paired_figure(results, path):
    """`paired_differences` as a picture: one panel per task, each learner's paired difference to the reference
    with its 95 % interval per condition; left of 0 is better."""
    import matplotlib.pyplot as plt

    tasks = list(dict.fromkeys(key.split("|")[0] for key in results))
    colors = {algo_label(a): f"C{k}" for k, a in enumerate(algos_in(results))}
    fig, axes = plt.subplots(1, len(tasks), figsize=(4.5 * len(tasks), 4), squeeze=False)
    for ax, env_id in zip(axes[0], tasks, strict=True):
        task = task_for(env_id)
        conditions = [key.split("|")[1] for key in results if key.startswith(f"{env_id}|")]
        series = {}
        for algo in algos_in(results):
            found = [(row, rl["paired"]) for row, c in enumerate(conditions)
                     if (rl := results[f"{env_id}|{c}"]["rl"].get(algo)) is not None]
            if found:
                series[algo_label(algo)] = ([row for row, _ in found], [p["difference"] for _, p in found],
                                            *zip(*(p["ci95"] for _, p in found), strict=True))
        interval_panel(ax, conditions, series, colors)
        ax.set_xlabel(f"{PRIMARY[task.name]}, learner - {results[f'{env_id}|{conditions[0]}']['reference']['name']}")
        ax.set_title(task.short_name())
    shown = {label: handle for ax in axes[0] for handle, label in zip(*ax.get_legend_handles_labels(), strict=True)}
    if shown:                                     # every learner once (one colour each in every panel)
        axes[0][0].legend(shown.values(), shown.keys(), fontsize=7)
    fig.suptitle("IQM minus the reference's on the same scenarios\n95 % interval over the scenarios; left of 0: "
                 "better", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def export_pretrained(env_ids, runs, seeds, n_validation, algos=ALGOS, checkpoint="validation"):
    """Copy the training seed with the best `validation_score` per task and algorithm to
    agents/pretrained/, with its config (<name>.yml) and why (<name>.txt)."""
    import shutil

    dest = Path(__file__).parent / "pretrained"
    dest.mkdir(exist_ok=True)
    for env_id in env_ids:
        for algo in algos:
            models = find_models(runs, algo, env_id, seeds, False, checkpoint, n_validation)
            if not models:
                continue
            scores = {label: validation_score(env_id, algo, model, norm, n_validation) for label, model, norm in models}
            best = min(models, key=lambda m: scores[m[0]])
            base = pretrained_path(algo, env_id)
            shutil.copy(best[1], base.with_suffix(".zip"))
            shutil.copy(best[2], base.with_suffix(".pkl"))
            shutil.copy(Path(best[1]).with_name("config.yml"), base.with_suffix(".yml"))
            listing = ", ".join(f"{label} {value:.4g}" for label, value in scores.items())
            base.with_suffix(".txt").write_text(
                f"from {best[1]} ({best[0]}): the best mean {PRIMARY[task_for(env_id).name]} over the conditions "
                f"on {n_validation} validation scenarios (seeds {VALIDATION_SEED}...): {listing}\n")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=50, help="test scenarios per task and condition")
    parser.add_argument("--validation-episodes", type=int, default=VALIDATION_EPISODES,
                        help="validation scenarios that choose each run's checkpoint and the pretrained seed "
                             f"(default {VALIDATION_EPISODES}, whatever --episodes is)")
    parser.add_argument("--runs", default="runs/final", help="training run directories (the sweep's --out)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4], help="training seeds")
    parser.add_argument("--out", type=Path, default=Path("docs"))
    parser.add_argument("--pretrained", action="store_true", help="evaluate agents/pretrained/ instead of --runs")
    parser.add_argument("--quick", action="store_true", help="tiny training and evaluation, end to end")
    parser.add_argument("--export-pretrained", action="store_true",
                        help="copy the best seed per task and algorithm to agents/pretrained/")
    parser.add_argument("--env", nargs="+", default=list(ENV_IDS.values()), help="environment ids")
    parser.add_argument("--conditions", nargs="+", default=list(CONDITIONS), choices=list(CONDITIONS))
    parser.add_argument("--base-seed", type=int, default=BASE_SEED,
                        help=f"first scenario seed (default {BASE_SEED}; another value gives unseen scenarios)")
    parser.add_argument("--baselines-only", action="store_true", help="only the analytic controllers (no RL)")
    parser.add_argument("--algos", nargs="+", default=list(ALGOS), choices=ALGOS, help="learned controllers")
    parser.add_argument("--checkpoint", default="validation", choices=["validation", *CHECKPOINTS],
                        help="each run's model: the better of best and final on the validation scenarios (default), "
                             "EvalCallback's best, or the final one")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                        help="processes evaluating (task, condition) entries in parallel (default: one per core; "
                             "the rows do not depend on it)")
    parser.add_argument("--update", action="store_true",
                        help="replace only the evaluated rows (--env x --conditions x --algos) in --out/benchmark.json "
                             "(benchmark_trajectories.png is left as it is)")
    args = parser.parse_args(argv)
    if args.workers < 1:
        parser.error("--workers must be positive")
    if args.episodes < 1 or args.validation_episodes < 1:
        parser.error("--episodes and --validation-episodes must be positive")
    import matplotlib

    matplotlib.use("Agg")
    args.out.mkdir(parents=True, exist_ok=True)
    started = time.time()
    if args.quick:
        from agents.training import train

        args.runs = tempfile.mkdtemp(prefix="parafoil-quick-")
        args.seeds = [0]
        args.episodes = min(args.episodes, 4)
        args.validation_episodes = min(args.validation_episodes, 4)
        for env_id in args.env:
            for algo in ALGOS:
                steps = 600 if base_algorithm(algo) == "sac" else 4096
                train(algo, env_id, steps, 0, None, None, f"{args.runs}/{run_name(algo, env_id, 0)}",
                      progress_bar=False, checkpoint_freq=10**9, overrides=quick_warm_start(algo, env_id))
    results = benchmark(args.env, args.conditions, args.episodes, args.runs, args.seeds, args.pretrained,
                        base_seed=args.base_seed, baselines_only=args.baselines_only, algos=args.algos,
                        checkpoint=args.checkpoint, workers=args.workers, n_validation=args.validation_episodes)
    note = ""
    if args.update and (args.out / "benchmark.json").exists():
        evaluated = [] if args.baselines_only else args.algos
        results = merge(json.loads((args.out / "benchmark.json").read_text()), results, evaluated)
        what = "the analytic rows" if args.baselines_only else ", ".join(args.algos)
        note = f" (updated: {what} on {', '.join(args.env)}; trajectory figure not redrawn)"
    (args.out / "benchmark.json").write_text(json.dumps(results, indent=1, default=float))
    table = markdown(results, args.episodes, args.base_seed)
    learned = any(entry["rl"] for entry in results.values())       # an update keeps the stored learners
    summary = report_head(results) if learned else ""
    times = training_runs_section(results, args.out)
    (args.out / "benchmark.md").write_text(f"# Benchmark\n\n{summary}{table}\nEvaluation time "
                                           f"{time.time() - started:.0f} s{note}.\n" + times)
    if learned:
        paired_figure(results, args.out / "paired_differences.png")
    if not args.update:          # the figure shows every task and algorithm; an update evaluates some
        trajectory_figure(args.env, args.runs, args.seeds, args.pretrained, args.out / "benchmark_trajectories.png",
                          base_seed=args.base_seed, baselines_only=args.baselines_only, checkpoint=args.checkpoint,
                          n_validation=args.validation_episodes)
    if args.export_pretrained and not args.quick:
        export_pretrained(args.env, args.runs, args.seeds, args.validation_episodes, args.algos, args.checkpoint)
    print(table)
    if learned:
        print(headline(results))
        print(gaps(results))
        print(paired_differences(results))
    return results


if __name__ == "__main__":
    main()
