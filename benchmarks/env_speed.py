"""Environment step rate against Pendulum-v1, measured in the same run.

    python benchmarks/env_speed.py

Rounds alternate between the environments and the best round of each counts,
so that both see the same machine state. Prints env-steps per second.
"""

import time

import gymnasium as gym
import numpy as np

import parafoil_env  # noqa: F401

ROUNDS, STEPS = 5, 10000


def scalar_rate(env, action):
    env.reset(seed=0)
    t0 = time.perf_counter()
    for _ in range(STEPS):
        _, _, term, trunc, _ = env.step(action)
        if term or trunc:
            env.reset()
    return STEPS / (time.perf_counter() - t0)


def vector_rate(env, actions, steps=100):
    env.reset(seed=0)
    t0 = time.perf_counter()
    for _ in range(steps):
        env.step(actions)
    return steps * env.num_envs / (time.perf_counter() - t0)


def main():
    pendulum = gym.make("Pendulum-v1")
    ids = ("Parafoil9DOF-Heading-v0", "Parafoil9DOF-HeightLoss-v0", "Parafoil9DOF-LandingZone-v0")
    envs = {i: gym.make(i) for i in ids}
    best = {k: 0.0 for k in ("Pendulum-v1", *ids)}
    action = np.array([0.0, 0.3], dtype=np.float32)
    for _ in range(ROUNDS):
        best["Pendulum-v1"] = max(best["Pendulum-v1"], scalar_rate(pendulum, np.array([0.3], dtype=np.float32)))
        for i in ids:
            best[i] = max(best[i], scalar_rate(envs[i], action))
    print("| environment (gymnasium.make) | env-steps/s | vs Pendulum-v1 |")
    print("|---|---:|---:|")
    for k, v in best.items():
        print(f"| {k} | {v:,.0f} | {v / best['Pendulum-v1']:.2f}x |")
    print("\n| native vector env (gymnasium.make_vec) | num_envs | env-steps/s |")
    print("|---|---:|---:|")
    for i in ids:
        for n in (64, 1024):
            vec = gym.make_vec(i, num_envs=n)
            acts = np.tile(action, (n, 1))
            rate = max(vector_rate(vec, acts) for _ in range(3))
            print(f"| {i} | {n} | {rate:,.0f} |")


if __name__ == "__main__":
    main()
