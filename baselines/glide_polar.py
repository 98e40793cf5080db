"""The canopy's glide polar from the model's trims: what the symmetric brake can do to the glide.

At rigging 9 deg the pre-stall steady glide runs from 19.3 deg (delta_s 0, 10.95 m/s horizontal,
3.83 m/s sink) to 30.9 deg (delta_s 0.7, 7.4 m/s, 4.4 m/s); beyond about 0.75 only the post-stall
trim is left (52 deg at full brake). Guidance uses the pre-stall branch for glide-slope control
and the full-brake trim for a steep descent.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from parafoil_env.trim import find_trim, make_trim, polish_trim

PRE_STALL_BRAKES = np.round(np.arange(0.0, 0.701, 0.05), 2)


@dataclass(frozen=True)
class GlidePolar:
    """Horizontal airspeed and sink rate (m/s) of the steady glide per brake level."""

    brakes: np.ndarray
    airspeed_h: np.ndarray
    sink: np.ndarray
    full_brake_airspeed_h: float
    full_brake_sink: float
    states: np.ndarray = None      # (brakes + 1, 18): the trims, the full brake's last (a start for a nearby plant's)

    def glide_ratio(self, tailwind):
        """Ground distance per height at each brake level with a tailwind (m/s, negative: headwind)."""
        return (self.airspeed_h + tailwind) / self.sink

    def brake_for_ratio(self, ratio, tailwind):
        """The pre-stall brake whose ground glide ratio is `ratio` (clipped to the branch's range)."""
        r = self.glide_ratio(tailwind)            # decreasing in the brake
        return float(np.interp(-ratio, -r, self.brakes))

    def brake_for_penetration(self, needed_m_s):
        """(brake, horizontal airspeed): full brake if its airspeed reaches `needed_m_s`, else the
        deepest pre-stall brake that does (zero brake when none does)."""
        if self.full_brake_airspeed_h >= needed_m_s:
            return 1.0, self.full_brake_airspeed_h
        ok = np.flatnonzero(self.airspeed_h >= needed_m_s)
        k = ok[-1] if ok.size else 0
        return float(self.brakes[k]), float(self.airspeed_h[k])


_POLARS: dict = {}


def stable_trim(model, delta_s, guess, post_stall):
    """The stable trim at `delta_s`: Newton from `guess` (the same branch of a nearby plant) when it
    converges to a stable trim, else the search over alpha (`find_trim`) on the pre-stall branch, or
    the post-stall one."""
    if guess is not None:
        trim = make_trim(model, polish_trim(model, guess, (delta_s, 0.0)), (delta_s, 0.0))
        if trim.residual < 1e-9 and trim.stable:
            return trim
    stable = [t for t in find_trim(model, delta_s) if t.stable]
    return stable[-1] if post_stall else stable[0]


def glide_polar(model, near=None):
    """The glide polar of `model` (cached by parameter set); `near`: the polar of a nearby plant, whose
    trims start the Newton iterations (a plant bank's candidates: far cheaper than the search)."""
    polar = _POLARS.get(model.params)
    if polar is None:
        brakes = [*PRE_STALL_BRAKES, 1.0]
        trims = [stable_trim(model, float(ds), None if near is None else near.states[k], ds == 1.0)
                 for k, ds in enumerate(brakes)]
        states = np.array([t.state for t in trims])
        h = np.array([math.hypot(x[15], x[16]) for x in states])
        s = states[:, 17]
        polar = _POLARS[model.params] = GlidePolar(PRE_STALL_BRAKES, h[:-1], s[:-1], float(h[-1]), float(s[-1]), states)
    return polar
