"""Which plant is flying: the guidance's own identification of the payload and canopy from its glide.

Under model mismatch (payload mass, rigging angle, lift and drag other than the nominal) the precision
landing guidance plans with the wrong glide polar and touchdown predictor, and that is where model
knowledge pays (docs/TRAINING.md, the reference's room). A multiple-model estimate takes part of it back
with the sensors alone: a bank of candidate plants spread over the ranges the designer allows (a Halton
sample, the nominal plant first), each with its glide polar (`baselines.glide_polar`: the trims of
Eqs. 1-4); in steady straight flight the air-relative horizontal speed and sink rate (GPS velocity less
the wind estimate) at the brake held are compared with each candidate's polar at that brake, and the
guidance plans with the most probable candidate: the squared errors summed per episode, weighed against a
prior centred on the nominal plant (`PlantIdentifier`).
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
        # each candidate's distance from the nominal plant, per range in units of its half-width
        nominal = np.array([self._value(model, k) for k in names])
        half = np.where(hi > lo, 0.5 * (hi - lo), 1.0)
        self.prior_distance2 = np.array([0.0] + [float(np.sum(((d - nominal) / half) ** 2)) for d in draws])
        first = glide_polar(model)
        self.polars = [first] + [glide_polar(m, near=first) for m in self.models[1:]]
        self.brakes = first.brakes
        self.airspeed_h = np.array([p.airspeed_h for p in self.polars])      # (K, brakes)
        self.sink = np.array([p.sink for p in self.polars])

    @staticmethod
    def _value(model, name):
        return math.degrees(model.params.rigging_rad) if name == "rigging_deg" else getattr(model.params, name)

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
    """Per row, the bank's most probable candidate this episode: a measurement counts in a steady
    straight glide, the symmetric brake held still and the yaw rate below `straight_rad_s` for
    `settle_s` (the pitch response to a brake change and a turn's roll-out have passed; a glide whose
    brake keeps moving, as on the final, lags its polar by up to 1 m/s), with a sink rate above
    0.5 m/s. Candidate k's score is its negative log posterior: the squared errors over
    2 noise^2 for every `correlation_s` of measurement (the errors of a glide are correlated over
    seconds: swing, gusts), plus a Gaussian prior centred on the nominal plant, one half-width of each
    range its standard deviation; the nominal plant until a measurement comes, and wherever the
    glide cannot tell the candidates apart. Only in calm air (gust RMS at most `calm_m_s`): gusts
    steepen the glide (the guidance's own turbulence margin counts that loss) by as much as the plants
    of the bank differ, and a candidate with more drag or less lift would be taken to explain it."""

    def __init__(self, bank, n, dt, settle_s=12.0, straight_rad_s=0.05, calm_m_s=0.25, noise_m_s=0.25,
                 correlation_s=5.0):
        self.bank, self.dt = bank, dt
        self.settle_s, self.straight, self.calm = settle_s, straight_rad_s, calm_m_s
        self.weight = dt / correlation_s / (2.0 * noise_m_s ** 2)
        self.misfit = np.zeros((n, len(bank.models)))
        self.steady_s = np.zeros(n)
        self.last_brake = np.full(n, math.nan)
        self.measured = np.zeros(n, dtype=int)

    def restart(self, i):
        self.misfit[i] = 0.0
        self.steady_s[i] = 0.0
        self.last_brake[i] = math.nan
        self.measured[i] = 0

    def update(self, i, x, brake, wind, gust_sigma=0.0):
        """Row i's state x (Eqs. 1-4 order: the joint's ground velocity in x[15:18], the canopy's yaw
        rate in x[14]), its symmetric brake, the wind estimate (NED, m/s) and the gust RMS about it (m/s);
        returns the index of the best candidate."""
        steady = brake == self.last_brake[i] and abs(x[14]) < self.straight
        self.steady_s[i] = self.steady_s[i] + self.dt if steady else 0.0
        self.last_brake[i] = brake
        air = x[15:18] - wind
        if (self.steady_s[i] >= self.settle_s and gust_sigma <= self.calm and air[2] > 0.5
                and brake <= self.bank.brakes[-1]):
            self.misfit[i] += self.weight * self.bank.squared_errors(brake, math.hypot(air[0], air[1]), air[2])
            self.measured[i] += 1
        return self.best(i)

    def best(self, i):
        return int(np.argmin(self.misfit[i] + 0.5 * self.bank.prior_distance2))
