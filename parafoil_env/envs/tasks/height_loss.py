"""Height-loss turn: come down from 500-700 m to 100 m fast, inside a circle over the zone (Sec. V)."""

from __future__ import annotations

from numba import njit

from parafoil_env import dynamics as dyn
from parafoil_env.envs.schema import Column, Obs, Term
from parafoil_env.envs.tasks import base
from parafoil_env.envs.tasks.base import Task

SCHEMA = base.task_schema(
    task_vars=[*base.TARGET_VARS, Column("target_height_m", "height to come down to, m"),
               Column("radius_m", "success radius about the centre, m"), base.REGION_VAR,
               Column("max_distance_m", "largest distance from the centre so far, m")],
    metrics=[base.DISTANCE_METRIC, Column("height_above_target_m", "height of the joint above the target height, m"),
             Column("max_distance_m", "largest distance from the centre in the episode, m"),
             Column("time_s", "episode time, s")],
    terms=[Term("descent", 1.0, "sink rate / 6 m/s, per step"),
           Term("outside", 1.0, "-(distance - radius) / radius beyond the radius, per step"),
           Term("terminal", 50.0, "+1 on success, -1 on any other end, at the end")],
    obs=[Obs("zone_forward", "forward distance to the zone centre / radius", "heading frame, -"),
         Obs("zone_right", "rightward distance to the zone centre / radius", "heading frame, -"),
         Obs("height_above_target", "height above the target", "m", 600.0),
         Obs("distance_ratio", "distance / radius", "-", 1.0, 1.0)],
)
T, M, R, O, _SCALE, _OFFSET = SCHEMA.kernel_constants()


@njit(cache=True, error_model="numpy")
def height_loss_evaluate(X, B, W, P, TASK, T_, OBS, TERMS, METRICS, CODE, SUCCESS):
    for i in range(X.shape[0]):
        x, task, obs = X[i], TASK[i], OBS[i]
        CODE[i] = base.common_features(x, B[i], W[i], P[dyn.row(P, i)], obs)
        dist, fwd, right = base.to_target(x, task[T.target_north_m], task[T.target_east_m])
        radius = task[T.radius_m]
        above = -x[2] - task[T.target_height_m]
        base.put(obs, O.zone_forward, fwd / radius, _SCALE, _OFFSET)
        base.put(obs, O.zone_right, right / radius, _SCALE, _OFFSET)
        base.put(obs, O.height_above_target, above, _SCALE, _OFFSET)
        base.put(obs, O.distance_ratio, dist / radius, _SCALE, _OFFSET)
        task[T.max_distance_m] = max(task[T.max_distance_m], dist)
        TERMS[i, R.descent] = x[17] / 6.0
        TERMS[i, R.outside] = -max(0.0, dist - radius) / radius
        TERMS[i, R.terminal] = 0.0
        SUCCESS[i] = False
        if CODE[i] == base.RUNNING:
            if above <= 0.0:
                CODE[i] = base.TARGET_HEIGHT
                SUCCESS[i] = dist <= radius
            elif dist > task[T.region_radius_m]:
                CODE[i] = base.LEFT_REGION
        if CODE[i] != base.RUNNING:
            TERMS[i, R.terminal] = 1.0 if SUCCESS[i] else -1.0
        METRICS[i, M.distance_m] = dist
        METRICS[i, M.height_above_target_m] = above
        METRICS[i, M.max_distance_m] = task[T.max_distance_m]
        METRICS[i, M.time_s] = T_[i]


class HeightLossTask(Task):
    name = "height_loss"
    env_id = "Parafoil9DOF-HeightLoss-v0"
    schema = SCHEMA
    evaluate = staticmethod(height_loss_evaluate)
    max_episode_seconds = 200.0
    doc = """Lose excess height over the landing zone (the paper's height-loss turn, Sec. V).

    ## Description
    Arrive over the zone with 500-700 m of height and come down to 100 m as fast
    as possible while staying within 100 m (horizontally) of its centre.

    ## Starting State
    Trimmed zero-brake glide, height in `start_height` (500, 700) m, 0-50 m
    (`start_offset`) from the centre, random heading.

    ## Episode End
    Terminated when the target height (`target_height` 100 m) is reached (success if
    within `radius` 100 m of the centre), when farther than `region_radius` (300 m),
    or on a diverged state; truncated at 200 s.
    """

    @staticmethod
    def defaults():
        return {"start_height": (500.0, 700.0), "target_height": 100.0, "radius": 100.0,
                "start_offset": (0.0, 50.0), "region_radius": 300.0}

    def reset_row(self, sim, task, i, rng, randomization, wind):
        o = self.options
        offset = self.release(sim, i, rng, "start_offset", randomization, wind)
        task[i, T.target_north_m] = task[i, T.target_east_m] = 0.0
        task[i, T.target_height_m] = o["target_height"]
        task[i, T.radius_m] = o["radius"]
        task[i, T.region_radius_m] = o["region_radius"]
        task[i, T.max_distance_m] = offset

    def overlay(self, values):
        return {"circle": (values["target_north_m"], values["target_east_m"], values["target_height_m"],
                           values["radius_m"])}
