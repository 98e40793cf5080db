"""How close NDI comes to the best turn the canopy can fly: single heading steps in still air.

    python benchmarks/heading_floor.py [--steps-deg 30 60 90 135 180] [--segment-s 20]

For each heading step, from the trimmed glide of the nominal model in still air (the heading task with
one command jump of that size, `command_interval` the segment), the mean |heading error| over the
segment of: the ideal minimum-time turn (`tasks.heading.min_time_error`, the zero of the benchmark's
heading score), NDI (best, the benchmark's reference) and the best two-switch bang-bang turn (full
asymmetric brake toward the command until t1, full brake the other way for d seconds, none after;
t1 and d searched on a 0.1 s grid with the model for each step: an open-loop turn that knows the
step and the plant), and the same turn with the symmetric brake pumped until t1: full while the canopy
pitches up (q_p > 0), none otherwise (in phase with the canopy's pitch oscillation; the turn rate rises
above the steady one that the ideal turn assumes). The excess over the ideal turn is the benchmark's score
for that step.
"""

import argparse

import gymnasium as gym
import numpy as np

import parafoil_env  # noqa: F401  (registers the ids)
from agents.evaluation import FRAME_SKIP, ideal_turn, run_episodes
from baselines.policies import NDIHeadingPolicy, pumped_delta_s
from parafoil_env.envs.engine import actions_from_brakes
from parafoil_env.envs.tasks.heading import min_time_error
from parafoil_env.model import DELTA_A_MAX, DT

ENV_ID = "Parafoil9DOF-Heading-v0"


class BangBang:
    """Row i: delta_a = sign * full until t1[i], -sign * full for d[i] seconds, then 0. The symmetric brake
    none, or with `pump` pumped while t < t1[i] (`baselines.policies.pumped_delta_s`)."""

    def __init__(self, env, t1, d, sign, pump=False):
        self.sim = env.unwrapped.engine.sim
        self.t1, self.t2, self.sign = np.asarray(t1), np.asarray(t1) + np.asarray(d), float(sign)
        self.pump = pump

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        t = self.sim.t
        first = t < self.t1 - 1e-9
        u = np.where(first, self.sign, np.where(t < self.t2 - 1e-9, -self.sign, 0.0))
        delta_s = np.where(first, pumped_delta_s(self.sim.X), 0.0) if self.pump else np.zeros_like(u)
        return actions_from_brakes(np.column_stack([delta_s, u * DELTA_A_MAX])), state


def segment_errors(step_deg, segment_s, n, make_controller, seed=7):
    """(steps, n) heading errors (deg) over the segment after one command jump of `step_deg` (row i
    seeded seed + i: another start heading, the same turn in still air)."""
    env = gym.make_vec(ENV_ID, num_envs=n, autoreset_mode="SAME_STEP", frame_skip=FRAME_SKIP,
                       command_interval=(segment_s, segment_s), command_step_deg=(step_deg, step_deg))
    steps = int(round(segment_s / (FRAME_SKIP * DT)))
    series, _, _ = run_episodes(env, make_controller(env), seed, max_steps=steps)
    return series["heading_error_deg"], env


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps-deg", type=float, nargs="+", default=[30.0, 60.0, 90.0, 135.0, 180.0])
    parser.add_argument("--segment-s", type=float, default=20.0)
    args = parser.parse_args()
    t1 = np.arange(0.0, args.segment_s - 5.0, 0.1)
    d = np.arange(0.0, 3.05, 0.1)
    grid = np.array([(a, b) for a in t1 for b in d])
    print("mean |heading error| over the segment (deg); excess over the ideal minimum-time turn in brackets\n")
    print("| step (deg) | ideal turn | NDI (best) | best two-switch bang-bang | its t1, d (s) "
          "| the same, pumped | its t1, d (s) |")
    print("|---:|---:|---:|---:|---|---:|---|")
    for step in args.steps_deg:
        ndi, env = segment_errors(step, args.segment_s, 1, lambda e: NDIHeadingPolicy(e, "best", wind="estimated"))
        first = ndi[0, 0]
        sign = float(np.sign(first))
        ideal = np.abs(min_time_error(np.zeros(len(ndi)), first, FRAME_SKIP * DT,
                                      *ideal_turn(env.unwrapped.engine.sim))).mean()
        ndi_mean = np.abs(ndi).mean()
        cells = [f"{step:.0f}", f"{ideal:.2f}", f"{ndi_mean:.2f} ({ndi_mean - ideal:+.2f})"]
        for pump in (False, True):
            bang, _ = segment_errors(step, args.segment_s, len(grid),
                                     lambda e, sign=sign, pump=pump: BangBang(e, grid[:, 0], grid[:, 1], sign, pump))
            scores = np.abs(bang).mean(axis=0)
            best = int(np.argmin(scores))
            cells += [f"{scores[best]:.2f} ({scores[best] - ideal:+.2f})", f"{grid[best, 0]:.1f}, {grid[best, 1]:.1f}"]
        print("| " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
