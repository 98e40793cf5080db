"""The three tasks: starting states, observations, rewards and episode ends.

Each task has a compiled `evaluate(X, B, W, P, TASK, T, OBS, TERMS, METRICS, CODE, SUCCESS)`
that, row by row, writes the observation, the unweighted reward terms, the
task metrics, an end code and success; the environment weights the terms.
Per-row task variables (commands, targets) live in TASK (N, n_task).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from parafoil_env import dynamics as dyn
from parafoil_env.model import DELTA_A_MAX

# episode-end codes
RUNNING, TOUCHDOWN, LEFT_REGION, TARGET_HEIGHT, NONFINITE, ATTITUDE, SPEED = range(7)
END_REASONS = {TOUCHDOWN: "touchdown", LEFT_REGION: "left the task region",
               TARGET_HEIGHT: "reached the target height",
               NONFINITE: "diverged: non-finite state",
               ATTITUDE: "diverged: pitch beyond 80 deg (Euler-angle singularity)",
               SPEED: "diverged: airspeed above 60 m/s or a rate above 10 rad/s"}
OBS_BOUND = 5.0
COMMON_OBS = [
    ("phi_p / (pi/2)", "canopy roll"), ("theta_p / (pi/2)", "canopy pitch"),
    ("p_p / 2", "canopy roll rate, rad/s"), ("q_p / 2", "canopy pitch rate, rad/s"),
    ("r_p", "canopy yaw rate, rad/s"), ("alpha_p / (pi/4)", "canopy angle of attack"),
    ("beta_p / (pi/12)", "canopy sideslip"), ("(V_p - 10) / 10", "canopy airspeed (steady-wind relative), m/s"),
    ("w_c / 10", "sink rate of the joint, m/s"), ("(phi_b - phi_p) / (pi/4)", "payload swing in roll"),
    ("(theta_b - theta_p) / (pi/4)", "payload swing in pitch"), ("2 delta_s - 1", "symmetric brake position"),
    ("delta_a / 0.24", "asymmetric brake position"),
]
N_COMMON = len(COMMON_OBS)


@njit(cache=True, error_model="numpy")
def _clip(v):
    return min(max(v, -OBS_BOUND), OBS_BOUND)


@njit(cache=True, error_model="numpy")
def common_features(x, b, w, p, obs):
    """Observation entries 0..12 and the end code for divergence (0 if none)."""
    for j in range(18):
        if not math.isfinite(x[j]):
            for m in range(obs.shape[0]):
                obs[m] = 0.0
            return NONFINITE
    vel, alpha, beta = dyn.air_angles(dyn.body_velocities(x, w, p)[5])
    half_pi = 0.5 * math.pi
    vals = (x[6] / half_pi, x[7] / half_pi, x[12] / 2.0, x[13] / 2.0, x[14],
            alpha / (0.25 * math.pi), beta / (math.pi / 12.0),
            (vel - 10.0) / 10.0, x[17] / 10.0, (x[3] - x[6]) / (0.25 * math.pi),
            (x[4] - x[7]) / (0.25 * math.pi), 2.0 * b[0] - 1.0, b[1] / DELTA_A_MAX)
    for m in range(N_COMMON):
        obs[m] = _clip(vals[m])
    if abs(x[4]) > math.radians(80.0) or abs(x[7]) > math.radians(80.0):
        return ATTITUDE
    rates = max(abs(x[9]), abs(x[10]), abs(x[11]), abs(x[12]), abs(x[13]), abs(x[14]))
    if vel > 60.0 or rates > 10.0:
        return SPEED
    return RUNNING


@njit(cache=True, error_model="numpy")
def wrap(a):
    """Angle to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True, error_model="numpy")
def _heading_frame(x, dn, de):
    """A north/east vector in the canopy's heading frame (forward, right)."""
    c, s = math.cos(x[8]), math.sin(x[8])
    return c * dn + s * de, -s * dn + c * de


