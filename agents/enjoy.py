"""Roll out a trained agent (or a baseline) and save a picture or a video.

    python -m agents.enjoy --algo ppo --env Parafoil9DOF-Heading-v0 --out rollout.png
    python -m agents.enjoy --algo sac --model runs/sac_heading_seed0/best_model.zip --out rollout.mp4

Without --model the committed agent in agents/pretrained/ is used. A .png gets
the last rendered frame (the whole 3-D trajectory); .mp4 records a video
(needs moviepy).
"""

import argparse
from pathlib import Path

import gymnasium as gym
import numpy as np

from agents.benchmark import controller_for, pretrained_path
from agents.evaluation import FRAME_SKIP
from agents.training import ALGOS
from parafoil_env.envs import ENV_IDS


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--algo", choices=ALGOS, required=True)
    parser.add_argument("--env", default="Parafoil9DOF-Heading-v0", choices=list(ENV_IDS.values()))
    parser.add_argument("--model", help="model .zip (default: agents/pretrained/<algo>_<task>.zip)")
    parser.add_argument("--vecnormalize", help="its VecNormalize .pkl (default: next to the model)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("rollout.png"))
    args = parser.parse_args(argv)
    if args.model:
        model = Path(args.model)
        norm = Path(args.vecnormalize) if args.vecnormalize else model.with_name(
            "best_vecnormalize.pkl" if model.name.startswith("best") else "vecnormalize.pkl")
    else:
        model = pretrained_path(args.algo, args.env).with_suffix(".zip")
        norm = model.with_suffix(".pkl")
    if not model.exists():
        parser.error(f"no model at {model}; train one with python train.py --algo {args.algo} --env {args.env}")
    # with its training run's features and observation keywords; a hybrid's analytic part bound to the env
    make = controller_for(args.algo, args.env, model, norm)
    env = gym.make(args.env, render_mode="rgb_array", frame_skip=FRAME_SKIP, **make.env_options)
    agent = make(env)
    if args.out.suffix == ".mp4":
        env = gym.wrappers.RecordVideo(env, str(args.out.parent), name_prefix=args.out.stem, disable_logger=True,
                                       episode_trigger=lambda k: True)
    obs, info = env.reset(seed=args.seed)
    total, done, start = 0.0, False, np.ones(1, dtype=bool)
    while not done:
        action, _ = agent.predict(obs[None, :], episode_start=start)
        start[:] = False
        obs, reward, term, trunc, info = env.step(np.asarray(action)[0])
        total += reward
        done = term or trunc
    if args.out.suffix != ".mp4":
        from PIL import Image

        Image.fromarray(env.render()).save(args.out)
    env.close()
    summary = {k: v for k, v in info.items() if isinstance(v, (float, bool, str))}
    print(f"return {total:.1f}; {summary}; written {args.out}")


if __name__ == "__main__":
    main()
