"""Hybrids: an RL policy combined with the analytic controllers.

Residual (`<algo>_residual`): the agent sees the environment's observation and the reference's action
(two more entries), and its action, times `scale`, is added to the reference's (then clipped to the
action box), so that an untrained agent (action about 0) flies the reference. The reference is the task's
(`evaluation.REFERENCES`), or with `on` one of the task's stronger analytic laws (`evaluation.STRONGER`).
Training wraps the SB3 vector env in `ResidualVecEnv`; evaluation wraps the trained model in
`ResidualController`.

Yaw rate (`<algo>_yawrate`): the agent is the outer loop of NDI (AIAA 2006-6130, Sec. VI): its action
is the symmetric brake (the environment's units) and a yaw-rate command, its second entry times
`yaw_rate_max` (rad/s), which NDI's inner loop (`baselines.policies.YawRateInnerLoop`) turns into the
asymmetric brake. `YawRateVecEnv` for training, `YawRateController` for evaluation.
"""

from __future__ import annotations

import numpy as np

from agents.evaluation import REFERENCES, STRONGER, SB3Controller
from agents.vec_wrapper import AppendingVecEnvWrapper, PicklableVecEnvWrapper, appended_box
from baselines.policies import YawRateInnerLoop
from parafoil_env.envs import task_for
from parafoil_env.envs.engine import brakes_from_actions


def reference_factory(env_id, on=None):
    """The task's reference controller factory (`evaluation.REFERENCES`), or with `on` that of the task's
    stronger analytic law of that name (`evaluation.STRONGER`)."""
    task = task_for(env_id).name
    if on is None:
        return REFERENCES[task][1]
    if on not in STRONGER.get(task, {}):
        raise ValueError(f"{on!r} is none of the stronger analytic laws of {env_id}: {sorted(STRONGER.get(task, {}))}")
    return STRONGER[task][on]


def combine(reference_action, residual, scale):
    return np.clip(reference_action + scale * np.asarray(residual, dtype=np.float64), -1.0, 1.0).astype(np.float32)


class ResidualVecEnv(AppendingVecEnvWrapper):
    """`ResidualVecEnv(ParafoilSB3VecEnv(env_id, ...), scale, on=None)`: the reference acts, the agent
    adds `scale` times its action. The reference reads the engine (it is bound to `venv`) once
    per step, after the step, as it does when it flies alone. A terminal observation (the next
    episode has begun in that row) carries a zero reference action."""

    def __init__(self, venv, scale, on=None):
        if not scale > 0:
            raise ValueError(f"residual scale must be positive, got {scale!r}")
        super().__init__(venv, observation_space=appended_box(venv.observation_space, np.ones(2)))
        self.reference = reference_factory(venv.env_id, on)(venv)
        self.scale = float(scale)
        self._reference_action = np.zeros((venv.num_envs, 2), dtype=np.float32)

    def append(self, obs):
        self._reference_action, _ = self.reference.predict(obs)
        return np.concatenate([obs, self._reference_action], axis=1).astype(np.float32)

    def append_terminal(self, obs, row):
        return np.concatenate([obs, np.zeros(2, dtype=np.float32)])

    def step_async(self, actions):
        self.venv.step_async(combine(self._reference_action, actions, self.scale))


class ResidualController:
    """A trained residual agent on top of the reference controller bound to `env`."""

    def __init__(self, env, algo, model_path, vecnormalize_path, scale, env_id, features=None, on=None):
        self.reference = reference_factory(env_id, on)(env)
        self.agent = SB3Controller(algo, model_path, vecnormalize_path, features)
        self.scale = scale

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        reference, _ = self.reference.predict(observation)
        obs = np.concatenate([np.atleast_2d(observation), np.atleast_2d(reference)], axis=1).astype(np.float32)
        residual, _ = self.agent.predict(obs, episode_start=episode_start, deterministic=deterministic)
        action = combine(np.atleast_2d(reference), residual, self.scale)
        return (action[0] if np.ndim(observation) == 1 else action), state


def inner_loop_actions(inner, actions, yaw_rate_max):
    """The environment's actions for a batch of yaw-rate hybrid actions (delta_s, r_cmd / yaw_rate_max)."""
    a = np.clip(np.atleast_2d(np.asarray(actions, dtype=np.float64)), -1.0, 1.0)
    inner.commands[:, 0] = brakes_from_actions(a)[:, 0]
    inner.commands[:, 1] = a[:, 1] * yaw_rate_max
    return inner.predict(a)[0]


class YawRateVecEnv(PicklableVecEnvWrapper):
    """`YawRateVecEnv(ParafoilSB3VecEnv(env_id, ...), yaw_rate_max)`: the agent commands the symmetric
    brake and a yaw rate, NDI's inner loop (bound to `venv`, reading the engine when the action
    arrives) the asymmetric brake."""

    def __init__(self, venv, yaw_rate_max):
        if not yaw_rate_max > 0:
            raise ValueError(f"yaw_rate_max must be positive, got {yaw_rate_max!r}")
        super().__init__(venv)
        self.inner = YawRateInnerLoop(venv)
        self.yaw_rate_max = float(yaw_rate_max)

    def reset(self):
        return self.venv.reset()

    def step_async(self, actions):
        self.venv.step_async(inner_loop_actions(self.inner, actions, self.yaw_rate_max))

    def step_wait(self):
        return self.venv.step_wait()


class YawRateController:
    """A trained yaw-rate hybrid agent flying through NDI's inner loop bound to `env`."""

    def __init__(self, env, algo, model_path, vecnormalize_path, yaw_rate_max, features=None):
        self.inner = YawRateInnerLoop(env)
        self.agent = SB3Controller(algo, model_path, vecnormalize_path, features)
        self.yaw_rate_max = yaw_rate_max

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        commands, _ = self.agent.predict(np.atleast_2d(observation), episode_start=episode_start,
                                         deterministic=deterministic)
        action = inner_loop_actions(self.inner, commands, self.yaw_rate_max)
        return (action[0] if np.ndim(observation) == 1 else action), state
