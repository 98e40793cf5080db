"""One task on a batch of parafoils: actions in, observations, rewards and infos out.

Shared by the scalar environment (N = 1), the Gymnasium vector environment and
the Stable-Baselines3 adapter, so that all three step the same code and share one
time limit (`max_episode_seconds`, optionally capped by `max_episode_steps`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from parafoil_env.envs.core import Simulator, is_integer, validate_randomization
from parafoil_env.envs.tasks import END_REASONS, RUNNING, task_for
from parafoil_env.model import DELTA_A_MAX, DT
from parafoil_env.wind import WindEstimator

_TIME_EPS = 1e-9

# action a in [-1, 1]^2 <-> brakes (delta_s, delta_a) = ((a0 + 1) / 2, DELTA_A_MAX a1)
ACTION_OFFSET = np.array([1.0, 0.0])
ACTION_SCALE = np.array([0.5, DELTA_A_MAX])


def brakes_from_actions(actions, out=None):
    """The brakes (delta_s, delta_a) that actions in [-1, 1]^2 (last axis) command."""
    return np.multiply(np.add(actions, ACTION_OFFSET), ACTION_SCALE, out=out)


def actions_from_brakes(brakes):
    """The float32 actions (last axis) that command the brakes (delta_s, delta_a)."""
    return (np.asarray(brakes, dtype=np.float64) / ACTION_SCALE - ACTION_OFFSET).astype(np.float32)


def check_actions(actions, n):
    """(n, 2) float64 actions clipped to [-1, 1]; ValueError for a bad shape or non-finite values."""
    a = np.asarray(actions, dtype=np.float64)
    if a.shape != (n, 2) and not (n == 1 and a.shape == (2,)):
        raise ValueError(f"action must have shape {(2,) if n == 1 else (n, 2)}, got {a.shape}")
    if n == 1:
        a = a.reshape(2)
        a0, a1 = float(a[0]), float(a[1])
        if not (math.isfinite(a0) and math.isfinite(a1)):
            raise ValueError(f"action must be finite, got {[a0, a1]}")
        return np.array([[min(max(a0, -1.0), 1.0), min(max(a1, -1.0), 1.0)]])
    if not np.isfinite(a).all():
        raise ValueError("action must be finite, got non-finite entries")
    return np.clip(a, -1.0, 1.0)


def _positive_seconds(value):
    try:
        seconds = float(value)
    except (TypeError, ValueError):
        seconds = math.nan
    if isinstance(value, bool) or not (math.isfinite(seconds) and seconds > 0):
        raise ValueError(f"max_episode_seconds must be a positive number of seconds, got {value!r}")
    return seconds


def _step_cap(value):
    """max_episode_steps: None or -1 (no cap, as in gymnasium.make) or a positive integer."""
    if value is None or (is_integer(value) and value == -1):
        return None
    if not (is_integer(value) and value >= 1):
        raise ValueError(f"max_episode_steps must be a positive integer (or -1 / None: no cap), got {value!r}")
    return int(value)


@njit(cache=True)
def _step_outcome(TERMS, w, CODE, t, t_max, REWARD, TERMINATED, TRUNCATED):
    """Weighted reward, terminated (an end code) and truncated (time limit) per row."""
    for i in range(TERMS.shape[0]):
        r = 0.0
        for j in range(TERMS.shape[1]):
            r += TERMS[i, j] * w[j]
        REWARD[i] = r
        TERMINATED[i] = CODE[i] != RUNNING
        TRUNCATED[i] = not TERMINATED[i] and t[i] >= t_max - _TIME_EPS


AIR_DATA = ("steady", "local", "estimated")


def turbulence_range(turbulence_w20):
    """Dryden intensity W20 (m/s) as a (low, high) range: a number is fixed, a pair is drawn per episode."""
    try:
        lo, hi = (turbulence_w20, turbulence_w20) if np.ndim(turbulence_w20) == 0 else turbulence_w20
        lo, hi = float(lo), float(hi)
    except (TypeError, ValueError):
        raise ValueError(f"turbulence_w20 must be a wind speed in m/s or a (low, high) range, got {turbulence_w20!r}") \
            from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo <= hi):
        raise ValueError(f"turbulence_w20 must be non-negative (a range: 0 <= low <= high), got {turbulence_w20!r}")
    return lo, hi


class Condition(NamedTuple):
    """What an episode's air and plant are drawn from: the steady wind's speed range (m/s), the Dryden
    intensity W20's range (m/s) and the domain-randomisation ranges (None: the nominal plant)."""
    wind_speed: tuple
    turbulence_w20: tuple
    domain_randomization: dict | None


def condition_mixture(entries, make_condition):
    """`condition_mix`: a non-empty list of dicts with the keys `wind_speed`, `turbulence_w20` and
    `domain_randomization` (each optional, the Engine's defaults otherwise); every episode draws one
    entry, each as likely, and then its wind, turbulence and plant."""
    keys = ("wind_speed", "turbulence_w20", "domain_randomization")
    if isinstance(entries, dict | str) or not hasattr(entries, "__len__") or len(entries) == 0:
        raise ValueError(f"condition_mix must be a non-empty list of dicts with keys from {keys}, got {entries!r}")
    out = []
    for entry in entries:
        if not isinstance(entry, dict) or set(entry) - set(keys):
            raise ValueError(f"condition_mix entries are dicts with keys from {keys}, got {entry!r}")
        out.append(make_condition(entry.get("wind_speed"), entry.get("turbulence_w20", 0.0),
                                  entry.get("domain_randomization")))
    return tuple(out)


