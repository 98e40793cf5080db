"""Analytic baselines as policies with Stable-Baselines3's `predict` interface.

Each policy acts through the environments' action space, so that one evaluation
loop serves NDI, PPO and SAC. NDI inverts the model, so the policies read the
physical state, the brakes, the wind and the task's command or target from the
environment they are bound to (the same values the env's `info` carries:
`state`, `brakes`, `wind`, and the task's named variables and metrics through
`engine.task_var` and `engine.metric`) rather than from the scaled observation.
Bind a policy to a scalar env, a native vector env or the SB3 adapter.
"""

from __future__ import annotations

import math

import numpy as np

from baselines.glide_polar import glide_polar
from baselines.ndi import NDIController
from baselines.wind_estimate import measure
from parafoil_env.dynamics import wrap_angle
from parafoil_env.envs.core import glide_trim
from parafoil_env.envs.engine import actions_from_brakes
from parafoil_env.model import DELTA_A_MAX
from parafoil_env.wind import WindEstimator


def _engine(env):
    for candidate in (env, getattr(env, "unwrapped", None), getattr(env, "venv", None)):
        if candidate is not None and hasattr(candidate, "engine"):
            return candidate.engine
    if hasattr(env, "venv"):
        return _engine(env.venv)
    raise TypeError(f"cannot find a parafoil engine in {env!r}")


class EnginePolicy:
    """Common part: one NDI controller per sub-environment, a wind source, actions from
    (delta_s, delta_a). `wind`: "oracle" (the steady wind the environment draws, an ideal
    estimate) or "estimated" (`parafoil_env.wind.WindEstimator` on the sensors' wind triangle).
    `plant`: "nominal" (NDI inverts the nominal model, as a real system would) or "known" (an
    oracle of the model: NDI inverts each episode's own plant, which differs under domain
    randomisation; the precision landing guidance plans with that plant too)."""

    def __init__(self, env, variant="best", wind="oracle", plant="nominal"):
        if wind not in ("oracle", "estimated"):
            raise ValueError(f"wind must be 'oracle' or 'estimated', got {wind!r}")
        if plant not in ("nominal", "known"):
            raise ValueError(f"plant must be 'nominal' or 'known', got {plant!r}")
        self.plant_known = plant == "known"
        self.engine = _engine(env)
        model = self.engine.sim.model
        self.controllers = [NDIController(model, variant, dt=self.engine.dt) for _ in range(self.engine.n)]
        self.wind_source = wind
        self.estimator = WindEstimator(self.engine.n, self.engine.dt)
        self._last_t = np.full(self.engine.n, np.inf)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        """(action, state) like SB3; `observation` only fixes the batch shape."""
        sim = self.engine.sim
        for i in np.flatnonzero(sim.t < self._last_t):    # a new episode in row i
            self.estimator.restart(i)
            if self.plant_known:
                self.controllers[i].model = sim.row_models[i]
            self.start_episode(i)
        self._last_t = sim.t.copy()
        self.estimator.update(measure(self.engine))
        brakes = np.empty((self.engine.n, 2))
        for i, ctl in enumerate(self.controllers):
            ctl.delta_a = sim.B[i, 1]                     # the actuator's real position
            brakes[i] = self.controls(i, ctl)
        actions = actions_from_brakes(brakes)
        single = np.ndim(observation) == 1
        return (actions[0] if single else actions), state

    def wind(self, i):
        """The wind row i plans with (NED, m/s)."""
        return self.engine.sim.W[i] if self.wind_source == "oracle" else self.estimator.estimate[i]

    def inversion_wind(self, i):
        """The wind row i's NDI inversion flies in: with the sensors, the local air motion the air data
        measure, gusts included (the low-passed estimate leaves the gusts' sideslip out of the yaw
        drift: docs/GUIDANCE.md); the oracle's steady wind otherwise."""
        return measure(self.engine)[i] if self.wind_source == "estimated" else self.engine.sim.W[i]

    def start_episode(self, i):
        """Reset per-episode guidance state of row i (default: none)."""

    def controls(self, i, ctl):
        raise NotImplementedError


class NDIHeadingPolicy(EnginePolicy):
    """The paper's NDI heading law (Sec. VI) on `Parafoil9DOF-Heading-v0`.

    `variant`: a key of `baselines.ndi.VARIANTS` ("paper" assumes an ideal
    actuator; the environments saturate and rate-limit it anyway)."""

    def controls(self, i, ctl):
        e = self.engine
        return 0.0, ctl.command(e.sim.X[i], psi_cmd=e.task_var("command_rad")[i], wind=self.inversion_wind(i))


def pumped_delta_s(state):
    """The symmetric brake of a pumped turn: full while the canopy pitches up (q_p > 0), none otherwise, in
    phase with its pitch oscillation; with full asymmetric brake the canopy then turns faster than its steady
    maximum turn rate (benchmarks/heading_floor.py, docs/TRAINING.md). `state` (18,) or (n, 18)."""
    return (np.asarray(state)[..., 13] > 0.0).astype(float)


