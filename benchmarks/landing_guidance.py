"""Monte Carlo of the precision-landing guidance (work in progress, docs/GUIDANCE.md).

    python benchmarks/landing_guidance.py [--drops 200] [--base-seed 100000] [--conditions nominal wind+turbulence]

Each drop is a sub-environment of the native vector env (frame_skip 5, 10 Hz guidance). Prints,
per variant and condition: CEP50 / CEP90 / CEP99 (empirical percentiles of the miss distance),
touchdown vertical and horizontal speed, the success rate (within 50 m) and the number of
releases that an energy check at the release (zero-brake glide straight to the target in the
true steady wind) finds unreachable.
"""

import argparse
import math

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


def approach_figure(path, seeds=(100_003, 100_007, 100_012), base_seed=100_000):
    """Plan view and height against distance to the target of three drops, still air and in wind."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 9))
    for col, (label, condition) in enumerate((("steady wind 0-5 m/s, no turbulence", "nominal"),
                                              ("wind 0-5 m/s + Dryden W20 7.7 m/s", "wind+turbulence"))):
        for seed in seeds:
            env = gym.make_vec(LANDING, num_envs=1, autoreset_mode="SAME_STEP", frame_skip=5,
                               **CONDITIONS[condition])
            policy = PrecisionLandingPolicy(env)
            obs, info = env.reset(seed=seed)
            track, done = [info["state"][0, :3].copy()], False
            while not done:
                action, _ = policy.predict(obs)
                obs, _, term, trunc, info = env.step(action)
                done = bool(term[0] or trunc[0])
                track.append((info["final_info"]["state"] if done else info["state"])[0, :3].copy())
            track = np.array(track)
            wind = env.unwrapped.engine.sim.W[0]
            line, = axes[0, col].plot(track[:, 1], track[:, 0], lw=1.0,
                                      label=f"seed {seed}, wind {math.hypot(wind[0], wind[1]):.1f} m/s")
            axes[0, col].annotate("", xy=(track[0, 1] + 40 * wind[1], track[0, 0] + 40 * wind[0]),
                                  xytext=(track[0, 1], track[0, 0]), arrowprops={"color": line.get_color()})
            axes[1, col].plot(np.hypot(track[:, 0], track[:, 1]), -track[:, 2], lw=1.0, color=line.get_color())
        axes[0, col].plot(0, 0, "k*", ms=12)
        axes[0, col].add_patch(plt.Circle((0, 0), 50.0, fill=False, ls="--", color="k"))
        axes[0, col].set(title=label, xlabel="east (m)", ylabel="north (m)", aspect="equal")
        axes[1, col].set(xlabel="distance to the target (m)", ylabel="height of the joint (m)")
        axes[0, col].legend(fontsize=8)
        for ax in axes[:, col]:
            ax.grid(alpha=0.3)
    fig.suptitle("Precision-landing guidance: plan view (arrows: wind, 40 s of drift) and height profile")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--drops", type=int, default=200)
    parser.add_argument("--base-seed", type=int, default=100_000)
    parser.add_argument("--conditions", nargs="+", default=["nominal", "wind+turbulence"], choices=list(CONDITIONS))
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    parser.add_argument("--figure", help="also write the approach figure (plan view, height profile) here")
    parser.add_argument("--flare-sweep", action="store_true",
                        help="instead: touchdown speeds and misses for flare heights and brakes (estimated wind)")
    args = parser.parse_args()
    if args.figure:
        approach_figure(args.figure)
    if args.flare_sweep:
        print(f"{args.drops} drops per row, scenario seeds {args.base_seed}...")
        print("| flare | condition | CEP50 (m) | CEP90 (m) | touchdown vz (m/s) | touchdown vh (m/s) |")
        print("|---|---|---:|---:|---:|---:|")
        for condition in args.conditions:
            for height, brake in ((None, 1.0), (2.0, 1.0), (4.0, 1.0), (6.0, 1.0), (8.0, 1.0), (4.0, 0.6), (6.0, 0.6)):
                r = drops(condition, {"flare_height_m": height, "flare_brake": brake}, args.drops, args.base_seed)
                label = "none" if height is None else f"{height:g} m, brake {brake:g}"
                cells = f"{r['cep50']:.1f} | {r['cep90']:.1f} | {r['vz']:.2f} | {r['vh']:.2f}"
                print(f"| {label} | {condition} | {cells} |", flush=True)
        return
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
