"""Which plant is flying: the guidance's own identification of the payload and canopy from its glide.

Under model mismatch (payload mass, rigging angle, lift and drag other than the nominal) the precision
landing guidance plans with the wrong glide polar and touchdown predictor, and that is where model
knowledge pays (docs/TRAINING.md, the reference's room). A multiple-model estimate takes part of it back
with the sensors alone: a bank of candidate plants spread over the ranges the designer allows (a Halton
sample, the nominal plant first), each with its glide polar (`baselines.glide_polar`: the trims of
Eqs. 1-4); in steady straight flight the air-relative horizontal speed and sink rate (GPS velocity less
the wind estimate) at the brake held are compared with each candidate's polar at that brake, the
squared errors summed per episode, and the guidance plans with the candidate of least sum.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.stats import qmc

from baselines.glide_polar import glide_polar

RANGE_KEYS = ("payload_mass", "rigging_deg", "lift_scale", "drag_scale")


class PlantBank:
    """`size` candidate models of `model`'s family: the nominal one and a Halton sample (`seed`) of
    `ranges` ({name: (low, high)}, names of RANGE_KEYS; rigging in degrees), with their glide polars."""

    def __init__(self, model, ranges, size=64, seed=0):
        unknown = set(ranges) - set(RANGE_KEYS)
        if unknown:
            raise ValueError(f"unknown plant ranges {sorted(unknown)}; choose from {RANGE_KEYS}")
        if not (isinstance(size, int) and size >= 2):
            raise ValueError(f"a plant bank needs at least 2 candidates, got {size!r}")
        names = list(ranges)
        lo, hi = (np.array([float(ranges[k][j]) for k in names]) for j in (0, 1))
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(lo <= hi)):
            raise ValueError(f"plant ranges need finite (low, high) with low <= high, got {ranges!r}")
        draws = qmc.scale(qmc.Halton(len(names), seed=seed).random(size - 1), lo, hi) if names else []
        self.models = [model] + [self._candidate(model, dict(zip(names, d, strict=True))) for d in draws]
        nominal = glide_polar(model)
        self.polars = [nominal] + [glide_polar(m, near=nominal) for m in self.models[1:]]
        brakes = self.polars[0].brakes
        self.brakes = brakes
        self.airspeed_h = np.array([p.airspeed_h for p in self.polars])      # (K, brakes)
        self.sink = np.array([p.sink for p in self.polars])

    @staticmethod
    def _candidate(model, draw):
        rig = draw.pop("rigging_deg", None)
        return model.with_params(**draw, **({} if rig is None else {"rigging_rad": math.radians(rig)}))

    def squared_errors(self, brake, airspeed_h, sink):
        """(K,) squared distance (m/s)^2 of the measured (horizontal airspeed, sink) at a pre-stall
        `brake` from each candidate's polar there."""
        k = np.interp(brake, self.brakes, np.arange(self.brakes.size))
        j = min(int(k), self.brakes.size - 2)
        f = k - j
        h = self.airspeed_h[:, j] * (1.0 - f) + self.airspeed_h[:, j + 1] * f
        s = self.sink[:, j] * (1.0 - f) + self.sink[:, j + 1] * f
        return (h - airspeed_h) ** 2 + (s - sink) ** 2


class PlantIdentifier:
    """Per row, the bank's candidate that has fitted the glide best this episode (the nominal one until
    a measurement comes). The glide answers a brake change with a lag, so the polar is read at the
    brake low-passed with `settle_s`; a measurement counts in quasi-steady flight: the brake within
    `steady_brake` of that low-pass (it moves slowly or not at all), the yaw rate below
    `straight_rad_s` (straight flight), a sink rate above 0.5 m/s."""

    def __init__(self, bank, n, dt, settle_s=2.0, steady_brake=0.03, straight_rad_s=0.05):
        self.bank = bank
        self.gain = min(1.0, dt / settle_s)
        self.steady_brake, self.straight = steady_brake, straight_rad_s
        self.score = np.zeros((n, len(bank.models)))
        self.brake_lp = np.full(n, math.nan)
        self.measured = np.zeros(n, dtype=int)

    def restart(self, i):
        self.score[i] = 0.0
        self.brake_lp[i] = math.nan
        self.measured[i] = 0

    def update(self, i, x, brake, wind):
        """Row i's state x (Eqs. 1-4 order: the joint's ground velocity in x[15:18], the canopy's yaw
        rate in x[14]), its symmetric brake and the wind estimate (NED, m/s); returns the index of the
        best candidate."""
        if math.isnan(self.brake_lp[i]):
            self.brake_lp[i] = brake
        self.brake_lp[i] += self.gain * (brake - self.brake_lp[i])
        air = x[15:18] - wind
        if (abs(brake - self.brake_lp[i]) < self.steady_brake and abs(x[14]) < self.straight and air[2] > 0.5
                and self.brake_lp[i] <= self.bank.brakes[-1]):
            self.score[i] += self.bank.squared_errors(self.brake_lp[i], math.hypot(air[0], air[1]), air[2])
            self.measured[i] += 1
        return self.best(i)

    def best(self, i):
        return int(np.argmin(self.score[i])) if self.measured[i] else 0