class PumpedTurnNDIPolicy(NDIHeadingPolicy):
    """NDI heading with pumped turns: farther than `switch_deg` from the command, full asymmetric brake
    toward it with the symmetric brake pumped (`pumped_delta_s`); within it the NDI law with no symmetric
    brake. The inversion uses the symmetric brake's actual position (rate limited, it is still releasing
    for a second after the switch). `switch_deg` 30 was chosen on the validation scenarios (20, 25, 30, 35,
    45 deg tried)."""

    def __init__(self, env, variant="best", wind="estimated", plant="nominal", switch_deg=30.0):
        super().__init__(env, variant, wind, plant)
        self.switch = math.radians(switch_deg)

    def controls(self, i, ctl):
        e = self.engine
        x, command = e.sim.X[i], e.task_var("command_rad")[i]
        error = wrap_angle(command - x[8])
        if abs(error) > self.switch:
            return float(pumped_delta_s(x)), math.copysign(DELTA_A_MAX, error)
        ctl.delta_s = e.sim.B[i, 0]
        return 0.0, ctl.command(x, psi_cmd=command, wind=self.inversion_wind(i))


class YawRateInnerLoop(EnginePolicy):
    """NDI's inner loop alone (Eqs. 22-24) for an outer controller that commands the symmetric brake
    and a yaw rate: set `commands[i] = (delta_s, r_cmd)` (r_cmd in rad/s, capped by the variant's
    yaw-rate limit), then `predict` gives the actions. The inversion uses the symmetric brake's
    actual position (the actuator is rate limited), as it does the asymmetric one's."""

    def __init__(self, env, variant="best", wind="estimated"):
        super().__init__(env, variant, wind)
        self.commands = np.zeros((self.engine.n, 2))

    def controls(self, i, ctl):
        sim = self.engine.sim
        delta_s, r_cmd = self.commands[i]
        ctl.delta_s = sim.B[i, 0]
        return delta_s, ctl.command(sim.X[i], r_cmd=r_cmd, wind=self.inversion_wind(i))


def orbit_heading(x, centre, radius, gain):
    """Vector-field circle following (clockwise, right turns): the direction that points at
    the centre from far away and along the circle on it (a heading, or a ground course)."""
    dn, de = x[0] - centre[0], x[1] - centre[1]
    bearing = math.atan2(de, dn)
    return bearing + 0.5 * math.pi + math.atan(gain * (math.hypot(dn, de) - radius))


def downwind_direction(x, target, wind, calm_m_s):
    """Unit vector from the target toward the energy-management point: downwind, or, in air
    calmer than `calm_m_s`, back along the line of approach (toward the canopy)."""
    speed = math.hypot(wind[0], wind[1])
    if speed > calm_m_s:
        return wind[0] / speed, wind[1] / speed
    away = max(math.hypot(x[0] - target[0], x[1] - target[1]), 1e-6)
    return (x[0] - target[0]) / away, (x[1] - target[1]) / away


def heading_for_course(course, wind, airspeed_h):
    """The heading that makes good the ground `course` in `wind` at horizontal airspeed
    `airspeed_h` (crab angle; the crosswind capped at 95 % of the airspeed)."""
    cross = -math.sin(course) * wind[0] + math.cos(course) * wind[1]
    return course - math.asin(min(max(cross / airspeed_h, -0.95), 0.95))


class OrbitPolicy(EnginePolicy):
    """Height-loss turn on `Parafoil9DOF-HeightLoss-v0`: orbit the zone centre at `radius_m`
    with the NDI heading loop and the symmetric brake as the second lever (the full-brake
    stalled turn descends fastest).

    `wind="oracle"` flies the circle by heading with the wind the environment applies (the
    reference of the first benchmark). `wind="estimated"` uses the estimated wind: where the
    full-brake canopy (4.9 m/s of horizontal airspeed) penetrates it with `penetration_margin`
    (m/s) to spare, it flies the circle as a ground course, crab-corrected; in stronger wind it
    holds station over the centre instead, heading into the air velocity that gives a ground
    velocity toward the centre (`station_gain` 1/s, at most `station_speed` m/s), at the
    deepest pre-stall brake whose airspeed still makes it good."""

    def __init__(self, env, variant="best", wind="oracle", radius_m=30.0, gain=0.05, delta_s=1.0,
                 penetration_margin=1.0, station_gain=0.05, station_speed=2.0, plant="nominal"):
        super().__init__(env, variant, wind, plant)
        self.radius_m, self.gain, self.delta_s = radius_m, gain, delta_s
        self.penetration_margin = penetration_margin
        self.station_gain, self.station_speed = station_gain, station_speed
        self.polar = glide_polar(self.engine.sim.model)
        for ctl in self.controllers:
            ctl.delta_s = delta_s

    def controls(self, i, ctl):
        x, wind, centre = self.engine.sim.X[i], self.wind(i), self.engine.target(i)
        if self.wind_source == "oracle":
            psi = orbit_heading(x, centre, self.radius_m, self.gain)
            return self.delta_s, ctl.command(x, psi_cmd=psi, wind=self.inversion_wind(i))
        if math.hypot(wind[0], wind[1]) + self.penetration_margin <= self.polar.full_brake_airspeed_h:
            course = orbit_heading(x, centre, self.radius_m, self.gain)
            brake, airspeed_h = self.delta_s, self.polar.full_brake_airspeed_h
            psi = heading_for_course(course, wind, airspeed_h)
        else:                                   # station keeping
            dn, de = centre[0] - x[0], centre[1] - x[1]
            scale = self.station_gain * min(1.0, self.station_speed / max(self.station_gain * math.hypot(dn, de), 1e-9))
            air_n, air_e = scale * dn - wind[0], scale * de - wind[1]
            brake, _ = self.polar.brake_for_penetration(math.hypot(air_n, air_e))
            psi = math.atan2(air_e, air_n)
        ctl.delta_s = brake
        return brake, ctl.command(x, psi_cmd=psi, wind=self.inversion_wind(i))


