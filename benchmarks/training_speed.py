"""Training speed: environment steps per second of SB3 PPO / SAC on this machine.

    python benchmarks/training_speed.py --algo ppo --env Parafoil9DOF-Heading-v0 --timesteps 200000
    python benchmarks/training_speed.py --algo sac --timesteps 20000 --set gradient_steps=2 n_envs=16
    python benchmarks/training_speed.py --algo sac --backend sbx --timesteps 60000

Trains with the hyperparameter file's settings (`--set key=value` overrides them, values parsed
as YAML) and no evaluation or checkpoints on the way, and prints the wall-clock and steps/s.
"""

import argparse
import shutil
import tempfile
import time

import yaml

from agents.training import ALGOS, BACKENDS, train


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--algo", required=True, choices=ALGOS)
    parser.add_argument("--env", default="Parafoil9DOF-Heading-v0")
    parser.add_argument("--timesteps", type=int, default=100_000)
    parser.add_argument("--threads", type=int, default=1, help="torch threads")
    parser.add_argument("--backend", choices=BACKENDS, default="sb3")
    parser.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE", help="hyperparameter overrides")
    args = parser.parse_args()
    overrides = {k: yaml.safe_load(v) for k, v in (item.split("=", 1) for item in args.set)}
    overrides["eval_freq"] = 10 ** 12
    out = tempfile.mkdtemp(prefix="parafoil-speed-")
    try:
        started = time.perf_counter()
        train(args.algo, args.env, args.timesteps, 0, overrides.pop("n_envs", None), output=out, progress_bar=False,
              checkpoint_freq=10 ** 12, overrides=overrides, threads=args.threads, backend=args.backend)
        wall = time.perf_counter() - started
    finally:
        shutil.rmtree(out, ignore_errors=True)
    settings = " ".join(args.set) or "file defaults"
    print(f"{args.algo} ({args.backend}) {args.env} ({settings}, {args.threads} thread): {args.timesteps} steps in "
          f"{wall:.1f} s = {args.timesteps / wall:,.0f} env-steps/s")


if __name__ == "__main__":
    main()
