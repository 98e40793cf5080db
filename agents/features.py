"""Observation features an agent computes from its task's observation (the environment is unchanged).

A run's `features` (a hyperparameter-file key, e.g. `features: [touchdown]`) are appended to every
observation, in training (`FeatureVecEnv`, under the normalisation) and in evaluation
(`agents.evaluation.SB3Controller`), so that a saved agent always sees the inputs it was trained on.
Each feature is a function of one task's observation rows, read by name from its schema, except
the two that remember, any task's: `previous_action`, the agent's own action at the previous step
(clipped to the action box as the environment applies it; zeros before an episode's first action), which
makes the action-rate penalty (`agents.shaping`) a function of what the agent observes; and
`previous_observation`, the observation of the previous step as it reaches the features (the current one at
an episode's first step), a two-frame stack that lets the agent see how its observation moves (the turn's
acceleration, a gust's push) as rl-zoo3's `frame_stack: 2` would, inside the normalisation.
"""

from __future__ import annotations

import numpy as np

from agents.vec_wrapper import AppendingVecEnvWrapper, appended_box
from parafoil_env.envs import task_for
from parafoil_env.envs.schema import OBS_BOUND

TOUCHDOWN_SCALE_M = 200.0


def observed(obs, schema, name):
    """The physical value of the observation row `name` (its scaling undone; clipped rows stay clipped)."""
    k = getattr(schema.O, name)
    return obs[:, k].astype(np.float64) * schema.obs_scale[k] + schema.obs_offset[k]


def touchdown(obs, schema):
    """The target seen from the predicted touchdown point, the point where the joint would reach the
    ground holding its ground velocity and sink rate (at least 0.5 m/s), as the landing task's `glide`
    term predicts it: (forward, right) in the heading frame / 200 m, clipped as observations are."""
    forward, right, height, ground_forward, ground_right, sink = (observed(obs, schema, name) for name in (
        "target_forward", "target_right", "height", "ground_forward", "ground_right", "sink_rate"))
    t_go = np.maximum(height, 0.0) / np.maximum(sink, 0.5)
    offset = np.stack([forward - ground_forward * t_go, right - ground_right * t_go], axis=1)
    return np.clip(offset / TOUCHDOWN_SCALE_M, -OBS_BOUND, OBS_BOUND)


PREVIOUS_ACTION = "previous_action"
PREVIOUS_OBSERVATION = "previous_observation"

# name: (the task whose observation it reads, None: any; function of (obs, schema), None: remembered;
# number of entries, None: as many as the observation's)
FEATURES = {"touchdown": ("landing_zone", touchdown, 2), PREVIOUS_ACTION: (None, None, 2),
            PREVIOUS_OBSERVATION: (None, None, None)}


class Features:
    """`Features(env_id, names)(obs)`: a batch of the task's observations (the first columns of `obs`;
    a residual agent's reference action may follow) with the named features appended."""

    def __init__(self, env_id, names=()):
        task = task_for(env_id)
        self.names = tuple(names)
        for name in self.names:
            if name not in FEATURES:
                raise ValueError(f"unknown observation feature {name!r}; choose from {sorted(FEATURES)}")
            if FEATURES[name][0] not in (None, task.name):
                raise ValueError(f"feature {name!r} reads the {FEATURES[name][0]} task's observation, "
                                 f"not {env_id}'s")
        self.env_id = env_id

    @property
    def schema(self):
        return task_for(self.env_id).schema      # looked up, not stored: a checkpoint pickles the env

    def __bool__(self):
        return bool(self.names)

    def __call__(self, obs, previous_action=None, previous_observation=None):
        """`previous_action` (a batch of actions) and `previous_observation` (a batch shaped as `obs`) are
        required when the features include them."""
        obs = np.atleast_2d(obs)
        remembered = {PREVIOUS_ACTION: previous_action, PREVIOUS_OBSERVATION: previous_observation}
        for name, value in remembered.items():
            if name in self.names and value is None:
                raise ValueError(f"the {name!r} feature needs the agent's {name.replace('_', ' ')}s")
        if PREVIOUS_OBSERVATION in self.names and np.shape(previous_observation) != obs.shape:
            raise ValueError(f"previous observations shaped {np.shape(previous_observation)}, not {obs.shape}")
        extra = [np.clip(np.atleast_2d(previous_action), -1.0, 1.0) if name == PREVIOUS_ACTION
                 else np.asarray(previous_observation) if name == PREVIOUS_OBSERVATION
                 else FEATURES[name][1](obs, self.schema) for name in self.names]
        return np.concatenate([obs, *extra], axis=1).astype(np.float32)

    def space(self, space):
        """`space` (a Box) with the features' entries appended, each within +/- OBS_BOUND (the previous
        observation within the observation's own bounds)."""
        own = np.maximum(np.abs(space.low), np.abs(space.high))
        bound = [own if FEATURES[name][2] is None else np.full(FEATURES[name][2], OBS_BOUND) for name in self.names]
        return appended_box(space, np.concatenate([np.zeros(0), *bound]))


class FeatureVecEnv(AppendingVecEnvWrapper):
    """`FeatureVecEnv(venv, Features(env_id, names))`: the vector env with the features appended to
    its observations (terminal observations included: their previous action and observation are the
    episode's last)."""

    def __init__(self, venv, features):
        super().__init__(venv, observation_space=features.space(venv.observation_space))
        self.features = features
        self._previous = np.zeros((venv.num_envs, *venv.action_space.shape), dtype=np.float32)
        self._previous_obs = np.zeros((venv.num_envs, *venv.observation_space.shape), dtype=np.float32)
        self._starting = np.ones(venv.num_envs, dtype=bool)      # rows whose next observation begins an episode

    def reset(self):
        self._previous[:] = 0.0
        self._starting[:] = True
        return super().reset()

    def step_async(self, actions):
        self._previous = np.clip(np.asarray(actions, dtype=np.float32).reshape(self._previous.shape), -1.0, 1.0)
        self.venv.step_async(actions)

    def append(self, obs):
        self._previous_obs[self._starting] = obs[self._starting]
        self._starting[:] = False
        appended = self.features(obs, self._previous, self._previous_obs)
        self._previous_obs[:] = obs
        return appended

    def append_terminal(self, obs, row):
        terminal = self.features(obs[None], self._previous[row:row + 1], self._previous_obs[row:row + 1])[0]
        self._previous[row] = 0.0                 # the row's next episode has begun
        self._starting[row] = True
        return terminal
