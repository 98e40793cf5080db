"""How close NDI comes to the best turn the canopy can fly: single heading steps in still air.

    python benchmarks/heading_floor.py [--steps-deg 30 60 90 135 180] [--segment-s 20] [--plot PATH]

For each heading step, from the trimmed glide of the nominal model in still air (the heading task with
one command jump of that size, `command_interval` the segment), the mean |heading error| over the
segment of: the ideal minimum-time turn (`tasks.heading.min_time_error`, the zero of the benchmark's
heading score), NDI (best, the benchmark's reference), NDI with pumped turns (the benchmark's stronger
analytic row, `baselines.policies.PumpedTurnNDIPolicy`) and the best two-switch bang-bang turn (full
asymmetric brake toward the command until t1, full brake the other way for d seconds, none after;
t1 and d searched on a 0.1 s grid with the model for each step: an open-loop turn that knows the
step and the plant), and the same turn with the symmetric brake pumped until t1: full while the canopy
pitches up (q_p > 0), none otherwise (in phase with the canopy's pitch oscillation; the turn rate rises
above the steady one that the ideal turn assumes). The excess over the ideal turn is the benchmark's score
for that step.
"""

import argparse
from pathlib import Path

import gymnasium as gym
import numpy as np

import parafoil_env  # noqa: F401  (registers the ids)
from agents.evaluation import FRAME_SKIP, ideal_turn, run_episodes
from baselines.policies import NDIHeadingPolicy, PumpedTurnNDIPolicy, pumped_delta_s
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


def segment_series(step_deg, segment_s, n, make_controller, seed=7):
    """The evaluation series (`run_episodes`: heading errors in deg and brakes, (steps, n, ...)) over the
    segment after one command jump of `step_deg` (row i seeded seed + i: another start heading, the same turn
    in still air), and the env."""
    env = gym.make_vec(ENV_ID, num_envs=n, autoreset_mode="SAME_STEP", frame_skip=FRAME_SKIP,
                       command_interval=(segment_s, segment_s), command_step_deg=(step_deg, step_deg))
    steps = int(round(segment_s / (FRAME_SKIP * DT)))
    series, _, _ = run_episodes(env, make_controller(env), seed, max_steps=steps)
    return series, env


def plot_turn(path, step, dt, traces):
    """Heading error and symmetric brake against time for one step; `traces` {label: (error, delta_s)}."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for label, (error, delta_s) in traces.items():
        t = np.arange(len(error)) * dt
        (line,) = top.plot(t, error, label=label, ls=":" if delta_s is None else "-")
        if delta_s is not None:
            bottom.plot(t, delta_s, color=line.get_color())
    top.set_ylabel("heading error (deg)")
    top.set_title(f"a {step:.0f} deg heading step from the glide, still air")
    top.legend(fontsize=8)
    bottom.set_ylabel("delta_s")
    bottom.set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps-deg", type=float, nargs="+", default=[30.0, 60.0, 90.0, 135.0, 180.0])
    parser.add_argument("--segment-s", type=float, default=20.0)
    parser.add_argument("--plot", type=Path, help="draw the last step's turns (heading error, delta_s) to this file")
    args = parser.parse_args()
    t1 = np.arange(0.0, args.segment_s - 5.0, 0.1)
    d = np.arange(0.0, 3.05, 0.1)
    grid = np.array([(a, b) for a in t1 for b in d])
    dt = FRAME_SKIP * DT
    print("mean |heading error| over the segment (deg); excess over the ideal minimum-time turn in brackets\n")
    print("| step (deg) | ideal turn | NDI (best) | NDI + pumped turns | best two-switch bang-bang | its t1, d (s) "
          "| the same, pumped | its t1, d (s) |")
    print("|---:|---:|---:|---:|---:|---|---:|---|")
    for step in args.steps_deg:
        ndi, env = segment_series(step, args.segment_s, 1, lambda e: NDIHeadingPolicy(e, "best", wind="estimated"))
        law, _ = segment_series(step, args.segment_s, 1, lambda e: PumpedTurnNDIPolicy(e))
        first = ndi["heading_error_deg"][0, 0]
        sign = float(np.sign(first))
        ideal = min_time_error(np.zeros(len(ndi["heading_error_deg"])), first, dt,
                               *ideal_turn(env.unwrapped.engine.sim))
        ideal_mean = np.abs(ideal).mean()
        cells = [f"{step:.0f}", f"{ideal_mean:.2f}"]
        for series in (ndi, law):
            mean = np.abs(series["heading_error_deg"]).mean()
            cells.append(f"{mean:.2f} ({mean - ideal_mean:+.2f})")
        traces = {"ideal minimum-time turn": (ideal, None), "NDI (best)": (ndi["heading_error_deg"][:, 0],
                                                                           ndi["brakes"][:, 0, 0]),
                  "NDI + pumped turns": (law["heading_error_deg"][:, 0], law["brakes"][:, 0, 0])}
        for pump in (False, True):
            bang, _ = segment_series(step, args.segment_s, len(grid),
                                     lambda e, sign=sign, pump=pump: BangBang(e, grid[:, 0], grid[:, 1], sign, pump))
            scores = np.abs(bang["heading_error_deg"]).mean(axis=0)
            best = int(np.argmin(scores))
            cells += [f"{scores[best]:.2f} ({scores[best] - ideal_mean:+.2f})",
                      f"{grid[best, 0]:.1f}, {grid[best, 1]:.1f}"]
            traces[f"best bang-bang{', pumped' if pump else ''}"] = (bang["heading_error_deg"][:, best],
                                                                    bang["brakes"][:, best, 0])
        print("| " + " | ".join(cells) + " |", flush=True)
    if args.plot:
        plot_turn(args.plot, args.steps_deg[-1], dt, traces)


if __name__ == "__main__":
    main()
