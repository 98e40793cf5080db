"""Heading tracking: follow heading commands that jump every 15-30 s (the paper's Fig. 14)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from parafoil_env import dynamics as dyn
from parafoil_env.dynamics import wrap_angle
from parafoil_env.envs.schema import Column, Obs, Term
from parafoil_env.envs.tasks import base
from parafoil_env.envs.tasks.base import Task
from parafoil_env.model import DELTA_A_MAX

SCHEMA = base.task_schema(
    task_vars=[Column("command_rad", "commanded heading psi_cmd, rad (not wrapped)"),
               Column("next_change_s", "episode time of the next command change, s")],
    metrics=[Column("heading_error_deg", "psi_cmd - psi_p wrapped to [-180, 180), deg"),
             Column("heading_command_deg", "psi_cmd wrapped to [-180, 180), deg")],
    terms=[Term("heading", 1.0, "-|psi_cmd - psi_p| / pi, per step"),
           Term("effort", 0.05, "-|delta_a| / 0.24, per step"),
           Term("precision", 0.0, "-sqrt(|psi_cmd - psi_p| / pi), per step (steep near zero error)")],
    obs=[Obs("heading_error_sin", "sin(psi_cmd - psi_p)", "-"),
         Obs("heading_error_cos", "cos(psi_cmd - psi_p)", "-")],
)
T, M, R, O, _SCALE, _OFFSET = SCHEMA.kernel_constants()


@njit(cache=True, error_model="numpy")
def heading_evaluate(X, B, W, P, TASK, T_, OBS, TERMS, METRICS, CODE, SUCCESS):
    for i in range(X.shape[0]):
        x = X[i]
        CODE[i] = base.common_features(x, B[i], W[i], P[dyn.row(P, i)], OBS[i])
        err = wrap_angle(TASK[i, T.command_rad] - x[8]) if CODE[i] != base.NONFINITE else math.pi
        base.put(OBS[i], O.heading_error_sin, math.sin(err), _SCALE, _OFFSET)
        base.put(OBS[i], O.heading_error_cos, math.cos(err), _SCALE, _OFFSET)
        share = abs(err) / math.pi
        TERMS[i, R.heading] = -share
        TERMS[i, R.effort] = -abs(B[i, 1]) / DELTA_A_MAX
        TERMS[i, R.precision] = -math.sqrt(share)
        METRICS[i, M.heading_error_deg] = math.degrees(err)
        METRICS[i, M.heading_command_deg] = math.degrees(wrap_angle(TASK[i, T.command_rad]))
        if CODE[i] == base.RUNNING and x[2] > 0.0:
            CODE[i] = base.TOUCHDOWN
        SUCCESS[i] = False


class HeadingTask(Task):
    name = "heading"
    env_id = "Parafoil9DOF-Heading-v0"
    schema = SCHEMA
    evaluate = staticmethod(heading_evaluate)
    max_episode_seconds = 150.0
    has_success = False
    doc = """Track a sequence of heading commands (the paper's Fig. 14).

    ## Description
    The 9-DOF parafoil-payload model of Prakash and Ananthkrishnan (AIAA 2006-6130)
    at rigging 9 deg, stepped at 50 Hz. The commanded heading jumps by a random
    amount in [-180, 180] deg every 15-30 s; the agent turns with the brakes.

    ## Starting State
    The trimmed zero-brake glide at 1000 m (`start_height` range), random heading;
    the first command is a random jump from it.

    ## Episode End
    Truncated at 150 s (`max_episode_seconds`). Terminated on touchdown or a diverged
    state (non-finite, pitch beyond 80 deg, airspeed above 60 m/s or a rate above
    10 rad/s: `info["end_reason"]`).
    Task keywords: `start_height`, `command_interval` (15, 30) s, `command_step_deg` (-180, 180).
    """

    @staticmethod
    def defaults():
        return {"start_height": (1000.0, 1000.0), "command_interval": (15.0, 30.0),
                "command_step_deg": (-180.0, 180.0)}

    def reset_row(self, sim, task, i, rng, randomization, wind):
        o, span = self.options, base.check_range
        heading = rng.uniform(-math.pi, math.pi)
        sim.reset_row(i, rng, rng.uniform(*span(o, "start_height")), heading, wind=wind, randomization=randomization)
        task[i, T.command_rad] = heading + math.radians(rng.uniform(*span(o, "command_step_deg")))
        task[i, T.next_change_s] = rng.uniform(*span(o, "command_interval"))

    def pre_step(self, sim, task, rngs, active=None):
        due = sim.t >= task[:, T.next_change_s]
        if active is not None:
            due &= active
        if not due.any():
            return
        for i in np.flatnonzero(due):
            task[i, T.command_rad] = wrap_angle(
                task[i, T.command_rad] + math.radians(rngs[i].uniform(*self.options["command_step_deg"])))
            task[i, T.next_change_s] += rngs[i].uniform(*self.options["command_interval"])

    def overlay(self, values):
        return {"heading": values["command_rad"]}


def step_response(heading_error_deg, starts, dt, band_deg=5.0):
    """Settling time and overshoot after each heading command change.

    `heading_error_deg` (T,) sampled every `dt` s; `starts` the sample indices where
    the command changed. Settling: time until the error stays within `band_deg` for
    good, `inf` if it is still outside at the segment's last sample. Overshoot: the
    largest error past zero against the first error's sign (deg)."""
    settle, overshoot = [], []
    ends = list(starts[1:]) + [len(heading_error_deg)]
    for start, stop in zip(starts, ends, strict=True):
        e = np.asarray(heading_error_deg[start:stop])
        if e.size == 0:
            settle.append(math.inf)
            overshoot.append(math.nan)
            continue
        outside = np.flatnonzero(np.abs(e) > band_deg)
        if outside.size and outside[-1] == e.size - 1:
            settle.append(math.inf)
        else:
            settle.append((outside[-1] + 1) * dt if outside.size else 0.0)
        first = np.sign(e[0]) or 1.0
        overshoot.append(max(0.0, float(np.max(-first * e))))
    return settle, overshoot


def min_time_error(command_deg, first_error_deg, dt, rate_max, ramp_s):
    """The heading error (deg) of an ideal minimum-time controller given the same commands
    (`command_deg` sampled every `dt` s) and the same first error: a turn rate that ramps to
    `rate_max` (rad/s, the canopy's steady maximum turn rate) in `ramp_s` s (the actuator's
    travel time) and is brought back to zero on arrival (time-optimal with the rate and its
    ramp bounded)."""
    command = np.asarray(command_deg, dtype=float)
    ideal = np.empty_like(command)
    rate_max = math.degrees(rate_max)
    accel = rate_max / ramp_s if ramp_s > 0 else math.inf
    step = accel * dt
    e, rate = float(first_error_deg), 0.0
    for k in range(command.size):
        if k > 0:
            e = math.remainder(e + command[k] - command[k - 1], 360.0)
        # the fastest rate from which the ramp still stops the turn on the command
        brake = rate_max if accel == math.inf else min(rate_max, math.sqrt(2.0 * accel * abs(e)))
        rate = min(max(math.copysign(brake, e), rate - step), rate + step)
        if rate * e > 0 and abs(rate * dt) >= abs(e):
            e, rate = 0.0, 0.0                # arrived
        else:
            e -= rate * dt
        ideal[k] = e
    return ideal
