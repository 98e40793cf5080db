"""Monte Carlo of the precision-landing guidance (docs/GUIDANCE.md).

    python benchmarks/landing_guidance.py [--drops 200] [--base-seed 100000] [--conditions nominal wind+turbulence]

Each drop is a sub-environment of the native vector env (frame_skip 5, 10 Hz guidance). Prints,
per variant and condition: CEP50 / CEP90 / CEP99 (empirical percentiles of the miss distance),
touchdown vertical and horizontal speed, the success rate (within 50 m) and the number of
releases that an energy check at the release (zero-brake glide straight to the target in the
true steady wind) finds unreachable (below 1x the height needed) or marginal (below 1.2x: the
turn onto the target and the approach's margins cost more), and CEP90 without the marginal ones.
"""

import argparse
import math

import gymnasium as gym
import numpy as np

import parafoil_env  # noqa: F401
from agents.evaluation import CONDITIONS
from baselines.glide_polar import glide_polar
from baselines.landing import PrecisionLandingPolicy
from parafoil_env.envs.engine import actions_from_brakes

LANDING = "Parafoil9DOF-LandingZone-v0"
VARIANTS = {"estimated wind, speed-up 25 m, model-timed flare": {},
            "oracle wind, speed-up 25 m, model-timed flare": {"wind": "oracle"},
            "estimated wind, speed-up 20 m, flare 6 m": {"speed_up_m": 20.0, "flare_timing": "fixed"},
            "estimated wind, flare 4 m, no speed-up": {"flare_height_m": 4.0, "speed_up_m": 0.0,
                                                       "flare_timing": "fixed"},
            "estimated wind, no flare": {"flare_height_m": None, "speed_up_m": 0.0}}

# (speed-up height, flare height) pairs of `--flare-sweep` (m; None: no flare; "model": timed by shooting)
SPEED_UP_AND_FLARE = ((0.0, None), (0.0, 4.0), (15.0, 5.0), (18.0, 6.0), (20.0, 5.0), (20.0, 6.0), (20.0, 7.0),
                      (25.0, 6.0), (25.0, 8.0), (30.0, 6.0), (15.0, "model"), (20.0, "model"), (25.0, "model"),
                      (30.0, "model"))


def energy_ratio(engine):
    """Per release: height over the height the zero-brake glide straight to the target needs in the
    true steady wind (below 1: unreachable; 0 where even that glide cannot make headway)."""
    polar = glide_polar(engine.sim.model)
    x, w = engine.sim.X, engine.sim.W
    dist = np.hypot(x[:, 0], x[:, 1])
    along = -(w[:, 0] * x[:, 0] + w[:, 1] * x[:, 1]) / dist            # tailwind toward the target
    ground = polar.airspeed_h[0] + along
    return np.where(ground > 0, engine.metric("payload_height_m") / polar.sink[0] * ground / dist, 0.0)


def drops(condition, kwargs, n, base_seed):
    """Fly n drops; the summary row, and per drop the steady wind speed, touchdown point and miss."""
    env = gym.make_vec(LANDING, num_envs=n, autoreset_mode="SAME_STEP", frame_skip=5, **CONDITIONS[condition])
    policy = PrecisionLandingPolicy(env, **kwargs)
    obs, _ = env.reset(seed=base_seed)
    engine = env.unwrapped.engine
    energy = energy_ratio(engine)
    wind_speed = np.hypot(engine.sim.W[:, 0], engine.sim.W[:, 1])
    rows, done, errors = {}, np.zeros(n, dtype=bool), []
    keys = ("distance_m", "vertical_speed_m_s", "horizontal_speed_m_s", "is_success")
    while not done.all():
        action, _ = policy.predict(obs)
        live = ~done
        errors.append(np.hypot(*(policy.estimator.estimate[live, :2] - engine.sim.W[live, :2]).T))
        obs, _, term, trunc, info = env.step(action)
        for i in np.flatnonzero((term | trunc) & ~done):
            rows[i] = [info["final_info"][k][i] for k in keys] + list(info["final_info"]["state"][i, :2])
            done[i] = True
    miss, vz, vh, ok, north, east = np.array([rows[i] for i in range(n)], dtype=float).T
    summary = {"cep50": np.percentile(miss, 50), "cep90": np.percentile(miss, 90), "cep99": np.percentile(miss, 99),
               "vz": vz.mean(), "vh": vh.mean(), "success": ok.mean(), "unreachable": int(np.sum(energy < 1.0)),
               "marginal": int(np.sum(energy < 1.2)),
               "cep90_energetic": np.percentile(miss[energy >= 1.2], 90) if np.any(energy >= 1.2) else math.nan,
               "wind_error": float(np.concatenate(errors).mean())}
    return summary, {"wind_speed": wind_speed, "miss": miss, "north": north, "east": east, "vz": vz, "energy": energy}


