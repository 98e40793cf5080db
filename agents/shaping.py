"""Training-only reward shaping an agent adds to its task's reward (the environment is unchanged).

`action_rate_penalty: w` in a hyperparameter file subtracts, each step, w times how far the agent's
action moved since its previous one (half the L1 distance in the [-1, 1] action box: 1 for a full
swing of one brake channel). A smooth command costs little; a policy that chatters between brake
commands pays for every swing. Applied to the training environments only: evaluations (the
EvalCallback's curves and best model, the benchmark) score the task's own reward.
"""

from __future__ import annotations

import numpy as np

from agents.vec_wrapper import PicklableVecEnvWrapper


class ActionRatePenalty(PicklableVecEnvWrapper):
    """`ActionRatePenalty(venv, weight)`: reward - weight * |a_t - a_(t-1)|_1 / 2, actions clipped to
    the box as the environment applies them; nothing on an episode's first step."""

    def __init__(self, venv, weight):
        if not (np.isfinite(weight) and weight >= 0):
            raise ValueError(f"action_rate_penalty must be a finite weight >= 0, got {weight!r}")
        super().__init__(venv)
        self.weight = float(weight)
        self._previous = np.full((venv.num_envs, *venv.action_space.shape), np.nan)
        self._actions = self._previous.copy()

    def reset(self):
        self._previous[:] = np.nan
        return self.venv.reset()

    def step_async(self, actions):
        self._actions = np.clip(np.asarray(actions, dtype=np.float64), -1.0, 1.0).reshape(self._previous.shape)
        self.venv.step_async(actions)

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        change = np.abs(self._actions - self._previous).sum(axis=1) / 2.0
        penalty = self.weight * np.nan_to_num(change, nan=0.0)
        self._previous = self._actions.copy()
        self._previous[np.asarray(dones, dtype=bool)] = np.nan       # the next episode has begun there
        return obs, (rewards - penalty).astype(rewards.dtype), dones, infos