class Engine:
    """A task, its simulator and its reward weights for N parafoils.

    `task`: an env id, a task name or a `Task` subclass. The time limit is
    `max_episode_seconds` (default: the task's), capped at `max_episode_steps`
    steps of this frame skip when given (as Gymnasium's TimeLimit caps `make`).
    `air_data`: what the observed airspeed, angle of attack and sideslip (Eqs. 18-19) are relative
    to: "steady" (default) the steady wind, gusts left out; "local" the local air at the canopy,
    steady wind plus turbulence (`Simulator.WT`), what an air-data probe reads and NDI inverts;
    "estimated" the steady wind as the sensors estimate it, the local air low-passed per step
    (`WindEstimator`, as the analytic controllers' `wind="estimated"`), so that the gusts show
    without the environment's steady wind (an oracle).
    `condition_mix`: instead of one `wind_speed`, `turbulence_w20` and `domain_randomization`, a list of
    them (`condition_mixture`), one drawn per episode."""

    def __init__(self, task, n, frame_skip=1, brake_rate=1.0, wind_speed=None, turbulence_w20=0.0,
                 domain_randomization=None, reward_weights=None, params=None, max_episode_seconds=None,
                 max_episode_steps=None, air_data="steady", condition_mix=None, **task_options):
        if air_data not in AIR_DATA:
            raise ValueError(f"air_data must be one of {AIR_DATA}, got {air_data!r}")
        self.air_data = air_data
        task_cls = task if isinstance(task, type) else task_for(task)
        self.task = task_cls(**task_options)
        schema = self.task.schema
        self.n = n
        if condition_mix is None:
            self.conditions = (self._condition(wind_speed, turbulence_w20, domain_randomization),)
        elif wind_speed is not None or domain_randomization is not None or np.any(turbulence_w20):
            raise ValueError("condition_mix sets each episode's wind_speed, turbulence_w20 and "
                             "domain_randomization: give them inside its entries, not beside it")
        else:
            self.conditions = condition_mixture(condition_mix, self._condition)
        self.sim = Simulator(n, params=params, frame_skip=frame_skip, brake_rate=brake_rate,
                             turbulence_w20=max(c.turbulence_w20[1] for c in self.conditions))
        weights = schema.default_weights
        for key, value in (reward_weights or {}).items():
            if key not in weights:
                raise ValueError(f"unknown reward term {key!r} for {self.task.name}; terms: {tuple(weights)}")
            weights[key] = float(value)
        self.weights = weights
        self._w = np.array([weights[k] for k in schema.term_names])
        self._term_keys = tuple(f"reward_{k}" for k in schema.term_names)
        self.max_episode_seconds = _positive_seconds(
            self.task.max_episode_seconds if max_episode_seconds is None else max_episode_seconds)
        self.step_cap = _step_cap(max_episode_steps)
        self.TASK = np.zeros((n, len(schema.task_vars)))
        self.OBS = np.zeros((n, len(schema.obs)))
        self.TERMS = np.zeros((n, len(schema.terms)))
        self.METRICS = np.zeros((n, len(schema.metrics)))
        self.CODE = np.zeros(n, dtype=np.int64)
        self.SUCCESS = np.zeros(n, dtype=np.bool_)
        self.commands = np.zeros((n, 2))
        self._reward = np.zeros(n)
        self._terminated = np.zeros(n, dtype=np.bool_)
        self._truncated = np.zeros(n, dtype=np.bool_)
        self.wind_estimator = WindEstimator(n, self.dt) if air_data == "estimated" else None

    def _condition(self, wind_speed, turbulence_w20, domain_randomization):
        lo, hi = self.task.default_wind_speed if wind_speed is None else (float(v) for v in wind_speed)
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo <= hi):
            raise ValueError(f"wind_speed must be a range 0 <= low <= high in m/s, got {wind_speed!r}")
        return Condition((lo, hi), turbulence_range(turbulence_w20), validate_randomization(domain_randomization))

    @property
    def dt(self):
        """Seconds per environment step (the 50 Hz frame times frame_skip)."""
        return DT * self.sim.frame_skip

    @property
    def frame_skip(self):
        return self.sim.frame_skip

    @frame_skip.setter
    def frame_skip(self, value):
        self.sim.set_frame_skip(value)
        if self.wind_estimator is not None:
            self.wind_estimator.set_dt(self.dt)

    @property
    def time_limit_s(self):
        """The episode time limit in seconds: max_episode_seconds, or the step cap if shorter."""
        if self.step_cap is None:
            return self.max_episode_seconds
        return min(self.max_episode_seconds, self.step_cap * self.dt)

    @property
    def max_episode_steps(self):
        """Steps of this frame skip in an episode that reaches the time limit (what `env.spec` reports)."""
        return math.ceil(self.time_limit_s / self.dt - _TIME_EPS)

    # -- named access to the task's columns (rows of all sub-environments) --
    def task_var(self, name):
        return self.TASK[:, getattr(self.task.schema.T, name)]

    def metric(self, name):
        return self.METRICS[:, getattr(self.task.schema.M, name)]

    def task_values(self, i):
        """Row i's task variables as a dict."""
        return dict(zip((c.name for c in self.task.schema.task_vars), self.TASK[i].tolist(), strict=True))

    def target(self, i):
        """(north, east) of row i's target or zone centre, None for tasks without one."""
        T = self.task.schema.T
        return (self.TASK[i, T.target_north_m], self.TASK[i, T.target_east_m]) if hasattr(T, "target_north_m") \
            else None

    def reset_rows(self, rows, rngs):
        for i in rows:
            rng = rngs[i]
            # one condition draws nothing here; a mixture draws this episode's entry first
            c = self.conditions[0] if len(self.conditions) == 1 else self.conditions[rng.integers(len(self.conditions))]
            speed, direction = rng.uniform(*c.wind_speed), rng.uniform(-math.pi, math.pi)
            wind = (speed * math.cos(direction), speed * math.sin(direction), 0.0)
            lo, hi = c.turbulence_w20
            self.sim.W20[i] = rng.uniform(lo, hi) if lo < hi else lo   # a fixed intensity draws nothing
            self.task.reset_row(self.sim, self.TASK, i, rng, c.domain_randomization, wind)
        if self.wind_estimator is not None:
            restarted = np.zeros(self.n, dtype=bool)
            for i in rows:
                restarted[i] = True
                self.wind_estimator.restart(i)
            self.wind_estimator.update(self.sim.WT, restarted)
        self._evaluate()

    def _air(self):
        """Per row, the wind the observed air data are relative to (`air_data`)."""
        if self.wind_estimator is not None:
            return self.wind_estimator.estimate
        return self.sim.WT if self.air_data == "local" else self.sim.W

    def _evaluate(self):
        s = self.sim
        self.task.evaluate(s.X, s.B, self._air(), s.P, self.TASK, s.t, self.OBS, self.TERMS, self.METRICS, self.CODE,
                           self.SUCCESS)

    def step(self, actions, rngs, hold=None):
        """Advance all rows but those where the mask `hold` is True (they keep their state and
        draw no random numbers); returns (rewards, terminated, truncated)."""
        brakes_from_actions(actions, out=self.commands)
        active = None if hold is None else ~hold
        self.task.pre_step(self.sim, self.TASK, rngs, active)
        self.sim.advance(self.commands, rngs, active)
        if self.wind_estimator is not None:
            self.wind_estimator.update(self.sim.WT, active)
        self._evaluate()
        _step_outcome(self.TERMS, self._w, self.CODE, self.sim.t, self.time_limit_s, self._reward,
                      self._terminated, self._truncated)
        return self._reward.copy(), self._terminated.copy(), self._truncated.copy()

    def observations(self):
        return self.OBS.astype(np.float32)

    def info(self, i):
        """The info dict of row i: physical state, task metrics, weighted reward terms."""
        s = self.sim
        info = {"state": s.X[i].copy(), "brakes": s.B[i].copy(), "joint_force": s.FC[i].copy(),
                "wind": s.W[i].copy(), "time_s": float(s.t[i])}
        info.update(zip(self.task.schema.metric_names, self.METRICS[i].tolist(), strict=True))
        info.update(zip(self._term_keys, (self.TERMS[i] * self._w).tolist(), strict=True))
        if self.task.has_success:
            info["is_success"] = bool(self.SUCCESS[i])
        if self.CODE[i] != RUNNING:
            info["end_reason"] = END_REASONS[int(self.CODE[i])]
        return info

    def batch_info(self, rows=None):
        """The infos of `rows` (default all) in Gymnasium's vector layout: one array per key
        over all N rows with a boolean `_key` mask of the rows that carry it."""
        s, n = self.sim, self.n
        mask = np.zeros(n, dtype=bool)
        mask[slice(None) if rows is None else rows] = True
        info = {"state": s.X.copy(), "brakes": s.B.copy(), "joint_force": s.FC.copy(), "wind": s.W.copy(),
                "time_s": s.t.copy()}
        for name, column in zip(self.task.schema.metric_names, self.METRICS.T, strict=True):
            info[name] = column.copy()
        for key, column, w in zip(self._term_keys, self.TERMS.T, self._w, strict=True):
            info[key] = column * w
        if self.task.has_success:
            info["is_success"] = self.SUCCESS.copy()
        out = {}
        for key, value in info.items():
            out[key] = value
            out[f"_{key}"] = mask.copy()
        ended = mask & (self.CODE != RUNNING)
        if ended.any():
            reasons = np.full(n, None, dtype=object)
            for i in np.flatnonzero(ended):
                reasons[i] = END_REASONS[int(self.CODE[i])]
            out["end_reason"], out["_end_reason"] = reasons, ended
        return out
