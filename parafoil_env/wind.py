"""Wind: steady wind plus Dryden turbulence (MIL-F-8785C / MIL-HDBK-1797 low-altitude forms).

Turbulence is a separate, seeded component: the caller draws the unit normal
samples (from its own `np_random`) and `dryden_step` filters them, so every
random number of an episode comes from the environment's generator.

Low-altitude model (h in feet, clamped to [10, 1000] ft; above 1000 ft the
1000 ft values are held): L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2,
sigma_w = 0.1 W20, sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4.
Spectra: u first order, H_u = sigma_u sqrt(2 L_u / (pi V)) / (1 + L_u s / V);
v and w second order, H = sigma sqrt(L / (pi V)) (1 + sqrt(3) L s / V) / (1 + L s / V)^2.
The filters are stepped by forward Euler at the 50 Hz frame (their time
constants L / V are 1 s or more), driven by white noise of unit one-sided
spectral density (samples sqrt(pi / dt) n, n ~ N(0, 1)). The components are
along the canopy's heading (u), to its right (v) and down (w).
"""

import math

import numpy as np
from numba import njit

FT = 0.3048
N_TURB = 5      # filter states: u; v (2); w (2)


@njit(cache=True, error_model="numpy")
def dryden_scales(height_m, w20):
    """(sigma_u, sigma_w, L_u, L_w) in SI units at height `height_m`."""
    h = min(max(height_m / FT, 10.0), 1000.0)
    k = 0.177 + 0.000823 * h
    sigma_w = 0.1 * w20
    return sigma_w / k**0.4, sigma_w, h / k**1.2 * FT, h * FT


@njit(cache=True, error_model="numpy")
def _second_order(s, i, sigma, scale, speed, eta, dt):
    """v or w filter: x1' = (-x1 + eta) / tau, x2' = (x1 - x2) / tau,
    y = G ((1 - sqrt 3) x2 + sqrt 3 x1), G = sigma sqrt(tau / pi), tau = L / V."""
    tau = scale / speed
    x1, x2 = s[i], s[i + 1]
    s[i] = x1 + dt / tau * (eta - x1)
    s[i + 1] = x2 + dt / tau * (x1 - x2)
    r3 = math.sqrt(3.0)
    return sigma * math.sqrt(tau / math.pi) * ((1.0 - r3) * s[i + 1] + r3 * s[i])


@njit(cache=True, error_model="numpy")
def dryden_step(s, noise, airspeed, height_m, w20, dt):
    """Advance the filter state s (5,) by dt with unit normals `noise` (3,); return
    the turbulence velocity (u, v, w) along heading, right and down."""
    if w20 <= 0.0:
        return 0.0, 0.0, 0.0
    sigma_u, sigma_w, l_u, l_w = dryden_scales(height_m, w20)
    speed = max(airspeed, 1.0)
    eta = math.sqrt(math.pi / dt)
    tau = l_u / speed                     # u: tau x' = -x + sigma sqrt(2 tau / pi) eta
    s[0] += dt / tau * (sigma_u * math.sqrt(2.0 * tau / math.pi) * eta * noise[0] - s[0])
    return (s[0], _second_order(s, 1, sigma_u, l_u, speed, eta * noise[1], dt),
            _second_order(s, 3, sigma_w, l_w, speed, eta * noise[2], dt))


class WindEstimator:
    """First-order low-pass (time constant `tau_s`, one step per `dt`) of a wind measurement per row
    (the wind triangle's local air motion): the steady wind a guided system estimates from its sensors.
    Restarted per episode, a row starts from its first measurement. `gust_sigma(i)` is row i's RMS of
    the measurement about the estimate (horizontal), the same low-pass applied to its square: how
    turbulent the air is."""

    def __init__(self, n, dt, tau_s=10.0):
        self.tau_s = tau_s
        self.set_dt(dt)
        self.estimate = np.zeros((n, 3))
        self.gust_var = np.zeros(n)
        self.started = np.zeros(n, dtype=bool)

    def set_dt(self, dt):
        """Seconds between measurements."""
        self.alpha = min(1.0, dt / self.tau_s)

    def gust_sigma(self, i):
        """Row i's gust RMS (m/s)."""
        return math.sqrt(self.gust_var[i])

    def restart(self, i):
        self.started[i] = False

    def update(self, measured, rows=None):
        """Take one measurement per row (N, 3), in the rows of the mask `rows` (default all); a
        restarted row starts from its first measurement."""
        taking = np.ones(len(self.started), dtype=bool) if rows is None else np.asarray(rows, dtype=bool)
        fresh, going = taking & ~self.started, taking & self.started
        self.estimate[fresh] = measured[fresh]
        self.gust_var[fresh] = 0.0
        deviation = measured[going] - self.estimate[going]
        self.gust_var[going] += self.alpha * (np.sum(deviation[:, :2] ** 2, axis=1) - self.gust_var[going])
        self.estimate[going] += self.alpha * deviation
        self.started[taking] = True
        return self.estimate
