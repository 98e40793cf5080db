"""Monte Carlo of the precision-landing guidance (work in progress, docs/GUIDANCE.md).

    python benchmarks/landing_guidance.py [--drops 200] [--base-seed 100000] [--conditions nominal wind+turbulence]

Each drop is a sub-environment of the native vector env (frame_skip 5, 10 Hz guidance). Prints,
per variant and condition: CEP50 / CEP90 / CEP99 (empirical percentiles of the miss distance),
touchdown vertical and horizontal speed, the success rate (within 50 m) and the number of
releases that an energy check at the release (zero-brake glide straight to the target in the
true steady wind) finds unreachable.
"""

import argparse

import gymnasium as gym
import numpy as np

import parafoil_env  # noqa: F401
from baselines.glide_polar import glide_polar
from baselines.landing import PrecisionLandingPolicy

LANDING = "Parafoil9DOF-LandingZone-v0"
CONDITIONS = {"nominal": {}, "wind+turbulence": {"wind_speed": (0.0, 5.0), "turbulence_w20": 7.7},
              "strong": {"wind_speed": (0.0, 8.0), "turbulence_w20": 15.4}}
VARIANTS = {"estimated wind, flare 4 m": {}, "oracle wind, flare 4 m": {"wind": "oracle"},
            "estimated wind, no flare": {"flare_height_m": None}}


def unreachable(engine):
    """Releases the zero-brake glide straight at the target cannot reach in the true steady wind."""
    polar = glide_polar(engine.sim.model)
    x, w = engine.sim.X, engine.sim.W
    dist = np.hypot(x[:, 0], x[:, 1])
    along = -(w[:, 0] * x[:, 0] + w[:, 1] * x[:, 1]) / dist            # tailwind toward the target
    ground = polar.airspeed_h[0] + along
    reach = np.where(ground > 0, engine.metric("payload_height_m") / polar.sink[0] * ground, 0.0)
    return int(np.sum(reach < dist))


def drops(condition, kwargs, n, base_seed):
    env = gym.make_vec(LANDING, num_envs=n, autoreset_mode="SAME_STEP", frame_skip=5, **CONDITIONS[condition])
    policy = PrecisionLandingPolicy(env, **kwargs)
    obs, _ = env.reset(seed=base_seed)
    lost = unreachable(env.unwrapped.engine)
    rows, done = {}, np.zeros(n, dtype=bool)
    keys = ("distance_m", "vertical_speed_m_s", "horizontal_speed_m_s", "is_success")
    while not done.all():
        action, _ = policy.predict(obs)
        obs, _, term, trunc, info = env.step(action)
        for i in np.flatnonzero((term | trunc) & ~done):
            rows[i] = [info["final_info"][k][i] for k in keys]
            done[i] = True
    miss, vz, vh, ok = np.array([rows[i] for i in range(n)], dtype=float).T
    return {"cep50": np.percentile(miss, 50), "cep90": np.percentile(miss, 90), "cep99": np.percentile(miss, 99),
            "vz": vz.mean(), "vh": vh.mean(), "success": ok.mean(), "unreachable": lost}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--drops", type=int, default=200)
    parser.add_argument("--base-seed", type=int, default=100_000)
    parser.add_argument("--conditions", nargs="+", default=["nominal", "wind+turbulence"], choices=list(CONDITIONS))
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    args = parser.parse_args()
    print(f"{args.drops} drops per row, scenario seeds {args.base_seed}...")
    print("| guidance | condition | CEP50 (m) | CEP90 (m) | CEP99 (m) | touchdown vz (m/s) | touchdown vh (m/s) | "
          "success (50 m) | unreachable releases |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    for condition in args.conditions:
        for name in args.variants:
            r = drops(condition, VARIANTS[name], args.drops, args.base_seed)
            print(f"| {name} | {condition} | {r['cep50']:.1f} | {r['cep90']:.1f} | {r['cep99']:.1f} | {r['vz']:.2f} | "
                  f"{r['vh']:.2f} | {r['success']:.2f} | {r['unreachable']} |", flush=True)


if __name__ == "__main__":
    main()
