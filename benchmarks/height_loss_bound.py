"""How much faster than the orbit guidance a height-loss turn can be: the steepest descent's time.

    python benchmarks/height_loss_bound.py [--episodes 50] [--base-seed 100000] [--results docs/benchmark.json]

The steepest constant-control descent of each scenario's plant (`parafoil_env.turns.steepest_spiral`:
a stalled spiral, full asymmetric brake; in `mismatch` each episode's own plant, known to it) is flown
from the start of each of the benchmark's test scenarios in its condition's wind and turbulence, with
the region limit lifted so that it ends only at the target height: it ignores the zone (it drifts with
the wind), so its time is the floor of a controller that holds its controls steady (one that stays over
the zone pays for it; one that varies them can use the transients, as the learners do, by about 1 %).
Printed beside the stored rows of the benchmark (`--results`, the same scenario seeds): the orbit
guidance's and each learner's IQM, and how far above the floor they are.
"""

import argparse
import json
from pathlib import Path

import gymnasium as gym
import numpy as np
from scipy.stats import trim_mean

import parafoil_env  # noqa: F401  (registers the ids)
from agents.benchmark import BASE_SEED, reference_name, score
from agents.evaluation import CONDITIONS, FRAME_SKIP, height_loss_metrics, run_episodes
from parafoil_env import ParafoilModel
from parafoil_env.envs.engine import actions_from_brakes
from parafoil_env.turns import steepest_spiral

ENV_ID = "Parafoil9DOF-HeightLoss-v0"


class ConstantControls:
    """Row i's (delta_s, delta_a) = controls[i] at every step, as actions."""

    def __init__(self, controls):
        self.action = actions_from_brakes(controls)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return self.action, state


def spiral_times(condition, n, base_seed, spirals):
    """Per scenario: the spiral's time to the target height (s) and whether it ended there in the zone;
    `spirals` caches `steepest_spiral` by parameter set."""
    env = gym.make_vec(ENV_ID, num_envs=n, autoreset_mode="SAME_STEP", frame_skip=FRAME_SKIP,
                       region_radius=1e9, **CONDITIONS[condition])
    env.reset(seed=base_seed)                     # the scenarios' plants (run_episodes resets to the same)
    for model in env.unwrapped.engine.sim.row_models:
        if model.params not in spirals:
            spirals[model.params] = steepest_spiral(model)
    controls = [spirals[model.params][:2] for model in env.unwrapped.engine.sim.row_models]
    _, finals, _ = run_episodes(env, ConstantControls(controls), base_seed)
    ends = {f["end_reason"] for f in finals}
    if ends != {"reached the target height"}:
        raise RuntimeError(f"a spiral did not end at the target height: {sorted(ends)}")
    rows = height_loss_metrics(finals)
    return np.array([r["time_s"] for r in rows]), np.array([r["success"] for r in rows])


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--base-seed", type=int, default=BASE_SEED)
    parser.add_argument("--results", type=Path, default=Path("docs/benchmark.json"))
    args = parser.parse_args()
    nominal = ParafoilModel()
    spirals = {nominal.params: steepest_spiral(nominal)}
    print("steepest spiral of the nominal model: delta_s {:.2f}, delta_a {:.2f}, settled sink {:.3f} m/s\n"
          .format(*spirals[nominal.params]))
    stored = json.loads(args.results.read_text())
    reference = reference_name(ENV_ID)
    print(f"time_s IQM over the test scenarios (seeds {args.base_seed}...); in brackets: above the spiral's "
          "floor, the mean of the paired per-scenario gaps\n")
    algos = sorted({a for c in CONDITIONS for a in stored[f"{ENV_ID}|{c}"]["rl"]})
    print(f"| condition | spiral (ignores the zone; in the zone) | {reference} | " + " | ".join(algos) + " |")
    print("|---|---|---|" + "---|" * len(algos))
    for condition in CONDITIONS:
        floor, inside = spiral_times(condition, args.episodes, args.base_seed, spirals)
        controllers = stored[f"{ENV_ID}|{condition}"]["controllers"]
        groups = [[controllers[reference]]] + [
            [rows for name, rows in controllers.items() if name.split("-")[0] == algo] for algo in algos]
        cells = [above_floor(group, floor) if group else "-" for group in groups]
        print(f"| {condition} | {trim_mean(floor, 0.25):.3g} s ({inside.mean():.0%}) | " + " | ".join(cells) + " |")
    found = np.array(list(spirals.values())[1:])
    if len(found):
        print(f"\nthe {len(found)} mismatched plants' spirals: delta_s {found[:, 0].min():.2f}-"
              f"{found[:, 0].max():.2f}, sink {found[:, 2].min():.2f}-{found[:, 2].max():.2f} m/s")


def above_floor(rows_per_seed, floor):
    """'IQM s (mean paired gap above the floor %)' of a controller's stored rows (one list per seed)."""
    scores = [score(rows, "time_s", "height_loss") for rows in rows_per_seed]
    if any(len(s) != len(floor) for s in scores):
        raise ValueError("the stored rows hold another number of scenarios than --episodes")
    gap = np.mean([np.mean((s - floor) / floor) for s in scores])
    return f"{trim_mean(np.concatenate(scores), 0.25):.3g} s ({100 * gap:+.1f} %)"


if __name__ == "__main__":
    main()