@njit(cache=True, error_model="numpy")
def payload_height_and_velocity(x, p):
    """Height of the payload CG and its inertial velocity (north, east, down)."""
    tb, _, _, _, vb, _, _ = dyn.body_velocities(x, np.zeros(3), p)
    rb = (tb[6] * p[dyn.RB], tb[7] * p[dyn.RB], tb[8] * p[dyn.RB])
    v = (tb[0] * vb[0] + tb[3] * vb[1] + tb[6] * vb[2], tb[1] * vb[0] + tb[4] * vb[1] + tb[7] * vb[2],
         tb[2] * vb[0] + tb[5] * vb[1] + tb[8] * vb[2])
    return -(x[2] + rb[2]), v


# -- heading tracking ------------------------------------------------------------------

@njit(cache=True, error_model="numpy")
def heading_evaluate(X, B, W, P, TASK, T, OBS, TERMS, METRICS, CODE, SUCCESS):
    for i in range(X.shape[0]):
        x = X[i]
        CODE[i] = common_features(x, B[i], W[i], P[dyn.row(P, i)], OBS[i])
        err = wrap(TASK[i, 0] - x[8]) if CODE[i] != NONFINITE else math.pi
        OBS[i, N_COMMON] = math.sin(err)
        OBS[i, N_COMMON + 1] = math.cos(err)
        TERMS[i, 0] = -abs(err) / math.pi
        TERMS[i, 1] = -abs(B[i, 1]) / DELTA_A_MAX
        METRICS[i, 0] = math.degrees(err)
        METRICS[i, 1] = math.degrees(wrap(TASK[i, 0]))
        if CODE[i] == RUNNING and x[2] > 0.0:
            CODE[i] = TOUCHDOWN
        SUCCESS[i] = False


# -- height-loss turn -----------------------------------------------------------------

@njit(cache=True, error_model="numpy")
def height_loss_evaluate(X, B, W, P, TASK, T, OBS, TERMS, METRICS, CODE, SUCCESS):
    for i in range(X.shape[0]):
        x = X[i]
        CODE[i] = common_features(x, B[i], W[i], P[dyn.row(P, i)], OBS[i])
        dn, de = TASK[i, 0] - x[0], TASK[i, 1] - x[1]
        dist = math.hypot(dn, de)
        radius, target = TASK[i, 3], TASK[i, 2]
        fwd, right = _heading_frame(x, dn, de)
        above = -x[2] - target
        OBS[i, N_COMMON] = _clip(fwd / radius)
        OBS[i, N_COMMON + 1] = _clip(right / radius)
        OBS[i, N_COMMON + 2] = _clip(above / 600.0)
        OBS[i, N_COMMON + 3] = _clip(dist / radius - 1.0)
        TASK[i, 5] = max(TASK[i, 5], dist)
        TERMS[i, 0] = x[17] / 6.0
        TERMS[i, 1] = -max(0.0, dist - radius) / radius
        TERMS[i, 2] = 0.0
        SUCCESS[i] = False
        if CODE[i] == RUNNING:
            if above <= 0.0:
                CODE[i] = TARGET_HEIGHT
                SUCCESS[i] = dist <= radius
            elif dist > TASK[i, 4]:
                CODE[i] = LEFT_REGION
        if CODE[i] != RUNNING:
            TERMS[i, 2] = 1.0 if SUCCESS[i] else -1.0
        METRICS[i, 0] = dist
        METRICS[i, 1] = above
        METRICS[i, 2] = TASK[i, 5]
        METRICS[i, 3] = T[i]


# -- landing-zone approach ----------------------------------------------------------------

