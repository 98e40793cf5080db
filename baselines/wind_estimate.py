"""Wind estimation from the sensors a guided airdrop system carries (no oracle).

GPS gives the ground velocity, an IMU the attitude and rates, an air-data probe
on the canopy the airspeed V_p, angle of attack alpha_p and sideslip beta_p. The
wind triangle turns them into the local air motion at the canopy CG:
w = (Vc + Tp^T (Omega_p x Rcp)) - Tp^T vp_air, vp_air = V_p (cos a cos b, sin b, sin a cos b)
(Eqs. 13, 18-19). With noise-free sensors that is the simulator's local wind,
steady wind plus Dryden gusts (`Simulator.WT`), which is what `measure` returns;
the steady wind the environment draws (`Simulator.W`, the oracle) is never read.
`WindEstimator` low-passes the measurement (first order, time constant `tau_s`)
into the steady wind the guidance plans with.
"""

from __future__ import annotations

import math

import numpy as np


def measure(engine):
    """(N, 3) wind-triangle measurement of every row: the local air motion at the canopy."""
    return engine.sim.WT


class WindEstimator:
    """First-order low-pass of the wind-triangle measurement, per row; restarted per episode.
    `gust_sigma(i)` is row i's RMS of the measurement about the estimate (horizontal), the same
    low-pass applied to its square: how turbulent the air is."""

    def __init__(self, n, dt, tau_s=10.0):
        self.alpha = min(1.0, dt / tau_s)
        self.estimate = np.zeros((n, 3))
        self.gust_var = np.zeros(n)
        self.started = np.zeros(n, dtype=bool)

    def gust_sigma(self, i):
        """Row i's gust RMS (m/s)."""
        return math.sqrt(self.gust_var[i])

    def restart(self, i):
        self.started[i] = False

    def update(self, measured):
        """Take one measurement per row (N, 3); a restarted row starts from its first measurement."""
        fresh = ~self.started
        self.estimate[fresh] = measured[fresh]
        self.gust_var[fresh] = 0.0
        deviation = measured - self.estimate
        self.gust_var[~fresh] += self.alpha * (np.sum(deviation[~fresh, :2] ** 2, axis=1) - self.gust_var[~fresh])
        self.estimate[~fresh] += self.alpha * deviation[~fresh]
        self.started[:] = True
        return self.estimate
