"""Reproduce the manoeuvres of AIAA 2006-6130 (Sec. IV-V, Figs. 2, 5-11) and check them.

    python -m reports.paper [--out docs]

writes PNG figures with the paper's panels and a validation table
(`validation.md`, `validation.json`): one row per quantity the paper reports,
its value, ours, the tolerance and pass/fail.
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from baselines.ndi import VARIANTS, run_heading, step_metrics
from parafoil_env import ParafoilModel, ParafoilParams, Schedule, find_trim, simulate
from parafoil_env.simulate import Trajectory
from parafoil_env.tables import lookup_deg

FULL_BRAKE = Schedule.ramps((5.0, 1.0, 0.0), (30.0, 0.0, 0.0))       # Sec. IV-A
TURN_START = 25.0                                                      # Sec. V-A
STALL_DEG = 13.0    # the CD / Cm_c4 break of the reference zero-brake tables lies at 12-13 deg


def model_at(rigging_deg):
    return ParafoilModel(ParafoilParams.paper(rigging_deg=rigging_deg))


def from_glide(rigging_deg, control, duration):
    """Simulate from the zero-brake trim at 1000 m (the paper's start)."""
    model = model_at(rigging_deg)
    return simulate(model, find_trim(model, 0.0)[0].state, control, duration)


def turn(delta_a, duration=150.0):
    """Straight glide for 25 s, then delta_a ramped in over 1 s and held (Figs. 8-11)."""
    return from_glide(9.0, Schedule.ramps((TURN_START, 0.0, delta_a)), duration)


def runs():
    """Every trajectory the figures and the table need."""
    out = {f"flare_mu{mu}": from_glide(mu, FULL_BRAKE, 60.0) for mu in (6, 9, 12)}
    for da in (0.05, 0.12, 0.24, -0.24):
        out[f"turn_{da:+.2f}"] = turn(da)
    return out


# -- measurements ------------------------------------------------------------

def _window(traj, t0, t1):
    return (traj.t >= t0) & (traj.t <= t1)


def deg(x):
    return np.degrees(x)


def steady_turn(traj, t0=100.0):
    """Mean yaw rate rp, heading rate, alpha, gamma, horizontal speed after t0."""
    w = _window(traj, t0, traj.t[-1])
    heading_rate = np.gradient(np.unwrap(traj["psi_p"]), traj.t)
    speed = np.hypot(traj["uc"], traj["vc"])
    return {"rp_deg_s": deg(traj["rp"][w].mean()), "heading_rate_deg_s": deg(heading_rate[w].mean()),
            "alpha_deg": deg(traj["alpha_p"][w].mean()), "gamma_deg": deg(traj["gamma"][w].mean()),
            "radius_m": speed[w].mean() / abs(heading_rate[w].mean())}


def flare_response(traj):
    """Peak pitch-up after the brake ramp at 5 s, its timing and uc there; the
    post-stall trim (mean over 25-30 s); settling (theta_p within 0.5 deg of its
    trim value for good) and the pitch cycles (extrema of theta_p / 2)."""
    from scipy.signal import find_peaks

    w = _window(traj, 5.0, 15.0)
    theta = deg(traj["theta_p"])
    i_peak = np.flatnonzero(w)[np.argmax(theta[w])]
    held = _window(traj, 25.0, 30.0)
    theta_trim = theta[held].mean()
    off = np.flatnonzero(_window(traj, 5.0, 30.0) & (np.abs(theta - theta_trim) > 0.5))
    settle = traj.t[off[-1]] - 5.0 if off.size else 0.0
    span = theta[_window(traj, 5.0, 30.0)]
    extrema = sum(find_peaks(sign * span, prominence=0.3)[0].size for sign in (1.0, -1.0))
    i_slow = np.flatnonzero(w)[np.argmin(traj["uc"][w])]
    return {"peak_delay_s": traj.t[i_peak] - 5.0, "uc_at_peak": traj["uc"][i_peak],
            "uc_min": traj["uc"][i_slow], "uc_min_delay_s": traj.t[i_slow] - 5.0,
            "trim_alpha_deg": deg(traj["alpha_p"][held].mean()),
            "trim_gamma_deg": deg(traj["gamma"][held].mean()),
            "settle_s": settle, "cycles": extrema / 2.0, "alpha_end_deg": deg(traj["alpha_p"][-1])}


def height_in_turns(traj, turns=3.5):
    """Height lost from the start of the brake until the heading has turned `turns` times."""
    psi = np.unwrap(traj["psi_p"])
    i0 = int(np.searchsorted(traj.t, TURN_START))
    done = np.flatnonzero(np.abs(psi - psi[i0]) >= 2 * math.pi * turns)
    return traj["height"][i0] - traj["height"][done[0]] if done.size else math.nan


@dataclass
class Row:
    quantity: str
    source: str
    paper: float
    ours: float
    tolerance: str
    passed: bool
    note: str = ""


def _row(quantity, source, paper, ours, abs_tol=None, rel_tol=None, note=""):
    if abs_tol is not None:
        ok, tol = abs(ours - paper) <= abs_tol, f"+/- {abs_tol:g}"
    else:
        ok, tol = abs(ours - paper) <= rel_tol * abs(paper), f"+/- {100 * rel_tol:g} %"
    return Row(quantity, source, float(paper), float(ours), tol, bool(ok), note)


def _bound_row(quantity, source, bound, ours, below, note=""):
    ok = ours < bound if below else ours > bound
    return Row(quantity, source, float(bound), float(ours), ("< " if below else "> ") + f"{bound:g}",
               bool(ok), note)


def validation(trajs):
    rows = []
    m9 = model_at(9.0)
    glide = find_trim(m9, 0.0)[0]
    rows.append(_row("zero-brake trim alpha_p at mu 9 (deg)", "Sec. IV, Fig. 3", 11.0, glide.alpha_deg, 1.0))
    rows.append(_row("zero-brake glide angle at mu 9 (deg)", "Sec. IV, Fig. 4", 19.0, glide.gamma_deg, 1.5))
    straight = trajs["turn_+0.24"]
    i25 = int(np.searchsorted(straight.t, TURN_START))
    rows.append(_row("height lost in the first 25 s (m)", "Sec. V-A", 100.0,
                     straight["height"][0] - straight["height"][i25], rel_tol=0.1))
    rows.append(_row("range covered in the first 25 s (m)", "Sec. V-A", 275.0, straight["xc"][i25],
                     rel_tol=0.1))
    f9 = flare_response(trajs["flare_mu9"])
    rows.append(_row("full-brake trim glide angle at mu 9 (deg)", "Sec. IV-A", 52.0, f9["trim_gamma_deg"], 2.0,
                     note="the paper also says 55 deg once"))
    rows.append(_row("full-brake trim alpha_p at mu 9 (deg)", "Sec. IV-A", 38.0, f9["trim_alpha_deg"], 1.5))
    rows.append(_row("time to the post-stall trim after full brake (s)", "Sec. IV-A", 8.0, f9["settle_s"],
                     rel_tol=0.25, note="settled: theta_p within 0.5 deg of its trim for good"))
    rows.append(Row("oscillation cycles before the post-stall trim", "Sec. IV-A", 1.5, f9["cycles"],
                    "1 to 2", bool(1.0 <= f9["cycles"] <= 2.0),
                    "extrema of theta_p (prominence 0.3 deg) / 2"))
    rows.append(_row("peak pitch-up after the ramp starts (s)", "Sec. IV-B", 2.5, f9["peak_delay_s"], 0.5))
    rows.append(_row("recovery at mu 9: alpha_p 30 s after release (deg)", "Sec. IV-B", glide.alpha_deg,
                     f9["alpha_end_deg"], 1.0, note="paper: recovers to the zero-brake trim"))
    f6, f12 = flare_response(trajs["flare_mu6"]), flare_response(trajs["flare_mu12"])
    rows.append(_bound_row("no recovery at mu 6: alpha_p 30 s after release (deg)", "Sec. IV-B", 25.0,
                           f6["alpha_end_deg"], below=False, note="stays post-stall"))
    rows.append(_bound_row("mu 12 finds a pre-stall full-brake trim: alpha_p (deg)", "Sec. IV-B", STALL_DEG + 2,
                           f12["trim_alpha_deg"], below=True))
    for mu, f, paper_uc in ((6, f6, 4.0), (9, f9, 6.5), (12, f12, 8.0)):
        rows.append(_row(f"uc at peak pitch-up, mu {mu} (m/s)", "Sec. IV-B, Fig. 7", paper_uc, f["uc_at_peak"],
                         1.5, note=f"minimum uc {f['uc_min']:.1f} m/s, {f['uc_min_delay_s']:.1f} s "
                         "after the ramp starts"))
    for mu, ds, paper_gammas in ((12.0, 1.0, (30.0, 50.0)), (6.0, 0.0, (28.0, 50.0))):
        stable = [t for t in find_trim(model_at(mu), ds) if t.stable]
        for g, t in zip(paper_gammas, stable, strict=False):
            rows.append(_row(f"stable trim glide angle, mu {mu:g}, delta_s {ds:g} (deg)", "Sec. IV, Fig. 4",
                             g, t.gamma_deg, 5.0, note=f"{len(stable)} stable trims found"))
    full = steady_turn(trajs["turn_+0.24"])
    rows.append(_row("steady yaw rate r_p at delta_a 0.24 (deg/s)", "Sec. VI-E", 15.6, full["rp_deg_s"],
                     rel_tol=0.05))
    rows.append(_row("height lost in 3.5 turns at delta_a 0.24 (m)", "Sec. V-A", 450.0,
                     height_in_turns(trajs["turn_+0.24"]), rel_tol=0.1))
    rows.append(_row("turn diameter at delta_a 0.24 (m)", "Sec. V-A", 75.0, 2 * full["radius_m"], rel_tol=0.15,
                     note="printed as a 75 m radius; 15.6 deg/s at ~10 m/s is a ~35 m radius (docs/MODEL.md)"))
    left = steady_turn(trajs["turn_-0.24"])
    rows.append(_row("left turn mirrors right: r_p(-0.24) + r_p(+0.24) (deg/s)", "Sec. V-A", 0.0,
                     left["rp_deg_s"] + full["rp_deg_s"], 1e-6))
    half = steady_turn(trajs["turn_+0.12"])
    rows.append(_row("yaw rate ratio delta_a 0.12 / 0.24", "Sec. V-B", 0.5, half["rp_deg_s"] / full["rp_deg_s"],
                     0.05))
    rows.append(_bound_row("alpha_p in the delta_a 0.24 turn (deg)", "Sec. V-B", STALL_DEG, full["alpha_deg"],
                           below=False, note="post-stall"))
    rows.append(_bound_row("alpha_p in the delta_a 0.12 turn (deg)", "Sec. V-B", STALL_DEG, half["alpha_deg"],
                           below=False, note="post-stall"))
    small = steady_turn(trajs["turn_+0.05"])
    rows.append(_bound_row("alpha_p in the delta_a 0.05 turn (deg)", "Sec. V-B", STALL_DEG, small["alpha_deg"],
                           below=True, note="pre-stall"))
    return rows


def table_markdown(rows):
    lines = ["| quantity | source | paper | ours | tolerance | pass | note |",
             "|---|---|---:|---:|---|---|---|"]
    for r in rows:
        lines.append(f"| {r.quantity} | {r.source} | {r.paper:.4g} | {r.ours:.4g} | {r.tolerance} | "
                     f"{'yes' if r.passed else '**no**'} | {r.note} |")
    return "\n".join(lines) + "\n"


# -- figures -------------------------------------------------------------------

def _panels(trajs, labels, series, title, path, ncols=2):
    import matplotlib.pyplot as plt

    nrows = math.ceil(len(series) / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(5.2 * ncols, 2.1 * nrows), squeeze=False)
    for ax, (ylabel, xfun, yfun) in zip(axes.flat, series, strict=False):
        for traj, label in zip(trajs, labels, strict=True):
            ax.plot(xfun(traj), yfun(traj), label=label, lw=1.2)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    for ax in axes.flat[len(series):]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _identity(x):
    return x


def _time(name, scale=deg):
    return (lambda tr: tr.t, lambda tr: scale(tr[name]))


def _canopy_series():
    return [("phi_p (deg)", *_time("phi_p")), ("theta_p (deg)", *_time("theta_p")),
            ("r_p (deg/s)", *_time("rp")), ("alpha_p (deg)", *_time("alpha_p")),
            ("beta_p (deg)", *_time("beta_p")), ("glide angle (deg)", *_time("gamma")),
            ("height vs range (m)", lambda tr: tr["xc"], lambda tr: tr["height"]),
            ("cross range vs range (m)", lambda tr: tr["xc"], lambda tr: tr["yc"]),
            ("delta_s", *_time("delta_s", _identity)), ("delta_a", *_time("delta_a", _identity))]


def _joint_series():
    series = [(f"{n} (m/s)", *_time(n, _identity)) for n in ("uc", "vc", "wc")]
    series += [(f"F{c} (N)", lambda tr: tr.t, lambda tr, i=i: tr["joint_force"][:, i])
               for i, c in enumerate(("cx", "cy", "cz"))]
    series += [(f"{n} (deg)", *_time(n)) for n in ("phi_b", "theta_b", "psi_b", "psi_p")]
    return series


def figure_tables(path):
    import matplotlib.pyplot as plt

    p = ParafoilParams.paper()
    alpha = np.linspace(-20, 80, 401)
    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    for ds, label in ((0.0, "zero brake"), (0.5, "half brake"), (1.0, "full brake")):
        cl, cd, cm = lookup_deg(p, alpha, ds)
        for ax, y in zip(axes.flat, (cl, cd, cm, cl / cd), strict=True):
            ax.plot(alpha, y, label=label)
    for ax, name in zip(axes.flat, ("C_L", "C_D (canopy)", "C_m c/4", "L/D (canopy)"), strict=True):
        ax.set_xlabel("alpha_p (deg)")
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axes[0, 0].legend()
    fig.suptitle("Longitudinal tables of the reference set (analogue of Fig. 2)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def figure_turns_3d(trajs, path):
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    for key, label in (("turn_+0.24", "delta_a = +0.24"), ("turn_-0.24", "delta_a = -0.24")):
        tr = trajs[key]
        w = tr.t <= 100.0
        ax.plot(tr["xc"][w], tr["yc"][w], tr["height"][w], label=label)
    ax.set_xlabel("range (m)")
    ax.set_ylabel("cross range (m)")
    ax.set_zlabel("height (m)")
    ax.legend()
    ax.set_title("Full right and left brake, mu = 9 deg (analogue of Fig. 8)")
    fig.savefig(path, dpi=90)
    plt.close(fig)


def figures(trajs, out):
    figure_tables(out / "fig02_tables.png")
    _panels([trajs["flare_mu9"]], ["mu = 9 deg"], _canopy_series(),
            "Full symmetric brake 5-30 s, canopy (analogue of Fig. 5)", out / "fig05_flare_canopy.png")
    _panels([trajs["flare_mu9"]], ["mu = 9 deg"], _joint_series(),
            "Full symmetric brake 5-30 s, joint and payload (analogue of Fig. 6)", out / "fig06_flare_joint.png")
    flares = [trajs[f"flare_mu{mu}"] for mu in (6, 9, 12)]
    fig7 = [("theta_b (deg)", *_time("theta_b")), ("theta_p (deg)", *_time("theta_p")),
            ("alpha_p (deg)", *_time("alpha_p")), ("delta_s", *_time("delta_s", _identity)),
            ("glide angle (deg)", *_time("gamma")), ("uc (m/s)", *_time("uc", _identity)),
            ("wc (m/s)", *_time("wc", _identity))]
    _panels(flares, ["mu = 6", "mu = 9", "mu = 12"], fig7, "Full brake for three rigging angles (Fig. 7)",
            out / "fig07_rigging.png")
    figure_turns_3d(trajs, out / "fig08_turns_3d.png")
    lr = [trajs["turn_+0.24"], trajs["turn_-0.24"]]
    _panels(lr, ["delta_a = +0.24", "delta_a = -0.24"], _canopy_series(),
            "Full asymmetric brake from 25 s, canopy (analogue of Fig. 9)", out / "fig09_turn_canopy.png")
    _panels(lr, ["delta_a = +0.24", "delta_a = -0.24"], _joint_series(),
            "Full asymmetric brake from 25 s, joint and payload (analogue of Fig. 10)",
            out / "fig10_turn_joint.png")
    _panels([trajs[f"turn_{da:+.2f}"] for da in (0.05, 0.12, 0.24)], ["0.05", "0.12", "0.24"],
            _canopy_series(), "Asymmetric brake delta_a = 0.05, 0.12, 0.24 (analogue of Fig. 11)",
            out / "fig11_delta_a.png")


# -- NDI closed loop (Sec. VI, Figs. 13-14) -----------------------------------------------

FIG14_COMMANDS_DEG = ((0.0, 0.0), (20.0, 90.0), (45.0, 180.0), (70.0, 90.0), (95.0, 0.0))
FIG14_DURATION = 130.0


def fig14_command(t):
    """The Fig. 14 heading sequence (rad) at time t."""
    value = 0.0
    for t0, deg_cmd in FIG14_COMMANDS_DEG:
        if t >= t0:
            value = deg_cmd
    return math.radians(value)


def ndi_runs(trajs):
    """Fig. 13 (inner loop vs open loop) and the Fig. 14 sequence for every NDI variant."""
    model = ParafoilModel(delta_a_limit=math.inf)
    x0 = find_trim(model, 0.0)[0].state
    r_ss = math.radians(steady_turn(trajs["turn_+0.24"], 80.0)["rp_deg_s"])
    ramp = Schedule.ramps((TURN_START, 0.0, 0.24))
    out = {"r_ss": r_ss, "inner": run_heading(model, "paper", x0, None, 100.0,
                                               r_cmd=lambda t: r_ss * ramp(t)[1] / 0.24)}
    for name in VARIANTS:
        out[name] = run_heading(model, name, x0, fig14_command, FIG14_DURATION)
    return out


def ndi_metrics(run):
    err = deg(np.angle(np.exp(1j * (run["command"] - run["states"][:, 8]))))
    settle, overshoot = step_metrics(run["t"], err, [t for t, _ in FIG14_COMMANDS_DEG[1:]])
    return {"heading_rms_deg": float(np.sqrt(np.mean(err ** 2))), "settling_s": settle, "overshoot_deg": overshoot,
            "saturation_fraction": float(np.mean(run["saturated"])),
            "max_delta_a": float(np.abs(run["delta_a"]).max()), "max_demand": float(np.abs(run["demand"]).max()),
            "final_error_deg": float(err[-1]), "diverged_at_s": run["diverged_at"]}


def ndi_validation(ndi):
    inner = ndi["inner"]
    late = inner["t"] >= 80.0
    rows = [_row("inner loop: steady yaw-rate error vs the open-loop 0.24 turn (deg/s)", "Sec. VI-E, Fig. 13", 0.0,
                 deg(np.mean(inner["states"][late, 14]) - ndi["r_ss"]), 0.5,
                 note=f"r_cmd = {deg(ndi['r_ss']):.2f} deg/s, ideal actuator")]
    for name in ("sat040", "sat024", "best"):
        m = ndi_metrics(ndi[name])
        settling = ", ".join(f"{s:.1f}" for s in m["settling_s"])
        rows.append(_row(f"Fig. 14 sequence, {name}: heading error 35 s after the last step (deg)", "Sec. VI-F",
                         0.0, m["final_error_deg"], 1.0, note=f"settling {settling} s"))
    return rows


def ndi_table(ndi):
    lines = ["| variant | heading RMS (deg) | settling per step (s, 5 deg band) | overshoot per step (deg) | "
             "saturated fraction | max delta_a | max demand | diverged at (s) |",
             "|---|---:|---|---|---:|---:|---:|---|"]
    metrics = {}
    for name, variant in VARIANTS.items():
        m = metrics[name] = ndi_metrics(ndi[name])
        rms = "diverged" if m["diverged_at_s"] else f"{m['heading_rms_deg']:.1f}"
        lines.append(f"| {variant.name} | {rms} | {', '.join(f'{s:.1f}' for s in m['settling_s'])} | "
                     f"{', '.join(f'{o:.1f}' for o in m['overshoot_deg'])} | {m['saturation_fraction']:.2f} | "
                     f"{m['max_delta_a']:.3f} | {m['max_demand']:.2f} | {m['diverged_at_s'] or '-'} |")
    return "\n".join(lines) + "\n", metrics


def figure_ndi(trajs, ndi, out):
    import matplotlib.pyplot as plt

    open_loop, inner = trajs["turn_+0.24"], ndi["inner"]
    fig, axes = plt.subplots(3, 2, figsize=(10.4, 7.5))
    pairs = (("phi_p (deg)", 6), ("theta_p (deg)", 7), ("r_p (deg/s)", 14), ("psi_p (deg)", 8))
    w = open_loop.t <= 100.0
    for ax, (label, j) in zip(axes.flat, pairs, strict=False):
        ol = open_loop.states[w, j]
        cl = inner["states"][:, j]
        if j == 8:
            ol, cl = np.unwrap(ol), np.unwrap(cl)
        ax.plot(open_loop.t[w], deg(ol), label="open loop, delta_a = 0.24")
        ax.plot(inner["t"], deg(cl), "--", label="NDI inner loop, r_cmd = r_ss")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[2, 0].plot(open_loop["xc"][w], open_loop["height"][w])
    axes[2, 0].plot(inner["states"][:, 0], -inner["states"][:, 2], "--")
    axes[2, 0].set_ylabel("height vs range (m)")
    axes[2, 1].plot(open_loop.t[w], open_loop["delta_a"][w])
    axes[2, 1].plot(inner["t"], inner["delta_a"], "--")
    axes[2, 1].set_ylabel("delta_a")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("Turn response, open loop vs NDI inner loop (analogue of Fig. 13)")
    fig.tight_layout()
    fig.savefig(out / "fig13_ndi_inner.png", dpi=90)
    plt.close(fig)

    run = ndi["sat040"]                  # the paper's apparent |delta_a| <= 0.4
    controls = np.column_stack([np.zeros_like(run["delta_a"]), run["delta_a"]])
    model = ParafoilModel(delta_a_limit=0.4)
    traj = Trajectory(t=run["t"], states=run["states"], controls=controls,
                      outputs=model.outputs(run["states"], controls))
    series = _canopy_series()
    series.insert(2, ("psi_p (deg)", lambda tr: tr.t, lambda tr: deg(np.unwrap(tr["psi_p"]))))
    _panels([traj], ["NDI, |delta_a| <= 0.4"], series, "Heading tracking with NDI, canopy (analogue of Fig. 14)",
            out / "fig14_ndi_heading.png")

    fig, axes = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    cmd = ndi["sat040"]["command"]
    axes[0].plot(ndi["sat040"]["t"], deg(np.unwrap(cmd)), "k:", label="command")
    for name, variant in VARIANTS.items():
        run = ndi[name]
        axes[0].plot(run["t"], deg(np.unwrap(run["states"][:, 8])), label=variant.name)
        axes[1].plot(run["t"], run["delta_a"])
        axes[2].plot(run["t"], deg(run["states"][:, 14]))
    axes[0].set_ylabel("psi_p (deg)")
    axes[1].set_ylabel("delta_a")
    axes[1].set_ylim(-0.45, 0.45)
    axes[1].text(0.01, 0.05, "ideal actuator: demand beyond the axis, then divergence", transform=axes[1].transAxes,
                 fontsize=8)
    axes[2].set_ylabel("r_p (deg/s)")
    axes[2].set_ylim(-30, 30)
    axes[2].set_xlabel("time (s)")
    axes[0].legend(fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle("Heading tracking with NDI (Fig. 14 sequence), actuator variants")
    fig.tight_layout()
    fig.savefig(out / "fig14_ndi_variants.png", dpi=90)
    plt.close(fig)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("docs"), help="output folder (default: docs)")
    parser.add_argument("--no-figures", action="store_true", help="only the validation table")
    args = parser.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    args.out.mkdir(parents=True, exist_ok=True)
    trajs = runs()
    ndi = ndi_runs(trajs)
    rows = validation(trajs) + ndi_validation(ndi)
    table, metrics = ndi_table(ndi)
    (args.out / "ndi_variants.md").write_text(table)
    (args.out / "ndi_variants.json").write_text(json.dumps(metrics, indent=1))
    (args.out / "validation.md").write_text(table_markdown(rows))
    (args.out / "validation.json").write_text(json.dumps([asdict(r) for r in rows], indent=1))
    if not args.no_figures:
        figures(trajs, args.out)
        figure_ndi(trajs, ndi, args.out)
    print(table_markdown(rows))
    print(table)
    print(f"{sum(r.passed for r in rows)} of {len(rows)} rows pass; written to {args.out}/")


if __name__ == "__main__":
    main()
