"""Landing-zone approach: land on a target from a release point, in wind, with a low touchdown speed."""

from __future__ import annotations

import math

from numba import njit

from parafoil_env import dynamics as dyn
from parafoil_env.envs.schema import Column, Obs, Term
from parafoil_env.envs.tasks import base
from parafoil_env.envs.tasks.base import Task

SCHEMA = base.task_schema(
    task_vars=[*base.TARGET_VARS, Column("previous_distance_m", "horizontal distance at the previous step, m"),
               Column("previous_predicted_miss_m", "predicted miss at the previous step (NaN before the first), m"),
               Column("success_radius_m", "a touchdown this close to the target is a success, m"), base.REGION_VAR],
    metrics=[base.DISTANCE_METRIC, Column("payload_height_m", "height of the payload CG, m"),
             Column("vertical_speed_m_s", "payload CG sink rate, m/s"),
             Column("horizontal_speed_m_s", "payload CG ground speed, m/s")],
    terms=[Term("progress", 1.0, "reduction of the horizontal distance / 10 m, per step"),
           Term("miss", 10.0, "-distance / success radius at touchdown; -region radius / success radius "
                              "on leaving the region or diverging"),
           Term("touchdown_speed", 5.0, "-|payload velocity| / 5 m/s at touchdown"),
           Term("glide", 0.0, "reduction of the predicted miss / 10 m, per step (the touchdown point at the "
                              "current ground velocity and sink rate; off by default)"),
           Term("precision", 0.0, "-sqrt(distance / success radius) at touchdown, steep near a zero miss, as "
                                  "the miss term on leaving the region or diverging (off by default)")],
    obs=[Obs("target_forward", "forward distance to the target", "heading frame, m", 500.0),
         Obs("target_right", "rightward distance to the target", "heading frame, m", 500.0),
         Obs("height", "height of the joint C", "m", 600.0),
         Obs("ground_forward", "forward ground speed", "heading frame, m/s (wind shows here)", 15.0),
         Obs("ground_right", "rightward ground speed", "heading frame, m/s (wind shows here)", 15.0)],
)
T, M, R, O, _SCALE, _OFFSET = SCHEMA.kernel_constants()


@njit(cache=True, error_model="numpy")
def predicted_miss(x, north, east):
    """Horizontal distance from the point (north, east) to where the joint would reach the ground
    holding its ground velocity and sink rate (at least 0.5 m/s), m."""
    t_go = max(-x[2], 0.0) / max(x[17], 0.5)
    return math.hypot(north - (x[0] + x[15] * t_go), east - (x[1] + x[16] * t_go))


@njit(cache=True, error_model="numpy")
def landing_evaluate(X, B, W, P, TASK, T_, OBS, TERMS, METRICS, CODE, SUCCESS):
    for i in range(X.shape[0]):
        x, task, obs = X[i], TASK[i], OBS[i]
        p = P[dyn.row(P, i)]
        CODE[i] = base.common_features(x, B[i], W[i], p, obs)
        dist, fwd, right = base.to_target(x, task[T.target_north_m], task[T.target_east_m])
        gf, gr = base.heading_frame(x, x[15], x[16])
        base.put(obs, O.target_forward, fwd, _SCALE, _OFFSET)
        base.put(obs, O.target_right, right, _SCALE, _OFFSET)
        base.put(obs, O.height, -x[2], _SCALE, _OFFSET)
        base.put(obs, O.ground_forward, gf, _SCALE, _OFFSET)
        base.put(obs, O.ground_right, gr, _SCALE, _OFFSET)
        TERMS[i, R.progress] = (task[T.previous_distance_m] - dist) / 10.0 if CODE[i] != base.NONFINITE else 0.0
        task[T.previous_distance_m] = dist
        predicted = predicted_miss(x, task[T.target_north_m], task[T.target_east_m])
        previous = task[T.previous_predicted_miss_m]
        TERMS[i, R.glide] = 0.0 if math.isnan(previous) or CODE[i] == base.NONFINITE else (previous - predicted) / 10.0
        task[T.previous_predicted_miss_m] = predicted
        TERMS[i, R.miss] = 0.0
        TERMS[i, R.touchdown_speed] = 0.0
        SUCCESS[i] = False
        height, vel = (0.0, (0.0, 0.0, 0.0)) if CODE[i] == base.NONFINITE else base.payload_height_and_velocity(x, p)
        METRICS[i, M.distance_m] = dist
        METRICS[i, M.payload_height_m] = height
        METRICS[i, M.vertical_speed_m_s] = vel[2]
        METRICS[i, M.horizontal_speed_m_s] = math.hypot(vel[0], vel[1])
        success_radius = task[T.success_radius_m]
        if CODE[i] == base.RUNNING:
            if height <= 0.0:
                CODE[i] = base.TOUCHDOWN
                SUCCESS[i] = dist <= success_radius
                TERMS[i, R.miss] = -dist / success_radius
                TERMS[i, R.touchdown_speed] = -math.sqrt(vel[0] ** 2 + vel[1] ** 2 + vel[2] ** 2) / 5.0
            elif dist > task[T.region_radius_m]:
                CODE[i] = base.LEFT_REGION
        if CODE[i] >= base.NONFINITE or CODE[i] == base.LEFT_REGION:
            TERMS[i, R.miss] = -task[T.region_radius_m] / success_radius
        # the precision term: the square root of the miss term, steep near a zero miss
        TERMS[i, R.precision] = -math.sqrt(-TERMS[i, R.miss]) if TERMS[i, R.miss] < 0.0 else 0.0


class LandingTask(Task):
    name = "landing_zone"
    env_id = "Parafoil9DOF-LandingZone-v0"
    schema = SCHEMA
    evaluate = staticmethod(landing_evaluate)
    max_episode_seconds = 300.0
    default_wind_speed = (0.0, 5.0)
    doc = """Land on a target from a release point, in wind, with a low touchdown speed.

    ## Description
    Released 300-600 m high and 200-800 m from the target in a random direction,
    with steady wind of 0-5 m/s from any direction (`wind_speed`) and optional
    Dryden turbulence (`turbulence_w20`). Touchdown is when the payload's CG
    reaches the ground; a flare with the symmetric brake lowers its speed.

    ## Starting State
    Trimmed zero-brake glide in the air mass, random heading; `start_height`
    (300, 600) m, `start_distance` (200, 800) m.

    ## Episode End
    Terminated at touchdown (success when within `success_radius` 50 m), beyond
    `region_radius` (3 km) or on a diverged state; truncated at 300 s.
    """

    @staticmethod
    def defaults():
        return {"start_height": (300.0, 600.0), "start_distance": (200.0, 800.0), "success_radius": 50.0,
                "region_radius": 3000.0}

    def reset_row(self, sim, task, i, rng, randomization, wind):
        dist = self.release(sim, i, rng, "start_distance", randomization, wind)
        task[i, T.target_north_m] = task[i, T.target_east_m] = 0.0
        task[i, T.previous_distance_m] = dist
        task[i, T.previous_predicted_miss_m] = math.nan
        task[i, T.success_radius_m] = self.options["success_radius"]
        task[i, T.region_radius_m] = self.options["region_radius"]

    def overlay(self, values):
        return {"circle": (values["target_north_m"], values["target_east_m"], 0.0, values["success_radius_m"])}