@njit(cache=True, error_model="numpy")
def landing_evaluate(X, B, W, P, TASK, T, OBS, TERMS, METRICS, CODE, SUCCESS):
    for i in range(X.shape[0]):
        x = X[i]
        p = P[dyn.row(P, i)]
        CODE[i] = common_features(x, B[i], W[i], p, OBS[i])
        dn, de = TASK[i, 0] - x[0], TASK[i, 1] - x[1]
        dist = math.hypot(dn, de)
        fwd, right = _heading_frame(x, dn, de)
        gf, gr = _heading_frame(x, x[15], x[16])
        OBS[i, N_COMMON] = _clip(fwd / 500.0)
        OBS[i, N_COMMON + 1] = _clip(right / 500.0)
        OBS[i, N_COMMON + 2] = _clip(-x[2] / 600.0)
        OBS[i, N_COMMON + 3] = _clip(gf / 15.0)
        OBS[i, N_COMMON + 4] = _clip(gr / 15.0)
        TERMS[i, 0] = (TASK[i, 2] - dist) / 10.0 if CODE[i] != NONFINITE else 0.0
        TASK[i, 2] = dist
        TERMS[i, 1] = 0.0
        TERMS[i, 2] = 0.0
        SUCCESS[i] = False
        height, vel = (0.0, (0.0, 0.0, 0.0)) if CODE[i] == NONFINITE else payload_height_and_velocity(x, p)
        METRICS[i, 0] = dist
        METRICS[i, 1] = height
        METRICS[i, 2] = vel[2]
        METRICS[i, 3] = math.hypot(vel[0], vel[1])
        if CODE[i] == RUNNING:
            if height <= 0.0:
                CODE[i] = TOUCHDOWN
                SUCCESS[i] = dist <= TASK[i, 3]
                TERMS[i, 1] = -dist / TASK[i, 3]
                TERMS[i, 2] = -math.sqrt(vel[0] ** 2 + vel[1] ** 2 + vel[2] ** 2) / 5.0
            elif dist > 3000.0:
                CODE[i] = LEFT_REGION
        if CODE[i] >= NONFINITE or CODE[i] == LEFT_REGION:
            TERMS[i, 1] = -3000.0 / TASK[i, 3]


class Task:
    """What the environment needs of a task; subclasses fill the specifics."""

    name: str
    obs_rows: list           # (expression, meaning) per task-specific observation entry
    term_names: tuple
    default_weights: dict
    metric_names: tuple
    n_task: int
    max_episode_seconds: float
    evaluate = None

    def __init__(self, **options):
        unknown = set(options) - set(self.defaults())
        if unknown:
            raise TypeError(f"unknown keyword(s) {sorted(unknown)} for the {self.name} task; "
                            f"task keywords: {sorted(self.defaults())}")
        self.options = {**self.defaults(), **options}
        for key, value in self.options.items():
            if isinstance(value, tuple):
                _range(self.options, key)
            elif not (math.isfinite(value) and value > 0):
                raise ValueError(f"{key} must be a positive number, got {value!r}")

    @staticmethod
    def defaults():
        return {}

    @property
    def obs_dim(self):
        return N_COMMON + len(self.obs_rows)

    def pre_step(self, sim, task, rngs):
        """Change per-row commands before a step (default: nothing)."""


def _range(options, key):
    lo, hi = (float(v) for v in options[key])
    if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
        raise ValueError(f"{key} must be a finite range (low, high), got {options[key]!r}")
    return lo, hi


def _release(sim, i, rng, options, distance_key, randomization, wind):
    """Trimmed glide at a random distance and bearing from the origin (the zone or target),
    random height and heading; returns the distance."""
    dist, bearing = rng.uniform(*_range(options, distance_key)), rng.uniform(-math.pi, math.pi)
    sim.reset_row(i, rng, rng.uniform(*_range(options, "start_height")), rng.uniform(-math.pi, math.pi),
                  position=(dist * math.cos(bearing), dist * math.sin(bearing)), wind=wind,
                  randomization=randomization)
    return dist


