"""The base of the agents' SB3 vector-env wrappers: one that a checkpoint can pickle."""

from __future__ import annotations

import inspect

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
