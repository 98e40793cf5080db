"""Stable-Baselines3 `VecEnv` over the native batched engine (SB3 trains on it directly).

Same-step autoreset as SB3 expects: a finished sub-environment's last
observation is `infos[i]["terminal_observation"]`, and `TimeLimit.truncated`
marks truncation. Sub-environment i is seeded `seed + i`. The time limit is the
engine's, as for `gymnasium.make` and `make_vec`.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from parafoil_env.envs.engine import Engine, check_actions
from parafoil_env.envs.env import ACTION_SPACE
from parafoil_env.envs.tasks import task_for

SETTABLE = ("frame_skip",)


class ParafoilSB3VecEnv(VecEnv):
    """`ParafoilSB3VecEnv("Parafoil9DOF-Heading-v0", num_envs=16, frame_skip=5)`."""

    def __init__(self, env_id, num_envs=8, reset_seed=None, **kwargs):
        """`reset_seed`: if given, every `reset()` re-seeds sub-environment i with
        reset_seed + i (a fixed evaluation set); otherwise `seed()` applies once."""
        task = task_for(env_id)
        self.env_id = task.env_id
        self.engine = Engine(task, num_envs, **kwargs)
        self.render_mode = None
        super().__init__(num_envs, task.observation_space(), ACTION_SPACE)
        self._rngs = [gym.utils.seeding.np_random(None)[0] for _ in range(num_envs)]
        self._actions = np.zeros((num_envs, 2))
        self.reset_seed = reset_seed

    def reset(self):
        if self.reset_seed is not None:
            self._seeds = [self.reset_seed + i for i in range(self.num_envs)]
        seeds = self._seeds if self._seeds else [None] * self.num_envs
        if any(s is not None for s in seeds):
            self._rngs = [gym.utils.seeding.np_random(s)[0] for s in seeds]
        self._reset_seeds()
        self.engine.reset_rows(range(self.num_envs), self._rngs)
        self._reset_options()
        return self.engine.observations()

    def step_async(self, actions):
        self._actions = check_actions(actions, self.num_envs)

    def step_wait(self):
        rewards, terminated, truncated = self.engine.step(self._actions, self._rngs)
        done = terminated | truncated
        obs = self.engine.observations()
        infos = [self.engine.info(i) for i in range(self.num_envs)]
        finished = np.flatnonzero(done)
        for i in finished:
            infos[i]["terminal_observation"] = obs[i].copy()
            infos[i]["TimeLimit.truncated"] = bool(truncated[i])
        if finished.size:
            self.engine.reset_rows(finished, self._rngs)
            obs = self.engine.observations()
        return obs, rewards.astype(np.float32), done, infos

    def close(self):
        pass

    def get_attr(self, attr_name, indices=None):
        owner = self.engine if hasattr(self.engine, attr_name) else self
        return [getattr(owner, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name, value, indices=None):
        """Only `frame_skip` can change (for all sub-environments: they share one engine)."""
        if attr_name not in SETTABLE:
            raise AttributeError(f"ParafoilSB3VecEnv cannot set {attr_name!r}; settable: {SETTABLE}")
        if indices is not None and sorted(self._get_indices(indices)) != list(range(self.num_envs)):
            raise ValueError(f"{attr_name} is shared by all sub-environments; set it without indices")
        setattr(self.engine, attr_name, value)

    def env_method(self, method_name, *args, indices=None, **kwargs):
        raise NotImplementedError("the sub-environments of ParafoilSB3VecEnv share one engine; "
                                  "call methods on .engine")

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False] * len(self._get_indices(indices))
