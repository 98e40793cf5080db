"""Speed of the model's public entry points: one 50 Hz RK4 step, batched derivatives, simulate().

    python benchmarks/step_speed.py [--repeats 7]

Prints microseconds per call and states per second for the public
`ParafoilModel.step` (validation included) and, for one state, also the bare
compiled kernel that the environments call; `ParafoilModel.derivatives` on
batches; and `simulate` of 100 s at 50 Hz with a Python feedback law and with a
`Schedule`. Best of `--repeats` timings.
"""

import argparse
import os
import platform
import time

import numpy as np

from parafoil_env import ParafoilModel, Schedule, find_trim, simulate
from parafoil_env import dynamics as dyn
from parafoil_env.model import DT


def best_time(fn, calls, repeats):
    fn()
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        best = min(best, (time.perf_counter() - t0) / calls)
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    model = ParafoilModel()
    glide = find_trim(model, 0.0)[0]
    rng = np.random.default_rng(0)
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, {platform.python_implementation()} "
          f"{platform.python_version()}, numpy {np.__version__}")
    print("| path | states | us per step | state-steps per s |")
    print("|---|---:|---:|---:|")

    x1 = glide.state[None, :].copy()
    stages = np.zeros((1, 3, 2))
    wind = np.zeros((1, 3))
    out, fc = np.empty_like(x1), np.empty((1, 3))

    def kernel():
        dyn.rk4_batch(x1, stages, wind, DT, model.packed[None, :], *model.tables, out, fc)

    for label, fn, n in (("compiled kernel (rk4_batch)", kernel, 1),
                         ("ParafoilModel.step", lambda: model.step(glide.state, (0.0, 0.1)), 1)):
        t = best_time(fn, 20000, args.repeats)
        print(f"| {label} | {n} | {t * 1e6:.2f} | {n / t:,.0f} |")
    for n in (64, 1024, 4096):
        states = glide.state + 1e-3 * rng.standard_normal((n, 18))
        controls = np.column_stack([rng.uniform(0, 1, n), rng.uniform(-0.24, 0.24, n)])
        t = best_time(lambda s=states, c=controls: model.step(s, c), max(5, 200000 // n), args.repeats)
        print(f"| ParafoilModel.step | {n} | {t * 1e6:.1f} | {n / t:,.0f} |")
    print("\n| path | states | us per call | evaluations per s |")
    print("|---|---:|---:|---:|")
    for n in (1, 64, 4096):
        states = glide.state + 1e-3 * rng.standard_normal((n, 18))
        controls = np.column_stack([rng.uniform(0, 1, n), rng.uniform(-0.24, 0.24, n)])
        t = best_time(lambda s=states, c=controls: model.derivatives(s, c), max(5, 200000 // n), args.repeats)
        print(f"| ParafoilModel.derivatives | {n} | {t * 1e6:.1f} | {n / t:,.0f} |")

    def law(t, x):                       # a Python heading-hold law, as a GNC engineer writes one
        return 0.0, min(max(0.5 * (0.3 - x[8]), -0.24), 0.24)

    schedule = Schedule.ramps((5.0, 1.0, 0.0), (30.0, 0.0, 0.24))
    print("\n| simulate, 100 s at 50 Hz (5000 steps) | ms per run | us per step |")
    print("|---|---:|---:|")
    for label, control in (("feedback law (t, state) -> (delta_s, delta_a)", law), ("Schedule", schedule)):
        t = best_time(lambda c=control: simulate(model, glide.state, c, 100.0), 3, args.repeats)
        print(f"| {label} | {t * 1e3:.1f} | {t / 5000 * 1e6:.2f} |")


if __name__ == "__main__":
    main()