class LandingPolicy(EnginePolicy):
    """Landing-zone approach on `Parafoil9DOF-LandingZone-v0`: a T-approach in the
    manner of Jann (T. Jann, "Advanced Features for Autonomous Parafoil Guidance,
    Navigation and Control", AIAA 2005-1642): home on an energy-management point
    downwind of the target, orbit it while there is excess height, turn onto a
    final leg into the wind when the height left matches the glide to the target,
    and flare with full symmetric brake at `flare_height_m` of payload height.

    Wind-aware: it reads the steady wind the environment applies (an ideal wind
    estimate). Glide performance from the zero-brake trim of the engine's model
    (horizontal air speed and sink rate); a turn onto the target at `turn_rate`
    (rad/s) costs height at `turn_sink` (m/s): the full-brake steady turn, 15.2 deg/s
    and 5.67 m/s (docs/BIFURCATION.md), rounded down and up for margin.
    """

    HOMING, LOITER, FINAL = range(3)

    def __init__(self, env, variant="best", final_leg_m=150.0, loiter_radius_m=45.0, margin_m=5.0,
                 flare_height_m=5.0, turn_rate=0.26, turn_sink=5.7):
        super().__init__(env, variant)
        self.final_leg_m, self.loiter_radius_m, self.margin_m = final_leg_m, loiter_radius_m, margin_m
        glide = glide_trim(self.engine.sim.model)
        self.airspeed_h, self.sink = math.hypot(glide[15], glide[16]), glide[17]
        self.flare_height_m = flare_height_m
        self.turn_rate, self.turn_sink = turn_rate, turn_sink
        self.phase = [self.HOMING] * self.engine.n

    def start_episode(self, i):
        self.phase[i] = self.HOMING

    def _height_needed(self, x, wind, target):
        dn, de = target[0] - x[0], target[1] - x[1]
        dist = math.hypot(dn, de)
        if dist < 1e-6:
            return 0.0
        ground = self.airspeed_h + (wind[0] * dn + wind[1] * de) / dist
        return dist * self.sink / max(ground, 1.0)

    def controls(self, i, ctl):
        sim = self.engine.sim
        x, wind = sim.X[i], sim.W[i]
        target = self.engine.target(i)
        down = downwind_direction(x, target, wind, calm_m_s=0.3)
        emp = (target[0] + self.final_leg_m * down[0], target[1] + self.final_leg_m * down[1])
        height = -x[2]
        # glide to the target plus the height the turn onto it costs
        turn = abs(math.remainder(math.atan2(target[1] - x[1], target[0] - x[0]) - x[8], 2 * math.pi))
        needed = self._height_needed(x, wind, target) + turn / self.turn_rate * self.turn_sink + self.margin_m
        if self.phase[i] != self.FINAL and height <= needed:
            self.phase[i] = self.FINAL
        elif self.phase[i] == self.HOMING and math.hypot(x[0] - emp[0], x[1] - emp[1]) < self.loiter_radius_m:
            self.phase[i] = self.LOITER
        if self.phase[i] == self.FINAL:
            psi = math.atan2(target[1] - x[1], target[0] - x[0])
        elif self.phase[i] == self.LOITER:
            psi = orbit_heading(x, emp, self.loiter_radius_m, 0.05)
        else:
            psi = math.atan2(emp[1] - x[1], emp[0] - x[0])
        payload_height = self.engine.metric("payload_height_m")[i]
        delta_s = 1.0 if payload_height <= self.flare_height_m else 0.0
        ctl.delta_s = delta_s
        return delta_s, ctl.command(x, psi_cmd=psi, wind=self.inversion_wind(i))
