"""Model-predictive touchdown: where the canopy lands if it holds a symmetric brake from now on.

The precision final (baselines.landing) chooses its brake by shooting: from the current state it
flies the nominal 9-DOF model (Eqs. 1-4, RK4 at DT, the actuator's rate limit) with each
candidate brake held, in the estimated steady wind, the flare at the flare height included,
down to a payload height of zero. This accounts for what a steady glide polar cannot: the pitch
response to a brake change (releasing the brake first costs height) and the flare's own travel.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from parafoil_env import dynamics as dyn
from parafoil_env.envs.core import brake_toward
from parafoil_env.envs.tasks.base import payload_height_and_velocity
from parafoil_env.model import DT


@njit(cache=True, error_model="numpy")
def fly_to_ground(x0, b0, brakes, wind, speed_up_height, flare_heights, flare_brake, rates, p, knots, coef, levels,
                  max_steps, out):
    """For each candidate c: hold brakes[c] (asymmetric brake to zero) from state x0 (18,) with
    brakes b0 (2,) until the payload's height reaches zero, the brake released at `speed_up_height` and
    switched to `flare_brake` at flare_heights[c]. out (K, 4) receives the touchdown's joint north,
    east (m), the time taken (s) and the payload's vertical speed (m/s, down); NaN where the ground is
    not reached in `max_steps` steps or the state diverges."""
    k = np.empty((4, 18))
    xs = np.empty(18)
    nxt = np.empty(18)
    u = np.empty((3, 2))
    x = np.empty(18)
    for c in range(brakes.shape[0]):
        x[:] = x0
        bs, ba = b0[0], b0[1]
        out[c, 0] = out[c, 1] = out[c, 2] = out[c, 3] = math.nan
        for step in range(max_steps):
            height, v = payload_height_and_velocity(x, p)
            if not math.isfinite(height):
                break
            if height <= 0.0:
                out[c, 0], out[c, 1], out[c, 2], out[c, 3] = x[0], x[1], step * DT, v[2]
                break
            target = flare_brake if height <= flare_heights[c] else 0.0 if height <= speed_up_height else brakes[c]
            bs = brake_toward(bs, target, rates[0])
            ba = brake_toward(ba, 0.0, rates[1])
            for s in range(3):
                u[s, 0], u[s, 1] = bs, ba
            dyn.rk4_one(x, u, wind, DT, p, knots, coef, levels, k, xs, nxt)
            x[:] = nxt


class TouchdownPredictor:
    """Touchdowns for a `ParafoilModel` (the guidance's own, nominal one) and an actuator with `rates`
    (per second, as `Simulator.rates`): of candidate brakes, and of candidate flare heights; zero
    brake below `speed_up_m` of payload height, `flare_brake` below `flare_height_m` (None: no
    flare)."""

    def __init__(self, model, rates, brakes, flare_height_m, flare_brake, speed_up_m=0.0, horizon_s=120.0):
        self.model, self.rates = model, np.asarray(rates, dtype=float)
        self.brakes = np.asarray(brakes, dtype=float)
        self.flare_height_m = -1.0 if flare_height_m is None else float(flare_height_m)
        self.flare_brake = float(flare_brake)
        self.speed_up_m = float(speed_up_m)
        self.max_steps = int(round(horizon_s / DT))

    def _fly(self, x, b, wind, brakes, flare_heights):
        out = np.empty((brakes.size, 4))
        fly_to_ground(np.asarray(x, dtype=float), np.asarray(b, dtype=float), brakes, np.asarray(wind, dtype=float),
                      self.speed_up_m, flare_heights, self.flare_brake, self.rates, self.model.packed,
                      *self.model.tables, self.max_steps, out)
        return out

    def __call__(self, x, b, wind):
        """(K, 4): touchdown north, east, time and vertical speed per candidate brake, from state x with
        brakes b in the steady wind (north, east, down) m/s, the flare at `flare_height_m`."""
        return self._fly(x, b, wind, self.brakes, np.full(self.brakes.size, self.flare_height_m))

    def flare_timing(self, x, b, wind, flare_heights):
        """(K, 4) as `__call__`, per candidate flare height (m of payload height), the brake released
        (call it within the speed-up)."""
        heights = np.asarray(flare_heights, dtype=float)
        return self._fly(x, b, wind, np.zeros(heights.size), heights)
