"""Pseudo-arclength continuation of the steady glides in the rigging angle (Sec. IV, Figs. 3-4).

The paper used AUTO2000. Here: a small continuation on scipy/numpy with a
bordered Newton corrector, the symmetry-reduced spectrum (`stability.py`) at
every point, and step control that watches the number of unstable eigenvalues
and the sign of d mu / d s, bisecting along the arc whenever either changes, so
that folds and Hopf points closer together than one step are each located.

A straight glide is symmetric, so its lateral equations vanish identically; the
branch is traced in the longitudinal unknowns (theta_b, theta_p, uc, wc) and mu
against (qb, qp, uc, wc)_dot = 0, while stability uses the full reduced
Jacobian (lateral modes included).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from parafoil_env.stability import reduced_eigenvalues
from parafoil_env.trim import find_trim

UNKNOWNS = (4, 7, 15, 17)          # theta_b, theta_p, uc, wc
EQUATIONS = (10, 13, 15, 17)       # qb, qp, uc, wc rates
SCALE = np.array([1.0, 1.0, 10.0, 10.0, 1.0])    # y = (theta_b, theta_p, uc / 10, wc / 10, mu)
STABLE_TOL = 1e-9                  # real parts above this count as unstable


@dataclass
class Point:
    mu_deg: float
    alpha_deg: float
    gamma_deg: float
    n_unstable: int
    eigenvalues: np.ndarray
    state: np.ndarray
    residual: float

    @property
    def stable(self):
        return self.n_unstable == 0


@dataclass
class SpecialPoint:
    kind: str              # "fold", "hopf" or "real" (a real eigenvalue crossing without a fold)
    delta_s: float
    mu_deg: float
    alpha_deg: float
    gamma_deg: float
    frequency: float       # rad/s at a Hopf point, 0 otherwise
    n_unstable_before: int
    n_unstable_after: int


@dataclass
class Branch:
    delta_s: float
    points: list = field(default_factory=list)
    special: list = field(default_factory=list)


class GlideSystem:
    """Steady-glide equations F(y) = 0, y = (theta_b, theta_p, uc/10, wc/10, mu)."""

    def __init__(self, model, delta_s):
        self.model, self.delta_s = model, float(delta_s)
        self._models = {}

    def model_at(self, mu):
        m = self._models.get(mu)
        if m is None:
            if len(self._models) > 64:
                self._models.clear()
            m = self._models[mu] = self.model.with_params(rigging_rad=float(mu))
        return m

    @staticmethod
    def state(y):
        x = np.zeros(18)
        x[list(UNKNOWNS)] = y[:4] * SCALE[:4]
        return x

    @staticmethod
    def unknowns(x, mu):
        return np.append(x[list(UNKNOWNS)] / SCALE[:4], mu)

    def F(self, y):
        f, _ = self.model_at(y[4]).derivatives(self.state(y), (self.delta_s, 0.0))
        return f[list(EQUATIONS)]

    def jacobian(self, y, h=1e-7):
        n = y.size
        cols = np.empty((4, n))
        for j in range(n):
            e = np.zeros(n)
            e[j] = h
            cols[:, j] = (self.F(y + e) - self.F(y - e)) / (2 * h)
        return cols

    def point(self, y):
        model, x = self.model_at(y[4]), self.state(y)
        out = model.outputs(x, (self.delta_s, 0.0))
        ev = reduced_eigenvalues(model, x, (self.delta_s, 0.0))
        return Point(mu_deg=math.degrees(y[4]), alpha_deg=math.degrees(out["alpha_p"]),
                     gamma_deg=math.degrees(out["gamma"]), n_unstable=int(np.sum(ev.real > STABLE_TOL)),
                     eigenvalues=ev, state=x, residual=float(np.abs(self.F(y)).max()))


def _tangent(jac, previous=None):
    _, _, vt = np.linalg.svd(jac)
    t = vt[-1]
    if previous is not None and t @ previous < 0:
        t = -t
    return t


def _correct(system, y_pred, t, tol=1e-11, max_iter=12):
    """Newton on [F(y) = 0, t.(y - y_pred) = 0]."""
    y = y_pred.copy()
    for _ in range(max_iter):
        f = system.F(y)
        g = np.append(f, t @ (y - y_pred))
        if np.abs(g).max() < tol:
            return y, True
        bordered = np.vstack([system.jacobian(y), t])
        try:
            y = y - np.linalg.solve(bordered, g)
        except np.linalg.LinAlgError:
            return y, False
        if not np.isfinite(y).all():
            return y, False
    return y, np.abs(system.F(y)).max() < 1e-9


def _classify(system, y, n_before, n_after, fold):
    p = system.point(y)
    ev = p.eigenvalues
    k = int(np.argmin(np.abs(ev.real)))
    hopf = not fold and abs(n_after - n_before) == 2 and abs(ev[k].imag) > 1e-6
    kind = "fold" if fold else ("hopf" if hopf else "real")
    return SpecialPoint(kind=kind, delta_s=system.delta_s, mu_deg=p.mu_deg, alpha_deg=p.alpha_deg,
                        gamma_deg=p.gamma_deg, frequency=abs(ev[k].imag) if hopf else 0.0,
                        n_unstable_before=n_before, n_unstable_after=n_after)


def _locate(system, y0, t0, h, p0, p1, t_mu0, t_mu1, tol=1e-7, depth=0):
    """Bisect the arc (0, h) from y0 until each change of the unstable count or of
    sign(d mu / ds) sits in an interval shorter than `tol`; returns special points."""
    if h < tol or depth > 40:
        y, _ = _correct(system, y0 + h * t0, t0)
        return [_classify(system, y, p0.n_unstable, p1.n_unstable, np.sign(t_mu0) != np.sign(t_mu1))]
    ym, ok = _correct(system, y0 + 0.5 * h * t0, t0)
    if not ok:
        return [_classify(system, y0, p0.n_unstable, p1.n_unstable, np.sign(t_mu0) != np.sign(t_mu1))]
    pm = system.point(ym)
    t_mum = _tangent(system.jacobian(ym), t0)[4]
    out = []
    for (a, ta), (b, tb), start, span in (((p0, t_mu0), (pm, t_mum), y0, 0.5 * h),
                                          ((pm, t_mum), (p1, t_mu1), ym, 0.5 * h)):
        if a.n_unstable != b.n_unstable or np.sign(ta) != np.sign(tb):
            out += _locate(system, start, t0, span, a, b, ta, tb, tol, depth + 1)
    return out


def trace(system, y0, direction, mu_range, h=0.01, h_min=1e-6, h_max=0.03, max_steps=6000):
    """Follow one direction of the branch through y0 until mu leaves `mu_range` (rad)."""
    t = _tangent(system.jacobian(y0))
    if np.sign(t[4]) != direction:
        t = -t
    y, p = y0, system.point(y0)
    points, special = [p], []
    for _ in range(max_steps):
        y_new, ok = _correct(system, y + h * t, t)
        if ok:
            t_new = _tangent(system.jacobian(y_new), t)
            turn = math.acos(min(1.0, abs(float(t_new @ t))))
            ok = turn < 0.05
        if not ok:
            h *= 0.5
            if h < h_min:
                break
            continue
        p_new = system.point(y_new)
        if p_new.n_unstable != p.n_unstable or np.sign(t_new[4]) != np.sign(t[4]):
            special += _locate(system, y, t, h, p, p_new, t[4], t_new[4])
        points.append(p_new)
        y, t, p = y_new, t_new, p_new
        if not mu_range[0] <= y[4] <= mu_range[1]:
            break
        # near a crossing (a real part close to zero) keep steps short, otherwise grow them
        margin = np.min(np.abs(p.eigenvalues.real))
        h = min(h_max, h * 1.3, max(2e-4, 0.2 * margin)) if margin < 0.05 else min(h_max, h * 1.3)
    return points, special


def _on_branch(branch, mu_deg, alpha_deg, tol_deg=0.2):
    """Whether (mu, alpha) lies on the branch's polyline (a seed already traced)."""
    pts = branch.points
    for p, q in zip(pts[:-1], pts[1:], strict=True):
        lo, hi = sorted((p.mu_deg, q.mu_deg))
        if lo - 1e-9 <= mu_deg <= hi + 1e-9:
            w = 0.0 if hi - lo < 1e-12 else (mu_deg - p.mu_deg) / (q.mu_deg - p.mu_deg)
            if abs(p.alpha_deg + w * (q.alpha_deg - p.alpha_deg) - alpha_deg) < tol_deg:
                return True
    return False


def continue_glides(model, delta_s, mu_range_deg=(-10.0, 15.0), seeds_deg=None):
    """Every glide branch at `delta_s` over the rigging range: seeded by `find_trim`
    at several rigging angles, each new trim continued both ways."""
    system = GlideSystem(model, delta_s)
    lo, hi = (math.radians(m) for m in mu_range_deg)
    seeds = seeds_deg if seeds_deg is not None else np.linspace(mu_range_deg[0], mu_range_deg[1], 6)
    branches = []
    for mu_deg in seeds:
        for trim in find_trim(system.model_at(math.radians(mu_deg)), delta_s):
            if any(_on_branch(b, mu_deg, trim.alpha_deg) for b in branches):
                continue
            y0 = GlideSystem.unknowns(trim.state, math.radians(mu_deg))
            back, back_sp = trace(system, y0, -1, (lo, hi))
            ahead, ahead_sp = trace(system, y0, +1, (lo, hi))
            branch = Branch(delta_s=float(delta_s), points=back[::-1] + ahead[1:])
            branch.special = sorted(back_sp + ahead_sp, key=lambda s: (s.mu_deg, s.alpha_deg))
            branches.append(branch)
    return branches