def wind_bins(per_drop, edges=(0.0, 2.0, 4.0, 6.0, 8.0)):
    """(bin label, drops, CEP50, CEP90) per steady-wind-speed bin."""
    out = []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        m = per_drop["miss"][(per_drop["wind_speed"] >= lo) & (per_drop["wind_speed"] < hi)]
        if m.size:
            out.append((f"{lo:g}-{hi:g} m/s", m.size, np.percentile(m, 50), np.percentile(m, 90)))
    return out


def scatter_figure(path, per_condition):
    """Touchdown points of the joint around the target, one panel per condition."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(per_condition), figsize=(5 * len(per_condition), 5), squeeze=False)
    for ax, (condition, d) in zip(axes[0], per_condition.items(), strict=True):
        points = ax.scatter(d["east"], d["north"], c=d["wind_speed"], s=8, cmap="viridis", vmin=0, vmax=8)
        for radius in (10.0, 50.0):
            ax.add_patch(plt.Circle((0, 0), radius, fill=False, ls="--", color="k", lw=0.8))
        ax.set(title=f"{condition} ({d['miss'].size} drops)", xlabel="east (m)", ylabel="north (m)",
               xlim=(-150, 150), ylim=(-150, 150), aspect="equal")
        ax.grid(alpha=0.3)
    fig.colorbar(points, ax=axes[0].tolist(), label="steady wind (m/s)")
    fig.suptitle("Touchdown points (circles: 10 m and 50 m; misses beyond 150 m off the axes)")
    fig.savefig(path, dpi=90)
    plt.close(fig)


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


class ForcedFlare(PrecisionLandingPolicy):
    """The default guidance with each row's flare height given (`flare_at`, m; -1: no flare) instead of
    searched: the same drop flown once per height meets the same gusts' noise up to the flare."""

    def __init__(self, env, flare_at):
        super().__init__(env)
        self.forced = np.asarray(flare_at, dtype=float)

    def _time_flare(self, i, x, wind, height):
        self.flare_at[i] = self.forced[i]


def flare_hindsight(condition, n, base_seed, heights):
    """(n, K) touchdown vertical speeds of n drops, each flown with each of the K flare heights (m; -1:
    the speed-up without a flare): the best height per drop, known only in hindsight, bounds what any
    timing of this flare can do in the drop's gusts."""
    heights = np.asarray(heights, dtype=float)
    env = gym.make_vec(LANDING, num_envs=n * heights.size, autoreset_mode="SAME_STEP", frame_skip=5,
                       **CONDITIONS[condition])
    policy = ForcedFlare(env, np.tile(heights, n))
    obs, _ = env.reset(seed=[base_seed + d for d in range(n) for _ in heights])
    vz, done = np.zeros(n * heights.size), np.zeros(n * heights.size, dtype=bool)
    while not done.all():
        action, _ = policy.predict(obs)
        obs, _, term, trunc, info = env.step(action)
        for i in np.flatnonzero((term | trunc) & ~done):
            vz[i], done[i] = info["final_info"]["vertical_speed_m_s"][i], True
    env.close()
    return vz.reshape(n, heights.size)


