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

from parafoil_env.trim import find_trim

PRE_STALL_BRAKES = np.round(np.arange(0.0, 0.701, 0.05), 2)


@dataclass(frozen=True)
class GlidePolar:
    """Horizontal airspeed and sink rate (m/s) of the steady glide per brake level."""

    brakes: np.ndarray
    airspeed_h: np.ndarray
    sink: np.ndarray
    full_brake_airspeed_h: float
    full_brake_sink: float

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


def glide_polar(model):
    """The glide polar of `model` (cached by parameter set)."""
    polar = _POLARS.get(model.params)
    if polar is None:
        rows = []
        for ds in PRE_STALL_BRAKES:
            trim = next(t for t in find_trim(model, float(ds)) if t.stable)      # the pre-stall branch
            rows.append((math.hypot(trim.state[15], trim.state[16]), trim.state[17]))
        full = [t for t in find_trim(model, 1.0) if t.stable][-1]                 # post-stall
        h, s = np.array(rows).T
        polar = _POLARS[model.params] = GlidePolar(PRE_STALL_BRAKES, h, s, math.hypot(full.state[15], full.state[16]),
                                                   float(full.state[17]))
    return polar
