"""One task on a batch of parafoils: actions in, observations, rewards and infos out.

Shared by the scalar environment (N = 1), the Gymnasium vector environment and
the Stable-Baselines3 adapter, so that all three step the same code.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from parafoil_env.envs.core import DT, Simulator, validate_randomization
from parafoil_env.envs.tasks import END_REASONS, RUNNING, TASKS
from parafoil_env.model import DELTA_A_MAX

DEFAULT_WIND = {"heading": (0.0, 0.0), "height_loss": (0.0, 0.0), "landing_zone": (0.0, 5.0)}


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


@njit(cache=True)
def _step_outcome(TERMS, w, CODE, t, t_max, REWARD, TERMINATED, TRUNCATED):
    """Weighted reward, terminated (an end code) and truncated (time limit) per row."""
    for i in range(TERMS.shape[0]):
        r = 0.0
        for j in range(TERMS.shape[1]):
            r += TERMS[i, j] * w[j]
        REWARD[i] = r
        TERMINATED[i] = CODE[i] != RUNNING
        TRUNCATED[i] = not TERMINATED[i] and t[i] >= t_max - 1e-9


class Engine:
    """A task, its simulator and its reward weights for N parafoils."""

    # action a in [-1, 1]^2 -> (delta_s, delta_a) = ((a0 + 1) / 2, 0.24 a1)
    _ACTION_OFFSET = np.array([1.0, 0.0])
    _ACTION_SCALE = np.array([0.5, DELTA_A_MAX])

    def __init__(self, task_name, n, frame_skip=1, brake_rate=1.0, wind_speed=None, turbulence_w20=0.0,
                 domain_randomization=None, reward_weights=None, params=None, max_episode_seconds=None,
                 **task_options):
        self.task = TASKS[task_name](**task_options)
        self.n = n
        self.sim = Simulator(n, params=params, frame_skip=frame_skip, brake_rate=brake_rate,
                             turbulence_w20=turbulence_w20)
        self.randomization = validate_randomization(domain_randomization)
        lo, hi = DEFAULT_WIND[task_name] if wind_speed is None else (float(v) for v in wind_speed)
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo <= hi):
            raise ValueError(f"wind_speed must be a range 0 <= low <= high in m/s, got {wind_speed!r}")
        self.wind_speed = (lo, hi)
        weights = dict(self.task.default_weights)
        for key, value in (reward_weights or {}).items():
            if key not in weights:
                raise ValueError(f"unknown reward term {key!r} for {task_name}; terms: {tuple(weights)}")
            weights[key] = float(value)
        self.weights = weights
        self._w = np.array([weights[k] for k in self.task.term_names])
        self._term_keys = tuple(f"reward_{k}" for k in self.task.term_names)
        self.max_episode_seconds = float(max_episode_seconds or self.task.max_episode_seconds)
        self.TASK = np.zeros((n, self.task.n_task))
        self.OBS = np.zeros((n, self.task.obs_dim))
        self.TERMS = np.zeros((n, len(self.task.term_names)))
        self.METRICS = np.zeros((n, len(self.task.metric_names)))
        self.CODE = np.zeros(n, dtype=np.int64)
        self.SUCCESS = np.zeros(n, dtype=np.bool_)
        self.commands = np.zeros((n, 2))
        self._reward = np.zeros(n)
        self._terminated = np.zeros(n, dtype=np.bool_)
        self._truncated = np.zeros(n, dtype=np.bool_)

    @property
    def dt(self):
        return DT * self.sim.frame_skip

    def reset_rows(self, rows, rngs):
        for i in rows:
            rng = rngs[i]
            speed, direction = rng.uniform(*self.wind_speed), rng.uniform(-math.pi, math.pi)
            wind = (speed * math.cos(direction), speed * math.sin(direction), 0.0)
            self.task.reset_row(self.sim, self.TASK, i, rng, self.randomization, wind)
        self._evaluate()

    def _evaluate(self):
        s = self.sim
        self.task.evaluate(s.X, s.B, s.W, s.P, self.TASK, s.t, self.OBS, self.TERMS, self.METRICS, self.CODE,
                           self.SUCCESS)

    def step(self, actions, rngs):
        """Advance all rows; returns (rewards, terminated, truncated)."""
        np.multiply(actions + self._ACTION_OFFSET, self._ACTION_SCALE, out=self.commands)
        self.task.pre_step(self.sim, self.TASK, rngs)
        self.sim.advance(self.commands, rngs)
        self._evaluate()
        _step_outcome(self.TERMS, self._w, self.CODE, self.sim.t, self.max_episode_seconds, self._reward,
                      self._terminated, self._truncated)
        return self._reward.copy(), self._terminated.copy(), self._truncated.copy()

    def observations(self):
        return self.OBS.astype(np.float32)

    def info(self, i):
        """The info dict of row i: physical state, task metrics, weighted reward terms."""
        s = self.sim
        info = {"state": s.X[i].copy(), "brakes": s.B[i].copy(), "joint_force": s.FC[i].copy(),
                "wind": s.W[i].copy(), "time_s": float(s.t[i])}
        info.update(zip(self.task.metric_names, self.METRICS[i].tolist(), strict=True))
        info.update(zip(self._term_keys, (self.TERMS[i] * self._w).tolist(), strict=True))
        if self.task.name != "heading":
            info["is_success"] = bool(self.SUCCESS[i])
        if self.CODE[i] != RUNNING:
            info["end_reason"] = END_REASONS[int(self.CODE[i])]
        return info
