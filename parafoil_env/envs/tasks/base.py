"""What every task shares: the common observations, divergence checks, end codes, the Task base.

A task module declares one `Schema` (its columns), a compiled
`evaluate(X, B, W, P, TASK, T, OBS, TERMS, METRICS, CODE, SUCCESS)` (W: per row the wind
the observed air data are relative to, the engine's `air_data`) that, row by
row, writes the observation, the unweighted reward terms, the metrics, an end
code and success, and a `Task` subclass with its starts and options.
"""

from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces
from numba import njit

from parafoil_env import dynamics as dyn
from parafoil_env.envs.schema import OBS_BOUND, Column, Obs, Schema
from parafoil_env.model import DELTA_A_MAX

# episode-end codes
RUNNING, TOUCHDOWN, LEFT_REGION, TARGET_HEIGHT, NONFINITE, ATTITUDE, SPEED = range(7)
END_REASONS = {TOUCHDOWN: "touchdown", LEFT_REGION: "left the task region",
               TARGET_HEIGHT: "reached the target height",
               NONFINITE: "diverged: non-finite state",
               ATTITUDE: "diverged: pitch beyond 80 deg (Euler-angle singularity)",
               SPEED: "diverged: airspeed above 60 m/s or a rate above 10 rad/s"}
MAX_PITCH = math.radians(80.0)
MAX_AIRSPEED = 60.0
MAX_RATE = 10.0

COMMON_OBS = (
    Obs("phi_p", "phi_p", "canopy roll, rad", 0.5 * math.pi, scale_text="(pi/2)"),
    Obs("theta_p", "theta_p", "canopy pitch, rad", 0.5 * math.pi, scale_text="(pi/2)"),
    Obs("p_p", "p_p", "canopy roll rate, rad/s", 2.0),
    Obs("q_p", "q_p", "canopy pitch rate, rad/s", 2.0),
    Obs("r_p", "r_p", "canopy yaw rate, rad/s"),
    Obs("alpha_p", "alpha_p", "canopy angle of attack (Eq. 18), rad", 0.25 * math.pi, scale_text="(pi/4)"),
    Obs("beta_p", "beta_p", "canopy sideslip (Eq. 19), rad", math.pi / 12.0, scale_text="(pi/12)"),
    Obs("airspeed", "V_p", "canopy airspeed (to the air `air_data` names), m/s", 10.0, 10.0),
    Obs("sink_rate", "w_c", "sink rate of the joint, m/s", 10.0),
    Obs("swing_roll", "(phi_b - phi_p)", "payload swing in roll, rad", 0.25 * math.pi, scale_text="(pi/4)"),
    Obs("swing_pitch", "(theta_b - theta_p)", "payload swing in pitch, rad", 0.25 * math.pi, scale_text="(pi/4)"),
    Obs("delta_s", "delta_s", "symmetric brake position", 0.5, 0.5),
    Obs("delta_a", "delta_a", "asymmetric brake position", DELTA_A_MAX),
)
N_COMMON = len(COMMON_OBS)
# the target or zone centre of the tasks that have one (`Engine.target` reads these names)
TARGET_VARS = (Column("target_north_m", "target (zone centre), north, m"),
               Column("target_east_m", "target (zone centre), east, m"))
REGION_VAR = Column("region_radius_m", "distance from the target (zone centre) that ends the episode, m")
DISTANCE_METRIC = Column("distance_m", "horizontal distance of the joint from the target (zone centre), m")


def task_schema(task_vars, metrics, terms, obs):
    """A task's Schema: its own observation rows follow COMMON_OBS."""
    return Schema(task_vars, metrics, terms, COMMON_OBS + tuple(obs))


_C_SCALE = np.array([o.scale for o in COMMON_OBS])
_C_OFFSET = np.array([o.offset for o in COMMON_OBS])


@njit(cache=True, error_model="numpy")
def clip(v):
    return min(max(v, -OBS_BOUND), OBS_BOUND)


@njit(cache=True, error_model="numpy")
def put(obs, k, value, scale, offset):
    """Observation entry k: (value - offset[k]) / scale[k], clipped."""
    obs[k] = clip((value - offset[k]) / scale[k])


@njit(cache=True, error_model="numpy")
def common_features(x, b, w, p, obs):
    """The COMMON_OBS entries and the end code for divergence (RUNNING if none)."""
    for j in range(18):
        if not math.isfinite(x[j]):
            for m in range(obs.shape[0]):
                obs[m] = 0.0
            return NONFINITE
    vel, alpha, beta = dyn.air_angles(dyn.body_velocities(x, w, p)[5])
    vals = (x[6], x[7], x[12], x[13], x[14], alpha, beta, vel, x[17], x[3] - x[6], x[4] - x[7], b[0], b[1])
    for m in range(N_COMMON):
        put(obs, m, vals[m], _C_SCALE, _C_OFFSET)
    if abs(x[4]) > MAX_PITCH or abs(x[7]) > MAX_PITCH:
        return ATTITUDE
    rates = max(abs(x[9]), abs(x[10]), abs(x[11]), abs(x[12]), abs(x[13]), abs(x[14]))
    if vel > MAX_AIRSPEED or rates > MAX_RATE:
        return SPEED
    return RUNNING


