"""Trims, stability and bifurcations versus rigging angle (Sec. IV, Figs. 3-4) and steady turns (Sec. V).

    python -m reports.bifurcation [--out docs] [--brake 0 0.5 1] [--mu-range -10 15]

writes the analogues of Figs. 3 and 4 (alpha_p and glide angle versus mu; solid
stable, dashed unstable, squares Hopf points, circles folds), a design chart
(zero-brake glide ratio and full-brake glide angle versus mu), the special
points and trims at selected rigging angles (Markdown and JSON), and the steady
turns versus delta_a at mu = 9 deg for delta_s = 0 and 0.5, checked against
time simulation.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from parafoil_env import ParafoilModel, ParafoilParams, Schedule, find_trim, simulate
from parafoil_env.continuation import continue_glides
from parafoil_env.turns import continue_turns

SELECTED_MU_DEG = (-5.0, 0.0, 3.0, 6.0, 9.0, 12.0, 15.0)
COLORS = {0.0: "tab:blue", 0.5: "tab:green", 1.0: "tab:red"}
TURN_CHECK_DELTA_A = (0.05, 0.12, 0.24)


def _segments(points, key):
    """Consecutive runs of equal stability, each joined to the next point."""
    runs, current = [], [points[0]]
    for p in points[1:]:
        current.append(p)
        if p.stable != current[0].stable:
            runs.append(current)
            current = [p]
    runs.append(current)
    return [([q.mu_deg for q in r], [getattr(q, key) for q in r], r[0].stable) for r in runs]


def figure_branches(branches, key, ylabel, title, path):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 6))
    for ds, brs in branches.items():
        color = COLORS.get(ds, None)
        for b in brs:
            for mu, y, stable in _segments(b.points, key):
                ax.plot(mu, y, "-" if stable else "--", color=color, lw=1.6 if stable else 1.0)
            for s in b.special:
                marker = "s" if s.kind == "hopf" else ("o" if s.kind == "fold" else "^")
                ax.plot(s.mu_deg, getattr(s, key), marker, color=color, mfc="none" if s.kind == "fold" else color,
                        ms=6)
        ax.plot([], [], "-", color=color, label=f"delta_s = {ds:g}")
    ax.plot([], [], "k-", label="stable")
    ax.plot([], [], "k--", label="unstable")
    ax.plot([], [], "ks", label="Hopf point")
    ax.plot([], [], "ko", mfc="none", label="fold")
    ax.set_xlabel("rigging angle mu (deg)")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def figure_design(branches, path):
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for ds, ax, key, label in ((0.0, a1, "ratio", "zero-brake glide ratio L/D (stable trims)"),
                               (1.0, a2, "gamma_deg", "full-brake glide angle (deg, stable trims)")):
        for b in branches.get(ds, []):
            mu = np.array([p.mu_deg for p in b.points])
            y = np.array([1.0 / math.tan(math.radians(p.gamma_deg)) if key == "ratio" else p.gamma_deg
                          for p in b.points])
            mask = np.array([p.stable for p in b.points])
            ax.plot(mu, np.where(mask, y, np.nan), "-", color=COLORS[ds])
        ax.axvline(9.0, color="k", ls=":", label="paper's choice mu = 9 deg")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    a2.set_xlabel("rigging angle mu (deg)")
    fig.suptitle("Design chart: glide (zero brake) and flare capability (full brake) versus rigging")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def trims_at(model, brakes, mus=SELECTED_MU_DEG):
    rows = []
    for mu in mus:
        m = model.with_params(rigging_rad=math.radians(mu))
        for ds in brakes:
            for t in find_trim(m, ds):
                rows.append({"mu_deg": mu, "delta_s": ds, "alpha_deg": t.alpha_deg, "gamma_deg": t.gamma_deg,
                             "glide_ratio": t.glide_ratio, "airspeed_m_s": t.airspeed, "sink_m_s": t.sink_rate,
                             "stable": t.stable, "residual": t.residual,
                             "leading_eigenvalue": [float(t.eigenvalues[0].real), float(t.eigenvalues[0].imag)]})
    return rows


def turn_check(model, glide):
    """Continuation against the steady state of the Fig. 11 simulations."""
    rows = []
    turns = {r["delta_a"]: r for r in continue_turns(model, glide.state, 0.0, TURN_CHECK_DELTA_A)}
    for da in TURN_CHECK_DELTA_A:
        traj = simulate(model, glide.state, Schedule.ramps((25.0, 0.0, da)), 150.0)
        late = traj.t >= 120.0
        sim = {"yaw_rate_deg_s": math.degrees(traj["rp"][late].mean()), "sink_rate_m_s": traj["wc"][late].mean(),
               "alpha_deg": math.degrees(traj["alpha_p"][late].mean()),
               "bank_deg": math.degrees(traj["phi_p"][late].mean())}
        cont = turns[da]
        rows.append({"delta_a": da, **{f"{k}_continuation": cont[k] for k in sim},
                     **{f"{k}_simulation": v for k, v in sim.items()},
                     "max_relative_difference": max(abs(cont[k] - v) / abs(v) for k, v in sim.items())})
    return rows


def figure_turns(turns, path):
    import matplotlib.pyplot as plt

    keys = (("yaw_rate_deg_s", "yaw rate r_p (deg/s)"), ("radius_m", "turn radius (m)"),
            ("sink_rate_m_s", "sink rate (m/s)"), ("alpha_deg", "alpha_p (deg)"), ("bank_deg", "bank phi_p (deg)"),
            ("sideslip_deg", "sideslip beta_p (deg)"))
    fig, axes = plt.subplots(3, 2, figsize=(10, 8), sharex=True)
    for ds, rows in turns.items():
        da = np.array([r["delta_a"] for r in rows])
        stable = np.array([r["stable"] for r in rows])
        for ax, (k, label) in zip(axes.flat, keys, strict=True):
            y = np.array([r[k] for r in rows])
            ax.plot(da, np.where(stable, y, np.nan), "-", color=COLORS[ds], label=f"delta_s = {ds:g}")
            ax.plot(da, np.where(stable, np.nan, y), "--", color=COLORS[ds])
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
    axes[1, 0].set_ylim(0, 300)
    axes[0, 0].legend(fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("delta_a")
    fig.suptitle("Steady turns at mu = 9 deg (solid stable, dashed unstable)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _md_table(rows, columns):
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for r in rows:
        cells = []
        for c in columns:
            v = r[c]
            cells.append(f"{v:.4g}" if isinstance(v, float) else str(v))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("docs"))
    parser.add_argument("--brake", type=float, nargs="+", default=[0.0, 0.5, 1.0], help="delta_s levels")
    parser.add_argument("--mu-range", type=float, nargs=2, default=[-10.0, 15.0], metavar=("LOW", "HIGH"),
                        help="rigging range in degrees")
    args = parser.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    args.out.mkdir(parents=True, exist_ok=True)
    model = ParafoilModel(ParafoilParams.paper(9.0))
    started = time.time()
    branches = {ds: continue_glides(model, ds, tuple(args.mu_range)) for ds in args.brake}
    sweep_s = time.time() - started
    special = [asdict(s) for brs in branches.values() for b in brs for s in b.special]
    special = sorted({(s["delta_s"], round(s["mu_deg"], 6), s["kind"]): s for s in special}.values(),
                     key=lambda s: (s["delta_s"], s["mu_deg"]))
    figure_branches(branches, "alpha_deg", "alpha_p (deg)", "Glide trims versus rigging angle (analogue of Fig. 3)",
                    args.out / "fig03_bifurcation_alpha.png")
    figure_branches(branches, "gamma_deg", "glide angle (deg)", "Glide angle versus rigging angle (analogue of Fig. 4)",
                    args.out / "fig04_bifurcation_gamma.png")
    figure_design(branches, args.out / "fig_design_rigging.png")
    trims = trims_at(model, args.brake)
    glide = find_trim(model, 0.0)[0]
    turns = {ds: continue_turns(model, find_trim(model, ds)[0].state, ds, np.linspace(0.0, 0.24, 25))
             for ds in (0.0, 0.5)}
    figure_turns(turns, args.out / "fig_steady_turns.png")
    check = turn_check(model, glide)
    turn_rows = [{k: v for k, v in r.items() if k not in ("state", "eigenvalues")} | {"delta_s": ds}
                 for ds, rows in turns.items() for r in rows]
    max_residual = max(p.residual for brs in branches.values() for b in brs for p in b.points)
    report = {"sweep_seconds": sweep_s, "max_branch_residual": max_residual, "special_points": special,
              "trims": trims, "turns": turn_rows, "turn_check": check,
              "branches": {str(ds): len(brs) for ds, brs in branches.items()}}
    (args.out / "bifurcation.json").write_text(json.dumps(report, indent=1, default=float))
    md = ["# Special points, trims and steady turns (`python -m reports.bifurcation`)\n",
          f"Full sweep: {sweep_s:.0f} s; largest residual on any branch point {max_residual:.1e}.\n",
          "## Folds and Hopf points\n",
          _md_table(special, ["delta_s", "kind", "mu_deg", "alpha_deg", "gamma_deg", "frequency",
                              "n_unstable_before", "n_unstable_after"]),
          "\n## Trims at selected rigging angles\n",
          _md_table(trims, ["mu_deg", "delta_s", "alpha_deg", "gamma_deg", "glide_ratio", "airspeed_m_s", "sink_m_s",
                            "stable"]),
          "\n## Steady turns at mu = 9 deg\n",
          _md_table([r for k, r in enumerate(turn_rows) if k % 4 == 0],
                    ["delta_s", "delta_a", "yaw_rate_deg_s", "turn_rate_deg_s", "radius_m", "sink_rate_m_s",
                     "alpha_deg", "bank_deg", "sideslip_deg", "stable", "residual"]),
          "\n## Steady turns: continuation against simulation (Fig. 11 runs, mean over 120-150 s)\n",
          _md_table(check, list(check[0].keys()))]
    (args.out / "bifurcation.md").write_text("\n".join(md))
    print("\n".join(md))


if __name__ == "__main__":
    main()
