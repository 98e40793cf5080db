"""Longitudinal tables CL, CD, Cm_c/4 (alpha_p, delta_s) of Fig. 2.

As the reference set prescribes: PCHIP (monotone piecewise-cubic Hermite) in
alpha for each brake level, linear in delta_s between levels, alpha clamped to
the knot range. scipy builds the cubic coefficients once; the compiled
`lookup` evaluates them inside the dynamics.
"""

import math

import numpy as np
from numba import njit
from scipy.interpolate import PchipInterpolator


def build(params):
    """(knots_rad (K,), coef (3, L, 4, K-1), levels (L,)) for `lookup`.

    coef[q, l, :, i] are scipy's PPoly coefficients of quantity q (CL, CD, Cm)
    at brake level l on segment i, highest power first, in radians.
    """
    knots = np.radians(np.asarray(params.table_alpha_deg, dtype=float))
    levels = np.asarray(params.table_delta_s, dtype=float)
    tables = (params.CL_table, params.CD_table, params.Cm_table)
    coef = np.empty((3, levels.size, 4, knots.size - 1))
    for q, table in enumerate(tables):
        for lev, row in enumerate(table):
            coef[q, lev] = PchipInterpolator(knots, np.asarray(row, dtype=float)).c
    return knots, np.ascontiguousarray(coef), levels


@njit(cache=True, error_model="numpy", inline="always")
def lookup(alpha, ds, knots, coef, levels):
    """(CL, CD, Cm_c/4) at alpha_p (rad) and delta_s in [0, 1]."""
    a = min(max(alpha, knots[0]), knots[-1])
    i = min(max(np.searchsorted(knots, a, side="right") - 1, 0), knots.shape[0] - 2)
    dx = a - knots[i]
    j = min(max(np.searchsorted(levels, ds, side="right") - 1, 0), levels.shape[0] - 2)
    wt = (ds - levels[j]) / (levels[j + 1] - levels[j])
    cl = 0.0
    cd = 0.0
    cm = 0.0
    for lev, weight in ((j, 1.0 - wt), (j + 1, wt)):
        cl += weight * (((coef[0, lev, 0, i] * dx + coef[0, lev, 1, i]) * dx
                         + coef[0, lev, 2, i]) * dx + coef[0, lev, 3, i])
        cd += weight * (((coef[1, lev, 0, i] * dx + coef[1, lev, 1, i]) * dx
                         + coef[1, lev, 2, i]) * dx + coef[1, lev, 3, i])
        cm += weight * (((coef[2, lev, 0, i] * dx + coef[2, lev, 1, i]) * dx
                         + coef[2, lev, 2, i]) * dx + coef[2, lev, 3, i])
    return cl, cd, cm


def lookup_deg(params, alpha_deg, delta_s):
    """Vectorised table values at alpha_p in degrees (for plots and tests)."""
    knots, coef, levels = build(params)
    alpha = np.atleast_1d(np.asarray(alpha_deg, dtype=float))
    out = np.array([lookup(math.radians(a), float(delta_s), knots, coef, levels) for a in alpha])
    return out[:, 0], out[:, 1], out[:, 2]