@njit(cache=True, error_model="numpy")
def heading_frame(x, dn, de):
    """A north/east vector in the canopy's heading frame (forward, right)."""
    c, s = math.cos(x[8]), math.sin(x[8])
    return c * dn + s * de, -s * dn + c * de


@njit(cache=True, error_model="numpy")
def to_target(x, north, east):
    """Horizontal distance from the joint to the point (north, east) and that vector in the
    heading frame: (distance, forward, right)."""
    dn, de = north - x[0], east - x[1]
    fwd, right = heading_frame(x, dn, de)
    return math.hypot(dn, de), fwd, right


@njit(cache=True, error_model="numpy")
def payload_height_and_velocity(x, p):
    """Height of the payload CG and its inertial velocity (north, east, down)."""
    tb, _, _, _, vb, _, _ = dyn.body_velocities(x, np.zeros(3), p)
    rb = (tb[6] * p[dyn.RB], tb[7] * p[dyn.RB], tb[8] * p[dyn.RB])
    v = (tb[0] * vb[0] + tb[3] * vb[1] + tb[6] * vb[2], tb[1] * vb[0] + tb[4] * vb[1] + tb[7] * vb[2],
         tb[2] * vb[0] + tb[5] * vb[1] + tb[8] * vb[2])
    return -(x[2] + rb[2]), v


def unexpected_keyword(owner, keys, valid):
    """Python's own wording for a bad keyword (clients such as torchrl match it), with the valid ones."""
    return TypeError(f"{owner}() got an unexpected keyword argument {sorted(keys)[0]!r}; "
                     f"valid keywords: {sorted(valid)}")


def check_range(options, key):
    lo, hi = (float(v) for v in options[key])
    if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
        raise ValueError(f"{key} must be a finite range (low, high), got {options[key]!r}")
    return lo, hi


class Task:
    """What the environment needs of a task; each task module fills the specifics.

    Class attributes: `name`, `env_id`, `schema`, `evaluate` (the compiled kernel),
    `max_episode_seconds`, `default_wind_speed` (low, high) m/s, `has_success`,
    `doc` (the Gymnasium docstring sections of the task), and `defaults()` the
    task's own keyword options."""

    name: str
    env_id: str
    schema = None
    evaluate = None
    max_episode_seconds: float
    default_wind_speed = (0.0, 0.0)
    has_success = True
    doc = ""

    def __init__(self, **options):
        unknown = set(options) - set(self.defaults())
        if unknown:
            raise unexpected_keyword(type(self).__name__, unknown, self.defaults())
        self.options = {**self.defaults(), **options}
        for key, value in self.options.items():
            if isinstance(value, tuple):
                check_range(self.options, key)
            elif not (math.isfinite(value) and value > 0):
                raise ValueError(f"{key} must be a positive number, got {value!r}")

    @staticmethod
    def defaults():
        return {}

    @classmethod
    def short_name(cls):
        """The env id's name part in lower case ("heightloss"): run directories, agent files."""
        return cls.env_id.split("-")[1].lower()

    @classmethod
    def env_class(cls):
        """Name of the scalar environment class in `parafoil_env.envs.env` ("HeightLossEnv")."""
        return cls.env_id.split("-")[1] + "Env"

    @classmethod
    def vector_env_class(cls):
        return cls.env_id.split("-")[1] + "VectorEnv"

    @classmethod
    def observation_space(cls):
        return spaces.Box(-OBS_BOUND, OBS_BOUND, (len(cls.schema.obs),), np.float32)

    def pre_step(self, sim, task, rngs, active=None):
        """Change per-row commands before a step, in the rows `active` (default all; default: nothing)."""

    def overlay(self, values):
        """What the renderer draws for one row's task variables `values` (a dict):
        {"heading": rad} or {"circle": (north, east, height, radius)}."""
        return {}

    def release(self, sim, i, rng, distance_key, randomization, wind):
        """Trimmed glide at a random distance and bearing from the origin (the zone or
        target), random height and heading; returns the distance."""
        o = self.options
        dist, bearing = rng.uniform(*check_range(o, distance_key)), rng.uniform(-math.pi, math.pi)
        sim.reset_row(i, rng, rng.uniform(*check_range(o, "start_height")), rng.uniform(-math.pi, math.pi),
                      position=(dist * math.cos(bearing), dist * math.sin(bearing)), wind=wind,
                      randomization=randomization)
        return dist
