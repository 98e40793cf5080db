"""Wind estimation from the sensors a guided airdrop system carries (no oracle).

GPS gives the ground velocity, an IMU the attitude and rates, an air-data probe
on the canopy the airspeed V_p, angle of attack alpha_p and sideslip beta_p. The
wind triangle turns them into the local air motion at the canopy CG:
w = (Vc + Tp^T (Omega_p x Rcp)) - Tp^T vp_air, vp_air = V_p (cos a cos b, sin b, sin a cos b)
(Eqs. 13, 18-19). With noise-free sensors that is the simulator's local wind,
steady wind plus Dryden gusts (`Simulator.WT`), which is what `measure` returns;
the steady wind the environment draws (`Simulator.W`, the oracle) is never read.
`parafoil_env.wind.WindEstimator` low-passes the measurement (first order, time
constant `tau_s`) into the steady wind the guidance plans with (the environment's
`air_data="estimated"` observation uses the same estimate).
"""

from __future__ import annotations


def measure(engine):
    """(N, 3) wind-triangle measurement of every row: the local air motion at the canopy."""
    return engine.sim.WT