def glide_scatter(condition, brake, n, base_seed, drop_m=30.0):
    """What turbulence does to a steady glide: n canopies hold `brake` (no asymmetric brake) from the
    release; per `drop_m` of height lost, the ground distance made good through the steady air mass
    (position minus the steady wind's drift). Returns the distances of all windows."""
    env = gym.make_vec(LANDING, num_envs=n, autoreset_mode="SAME_STEP", frame_skip=5, **CONDITIONS[condition])
    env.reset(seed=base_seed)
    engine = env.unwrapped.engine
    action = np.tile(actions_from_brakes((brake, 0.0)), (n, 1))
    live = np.ones(n, dtype=bool)                           # the first episode of each row only
    for _ in range(100):                                    # 10 s: settle in the brake's glide
        _, _, term, trunc, _ = env.step(action)
        live &= ~(term | trunc)
    def through_air():
        return engine.sim.X[:, :2] - engine.sim.W[:, :2] * engine.sim.t[:, None]
    start, start_h, windows = through_air(), -engine.sim.X[:, 2].copy(), []
    while live.any():
        _, _, term, trunc, _ = env.step(action)
        live &= ~(term | trunc) & (engine.metric("payload_height_m") > 10.0)
        h, p = -engine.sim.X[:, 2], through_air()
        done = live & (start_h - h >= drop_m)
        windows += list(np.hypot(*(p[done] - start[done]).T))
        start[done], start_h[done] = p[done], h[done]
    env.close()
    return np.array(windows)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--drops", type=int, default=200)
    parser.add_argument("--base-seed", type=int, default=100_000)
    parser.add_argument("--conditions", nargs="+", default=["nominal", "wind+turbulence"], choices=list(CONDITIONS))
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    parser.add_argument("--figure", help="also write the approach figure (plan view, height profile) here")
    parser.add_argument("--scatter", help="also write the touchdown scatter of the first variant here")
    parser.add_argument("--flare-sweep", action="store_true",
                        help="instead: touchdown speeds and misses for speed-up and flare heights (estimated wind)")
    parser.add_argument("--glide-scatter", action="store_true",
                        help="instead: the spread of the ground distance per 30 m of height at fixed brakes")
    parser.add_argument("--flare-hindsight", action="store_true",
                        help="instead: each drop flown once per flare height of 2-10 m (and without a flare), "
                             "against the model-timed flare on the same drops")
    args = parser.parse_args()
    if args.flare_hindsight:
        heights = np.append(np.arange(2.0, 10.25, 0.5), -1.0)
        print(f"{args.drops} drops, scenario seeds {args.base_seed}..., speed-up 25 m, flare brake 1")
        print("| condition | flare | touchdown vz (m/s) |\n|---|---|---:|")
        for condition in args.conditions:
            vz = flare_hindsight(condition, args.drops, args.base_seed, heights)
            for k, h in enumerate(heights):
                print(f"| {condition} | {'none' if h < 0 else f'{h:g} m'} | {vz[:, k].mean():.2f} |")
            timed, _ = drops(condition, {}, args.drops, args.base_seed)
            print(f"| {condition} | best height per drop, in hindsight | {vz[:, :-1].min(axis=1).mean():.2f} |")
            print(f"| {condition} | model-timed (the guidance) | {timed['vz']:.2f} |", flush=True)
        return
    if args.glide_scatter:
        print(f"{args.drops} canopies per row, fixed brake, windows of 30 m of height from 10 s after the release")
        print("| condition | brake | windows | distance per 30 m: mean (m) | std (m) | 5-95 % range (m) |")
        print("|---|---:|---:|---:|---:|---:|")
        for condition in args.conditions:
            for brake in (0.0, 0.35, 0.7):
                d = glide_scatter(condition, brake, args.drops, args.base_seed)
                lo, hi = np.percentile(d, [5, 95])
                print(f"| {condition} | {brake:g} | {d.size} | {d.mean():.1f} | {d.std():.1f} | {lo:.1f} - {hi:.1f} |",
                      flush=True)
        return
    if args.figure:
        approach_figure(args.figure)
    if args.flare_sweep:
        print(f"{args.drops} drops per row, scenario seeds {args.base_seed}...")
        print("| speed-up below | flare at | condition | CEP50 (m) | CEP90 (m) | touchdown vz (m/s) | "
              "touchdown vh (m/s) |")
        print("|---|---|---|---:|---:|---:|---:|")
        for condition in args.conditions:
            for speed_up, height in SPEED_UP_AND_FLARE:
                timed = height == "model"
                kwargs = {"speed_up_m": speed_up, "flare_height_m": 6.0 if timed else height,
                          "flare_timing": "model" if timed else "fixed"}
                r, _ = drops(condition, kwargs, args.drops, args.base_seed)
                labels = ("none" if speed_up == 0 else f"{speed_up:g} m",
                          "model-timed" if timed else "none" if height is None else f"{height:g} m")
                cells = f"{r['cep50']:.1f} | {r['cep90']:.1f} | {r['vz']:.2f} | {r['vh']:.2f}"
                print(f"| {labels[0]} | {labels[1]} | {condition} | {cells} |", flush=True)
        return
    print(f"{args.drops} drops per row, scenario seeds {args.base_seed}...")
    print("| guidance | condition | CEP50 (m) | CEP90 (m) | CEP99 (m) | touchdown vz (m/s) | touchdown vh (m/s) | "
          "success (50 m) | unreachable releases | marginal (< 1.2x the height) | CEP90 without marginal (m) | "
          "wind estimate error (m/s) |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    bins, scatter = [], {}
    for condition in args.conditions:
        for name in args.variants:
            r, per_drop = drops(condition, VARIANTS[name], args.drops, args.base_seed)
            print(f"| {name} | {condition} | {r['cep50']:.1f} | {r['cep90']:.1f} | {r['cep99']:.1f} | {r['vz']:.2f} | "
                  f"{r['vh']:.2f} | {r['success']:.2f} | {r['unreachable']} | {r['marginal']} | "
                  f"{r['cep90_energetic']:.1f} | {r['wind_error']:.2f} |", flush=True)
            bins += [(name, condition, *b) for b in wind_bins(per_drop)]
            if name == args.variants[0]:
                scatter[condition] = per_drop
    print("\n| guidance | condition | steady wind | drops | CEP50 (m) | CEP90 (m) |\n|---|---|---|---:|---:|---:|")
    for name, condition, label, count, c50, c90 in bins:
        print(f"| {name} | {condition} | {label} | {count} | {c50:.1f} | {c90:.1f} |")
    if args.scatter:
        scatter_figure(args.scatter, scatter)


if __name__ == "__main__":
    main()
