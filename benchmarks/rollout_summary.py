"""Random-policy and zero-action rollouts of each task (seeds 0-9, frame_skip 1).

    python benchmarks/rollout_summary.py > docs/rollout_summary.md
"""

import gymnasium as gym
import numpy as np

import parafoil_env  # noqa: F401
from parafoil_env.envs import ENV_IDS

METRIC = {"heading": "heading_error_deg", "height_loss": "distance_m", "landing_zone": "distance_m"}


def main():
    print("| env | policy | mean steps | mean return | end reasons | final metric (mean) |")
    print("|---|---|---:|---:|---|---|")
    for task, env_id in ENV_IDS.items():
        for policy in ("random", "zero action"):
            env = gym.make(env_id)
            env.action_space.seed(0)
            steps, returns, reasons, finals = [], [], [], []
            for seed in range(10):
                env.reset(seed=seed)
                total, n, done = 0.0, 0, False
                while not done:
                    a = env.action_space.sample() if policy == "random" else np.zeros(2, dtype=np.float32)
                    _, r, term, trunc, info = env.step(a)
                    total += r
                    n += 1
                    done = term or trunc
                steps.append(n)
                returns.append(total)
                reasons.append(info.get("end_reason", "time limit"))
                finals.append(abs(info[METRIC[task]]))
            counts = {r: reasons.count(r) for r in sorted(set(reasons))}
            print(f"| {env_id} | {policy} | {np.mean(steps):.0f} | {np.mean(returns):.1f} | "
                  f"{', '.join(f'{k}: {v}' for k, v in counts.items())} | |{METRIC[task]}| {np.mean(finals):.1f} |")


if __name__ == "__main__":
    main()
