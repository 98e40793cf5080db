"""Where a heading controller loses its score: while the ideal turn turns, or once it has arrived.

    python benchmarks/heading_phases.py [--pretrained ppo sac ...] [--runs DIRS] [--condition nominal]
                                        [--episodes 50] [--base-seed 300000] [--checkpoint final]

The benchmark's heading score (`agents.evaluation.heading_metrics`) is an episode's mean |heading error|
minus that of the ideal minimum-time turn for the same commands (`tasks.heading.min_time_error`). Here it
is split by the ideal turn's phase (`phase_split`): the steps where the ideal turn is still turning (its
error above 0.5 deg), and those where it has arrived, in the first 5 s after arrival and later; the three
parts add up to the score. Beside them, how the controller flies the symmetric brake in each phase: its
mean position and its travel per second (the actuator's position, full travel 1). The reference (NDI)
holds it at 0; the stronger analytic law beside it (`agents.evaluation.STRONGER`) pumps it while turning.
Scenarios: the validation seeds by default (`agents.benchmark.VALIDATION_SEED`), as for design ablations;
`--base-seed 100000` gives the benchmark's test scenarios.
"""

import argparse
from pathlib import Path

import numpy as np
import yaml

from agents.benchmark import CHECKPOINTS, VALIDATION_SEED, chosen_checkpoint, controller_for, pretrained_path
from agents.evaluation import (
    CONDITIONS,
    REFERENCES,
    STRONGER,
    env_options_of,
    ideal_turn,
    make_eval_env,
    run_episodes,
)
from parafoil_env.envs.tasks.heading import min_time_error

ENV_ID = "Parafoil9DOF-Heading-v0"
TURNING_DEG = 0.5       # the ideal turn is turning while its |error| is above this
EARLY_S = 5.0           # "first seconds after arrival"


def phase_split(error_deg, ideal_deg, dt):
    """Masks (turning, early, late) of the ideal turn's phases and the score's parts in each: the sum over
    the phase's steps of |error| - |ideal| divided by the episode's length, so that the parts add up to
    mean |error| - mean |ideal|. `early` is the first EARLY_S seconds after each arrival."""
    error, ideal = np.abs(np.asarray(error_deg)), np.abs(np.asarray(ideal_deg))
    turning = ideal > TURNING_DEG
    early = np.zeros_like(turning)
    for arrival in np.flatnonzero(turning[:-1] & ~turning[1:]) + 1:
        early[arrival:arrival + int(round(EARLY_S / dt))] = True
    early &= ~turning
    late = ~turning & ~early
    excess = error - ideal
    masks = {"turning": turning, "early": early, "late": late}
    return masks, {name: float(excess[m].sum() / excess.size) for name, m in masks.items()}


def brake_use(delta_s, mask, dt):
    """(mean position, travel per second) of the symmetric brake over the steps of `mask`."""
    if not mask.any():
        return np.nan, np.nan
    travel = np.abs(np.diff(delta_s))[mask[1:]]
    return float(delta_s[mask].mean()), float(travel.sum() / (mask.sum() * dt))


def phase_table(make_controller, condition, n_episodes, base_seed):
    """Episode means of the score, its three parts and the symmetric brake's use per phase."""
    env = make_eval_env(ENV_ID, n_episodes, condition, env_options=env_options_of(make_controller))
    series, _, _ = run_episodes(env, make_controller(env), base_seed)
    dt = env.unwrapped.engine.dt
    rate_max, ramp_s = ideal_turn(env.unwrapped.engine.sim)
    rows = []
    for i in range(n_episodes):
        valid = ~np.isnan(series["heading_error_deg"][:, i])
        error, command = series["heading_error_deg"][valid, i], series["heading_command_deg"][valid, i]
        delta_s = series["brakes"][valid, i, 0]
        ideal = min_time_error(command, error[0], dt, rate_max, ramp_s)
        masks, parts = phase_split(error, ideal, dt)
        turning_s, turning_travel = brake_use(delta_s, masks["turning"], dt)
        tracking_s, tracking_travel = brake_use(delta_s, ~masks["turning"], dt)
        rows.append([sum(parts.values()), parts["turning"], parts["early"], parts["late"],
                     turning_s, turning_travel, tracking_s, tracking_travel])
    return np.nanmean(np.array(rows), axis=0)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--pretrained", nargs="*", default=["ppo", "sac"], help="agents/pretrained/<algo>_heading")
    parser.add_argument("--runs", nargs="*", type=Path, default=[])
    parser.add_argument("--checkpoint", default="final", choices=[*CHECKPOINTS, "validation"])
    parser.add_argument("--condition", default="nominal", choices=list(CONDITIONS))
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--base-seed", type=int, default=VALIDATION_SEED)
    args = parser.parse_args()
    name, reference = REFERENCES["heading"]
    controllers = {name: reference, **STRONGER["heading"]}
    for algo in args.pretrained:
        path = pretrained_path(algo, ENV_ID)
        controllers[f"{algo} (pretrained)"] = controller_for(algo, ENV_ID, path.with_suffix(".zip"),
                                                             path.with_suffix(".pkl"))
    for run in args.runs:
        algo = yaml.safe_load((run / "config.yml").read_text())["algo"]
        chosen = chosen_checkpoint(run, algo, ENV_ID, args.checkpoint)
        if chosen is None:
            parser.error(f"{run} holds neither a best nor a final model with its normalisation")
        controllers[f"{run} ({chosen[0].name})"] = controller_for(algo, ENV_ID, *chosen)
    print(f"{args.condition}, mean over {args.episodes} scenarios (seeds {args.base_seed}...): the heading score "
          f"(deg) and its parts, the symmetric brake's mean position and travel per second\n")
    print("| controller | score | turning | arrived, first 5 s | arrived, later | delta_s turning | travel/s "
          "turning | delta_s arrived | travel/s arrived |\n|---|" + "---:|" * 8)
    for label, make in controllers.items():
        cells = phase_table(make, args.condition, args.episodes, args.base_seed)
        print(f"| {label} | " + " | ".join(f"{v:.3g}" for v in cells) + " |", flush=True)


if __name__ == "__main__":
    main()