class HeadingTask(Task):
    name = "heading"
    obs_rows = [("sin(psi_cmd - psi_p)", "heading error"), ("cos(psi_cmd - psi_p)", "heading error")]
    term_names = ("heading", "effort")
    default_weights = {"heading": 1.0, "effort": 0.05}
    metric_names = ("heading_error_deg", "heading_command_deg")
    n_task = 2                     # psi_cmd, time of the next command change
    max_episode_seconds = 150.0
    evaluate = staticmethod(heading_evaluate)

    @staticmethod
    def defaults():
        return {"start_height": (1000.0, 1000.0), "command_interval": (15.0, 30.0),
                "command_step_deg": (-180.0, 180.0)}

    def reset_row(self, sim, task, i, rng, randomization, wind):
        heading = rng.uniform(-math.pi, math.pi)
        sim.reset_row(i, rng, rng.uniform(*_range(self.options, "start_height")), heading, wind=wind,
                      randomization=randomization)
        task[i, 0] = heading + math.radians(rng.uniform(*_range(self.options, "command_step_deg")))
        task[i, 1] = rng.uniform(*_range(self.options, "command_interval"))

    def pre_step(self, sim, task, rngs):
        due = sim.t >= task[:, 1]
        if not due.any():
            return
        for i in np.flatnonzero(due):
            task[i, 0] = wrap(task[i, 0] + math.radians(rngs[i].uniform(*self.options["command_step_deg"])))
            task[i, 1] += rngs[i].uniform(*self.options["command_interval"])


class HeightLossTask(Task):
    name = "height_loss"
    obs_rows = [("forward distance to the zone centre / radius", "heading frame"),
                ("rightward distance to the zone centre / radius", "heading frame"),
                ("height above the target / 600 m", ""), ("distance / radius - 1", "")]
    term_names = ("descent", "outside", "terminal")
    default_weights = {"descent": 1.0, "outside": 1.0, "terminal": 50.0}
    metric_names = ("distance_m", "height_above_target_m", "max_distance_m", "time_s")
    n_task = 6                     # zone north, east, target height, radius, region radius, max distance
    max_episode_seconds = 200.0
    evaluate = staticmethod(height_loss_evaluate)

    @staticmethod
    def defaults():
        return {"start_height": (500.0, 700.0), "target_height": 100.0, "radius": 100.0,
                "start_offset": (0.0, 50.0), "region_radius": 300.0}

    def reset_row(self, sim, task, i, rng, randomization, wind):
        o = self.options
        offset = _release(sim, i, rng, o, "start_offset", randomization, wind)
        task[i] = (0.0, 0.0, o["target_height"], o["radius"], o["region_radius"], offset)


class LandingTask(Task):
    name = "landing_zone"
    obs_rows = [("forward distance to the target / 500 m", "heading frame"),
                ("rightward distance to the target / 500 m", "heading frame"),
                ("height / 600 m", "joint C"), ("forward ground speed / 15 m/s", "wind shows here"),
                ("rightward ground speed / 15 m/s", "wind shows here")]
    term_names = ("progress", "miss", "touchdown_speed")
    default_weights = {"progress": 1.0, "miss": 10.0, "touchdown_speed": 5.0}
    metric_names = ("distance_m", "payload_height_m", "vertical_speed_m_s", "horizontal_speed_m_s")
    n_task = 4                     # target north, east, previous distance, success radius
    max_episode_seconds = 300.0
    evaluate = staticmethod(landing_evaluate)

    @staticmethod
    def defaults():
        return {"start_height": (300.0, 600.0), "start_distance": (200.0, 800.0), "success_radius": 50.0}

    def reset_row(self, sim, task, i, rng, randomization, wind):
        dist = _release(sim, i, rng, self.options, "start_distance", randomization, wind)
        task[i] = (0.0, 0.0, dist, self.options["success_radius"])


TASKS = {cls.name: cls for cls in (HeadingTask, HeightLossTask, LandingTask)}
