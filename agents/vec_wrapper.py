"""The base of the agents' SB3 vector-env wrappers: picklable by a checkpoint, appending observation entries."""

from __future__ import annotations

import inspect

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnvWrapper


class PicklableVecEnvWrapper(VecEnvWrapper):
    """SB3's `VecEnvWrapper` keeps its class's members (a mappingproxy among them) for attribute
    lookup, which pickle refuses; a checkpoint pickles the wrapped environments with their state
    (`agents.training.save_checkpoint`), so they are left out when pickled and rebuilt when loaded."""

    def __getstate__(self):
        return {k: v for k, v in self.__dict__.items() if k != "class_attributes"}

    def __setstate__(self, state):
        self.__dict__.update(state)
        self.class_attributes = dict(inspect.getmembers(self.__class__))


def appended_box(space, bound):
    """The Box `space` with len(bound) entries in [-bound, bound] appended."""
    bound = np.asarray(bound, dtype=np.float32)
    return spaces.Box(np.concatenate([space.low, -bound]), np.concatenate([space.high, bound]), dtype=np.float32)


class AppendingVecEnvWrapper(PicklableVecEnvWrapper):
    """A wrapper that appends entries to the observations: `append(obs)` maps a batch of the wrapped
    env's observations to the longer ones, `append_terminal(obs, row)` the terminal observation of row
    `row` (the next episode has begun there; called before `append` on the step's observations;
    default: `append` on that row)."""

    def append(self, obs):
        raise NotImplementedError

    def append_terminal(self, obs, row):
        return self.append(obs[None])[0]

    def reset(self):
        return self.append(self.venv.reset())

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = self.append_terminal(infos[i]["terminal_observation"], i)
        return self.append(obs), rewards, dones, infos
