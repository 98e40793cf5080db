"""Gymnasium environments on the 9-DOF parafoil-payload model (scalar and native vector).

One environment class per task (its docstring built from the task's schema) and
one native vector class per task; both step the batched `Engine`.
"""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from parafoil_env.envs.core import is_integer
from parafoil_env.envs.engine import Engine, check_actions
from parafoil_env.envs.tasks import HeadingTask, HeightLossTask, LandingTask

ACTION_SPACE = spaces.Box(-1.0, 1.0, (2,), np.float32)
RENDER_MODES = ["human", "rgb_array"]


def _seed(seed):
    """A seed as Gymnasium takes it: None or a Python int (numpy integers accepted)."""
    if isinstance(seed, np.integer):
        return int(seed)
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int)):
        raise TypeError(f"seed must be None or an integer, got {seed!r}")
    return seed


def _check_render_mode(render_mode):
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise ValueError(f"render_mode must be one of {RENDER_MODES}, got {render_mode!r}")
    return render_mode


class _EngineEnv:
    """What the scalar and the vector env share: the engine, the spec with the engine's
    time limit, and the renderer of sub-environment 0 (created on first use, released on close)."""

    @property
    def engine(self):
        return self._engine

    @property
    def spec(self):
        """The EnvSpec `gymnasium.make` / `make_vec` set, with `max_episode_steps` this env's
        own limit (max_episode_seconds at this frame skip)."""
        if self._spec is None:
            return None
        return dataclasses.replace(self._spec, max_episode_steps=self._engine.max_episode_steps)

    @spec.setter
    def spec(self, value):
        self._spec = value

    def _init_rendering(self, render_mode):
        self.render_mode = _check_render_mode(render_mode)
        self._renderer = None
        self._closed = False

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        if self._closed:
            raise RuntimeError("render() after close(): the environment's figure is released")
        return self._ensure_renderer().draw(self._engine)

    def _record(self, clear=False):
        if self.render_mode is not None and not self._closed:
            renderer = self._ensure_renderer()
            if clear:
                renderer.clear()
            renderer.record(self._engine)

    def _ensure_renderer(self):
        if self._renderer is None:
            from parafoil_env.envs.render import Renderer

            self._renderer = Renderer(self.render_mode)
        return self._renderer

    def close(self, **kwargs):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        self._closed = True


class ParafoilEnv(_EngineEnv, gym.Env):
    """Base class of the parafoil tasks; see the registered subclasses."""

    metadata = {"render_modes": RENDER_MODES, "render_fps": 25}
    task_class = None

    def __init__(self, render_mode=None, **kwargs):
        self._engine = Engine(self.task_class, 1, **kwargs)
        self._init_rendering(render_mode)
        self.action_space = ACTION_SPACE
        self.observation_space = self.task_class.observation_space()
        self._rngs = None
        self._spec = None

    def reset(self, *, seed=None, options=None):
        super().reset(seed=_seed(seed))
        self._rngs = [self.np_random]
        self._engine.reset_rows([0], self._rngs)
        self._record(clear=True)
        return self._engine.observations()[0], self._engine.info(0)

    def step(self, action):
        if self._rngs is None:
            raise RuntimeError("call reset() before step()")
        rewards, terminated, truncated = self._engine.step(check_actions(action, 1), self._rngs)
        info = self._engine.info(0)
        self._record()
        if self.render_mode == "human":
            self.render()
        return (self._engine.observations()[0], float(rewards[0]), bool(terminated[0]), bool(truncated[0]), info)


def env_docstring(task):
    """The Gymnasium-style docstring of a task's environment, tables from its schema."""
    s = task.schema
    return task.doc + f"""
    ## Rewards
    The reward is the weighted sum of these terms (`reward_weights` {{term: weight}}):

{s.column_table("terms")}

    ## Action Space
    `Box(-1, 1, (2,), float32)`: action[0] maps to the symmetric brake command
    delta_s = (a0 + 1) / 2 in [0, 1], action[1] to the asymmetric brake command
    delta_a = 0.24 a1 in [-0.24, 0.24] (positive: right brake, right turn).
    Actions outside the box are clipped; non-finite actions raise ValueError.
    An actuator sits between command and canopy: the brakes move at most full
    travel per `1 / brake_rate` seconds (default 1 s, the paper's ramps;
    `brake_rate=None` switches the limit off).

    ## Observation Space
    `Box(-5, 5, ({len(s.obs)},), float32)`, every entry scaled to about [-1, 1] and clipped to +/-5:

{s.obs_table()}

    ## Arguments
    `frame_skip` (1): 50 Hz frames per step, the action held; `brake_rate` (1.0 / s);
    `wind_speed` (low, high) m/s, steady, random direction; `turbulence_w20` (0: off)
    Dryden intensity, wind speed at 20 ft in m/s, or a (low, high) range drawn per episode; `air_data`
    ("steady") what the observed airspeed, alpha_p and beta_p are relative to: "steady" the steady
    wind, "local" the local air, turbulence included (what an air-data probe reads), "estimated" the
    sensors' low-passed estimate of the steady wind (the analytic controllers'); `domain_randomization`
    {{"payload_mass": (lo, hi), "rigging_deg": (lo, hi), "lift_scale": (lo, hi),
    "drag_scale": (lo, hi)}} drawn per episode; `condition_mix` a list of dicts with those three
    keys, one drawn per episode, each as likely (instead of them); `reward_weights`; `params` a
    `ParafoilParams`; `max_episode_seconds` (the time limit, the same for every
    frame skip; default {task.max_episode_seconds:g} s); `max_episode_steps` (a cap in steps, as
    Gymnasium's TimeLimit); and the task's own keywords:
    {", ".join(f"`{k}` {v}" for k, v in task.defaults().items())}.

    ## Info
    `state` (the 18-state of the model), `brakes` (delta_s, delta_a), `joint_force`,
    `wind`, `time_s`, the task metrics below, `reward_<term>` (each weighted reward
    term; they sum to the reward), `end_reason` when terminated{", and `is_success`"
    " (True only on a successful final step)" if task.has_success else ""}.

{s.column_table("metrics")}

    Per-row task variables (`env.unwrapped.engine.task_var(name)`):

{s.column_table("task")}

    ## Version History
    * v0: initial version.
"""


class HeadingEnv(ParafoilEnv):
    task_class = HeadingTask
    __doc__ = env_docstring(HeadingTask)


class HeightLossEnv(ParafoilEnv):
    task_class = HeightLossTask
    __doc__ = env_docstring(HeightLossTask)


class LandingZoneEnv(ParafoilEnv):
    task_class = LandingTask
    __doc__ = env_docstring(LandingTask)


class ParafoilVectorEnv(_EngineEnv, VectorEnv):
    """Native vector environment: all sub-environments in one batched model call.

    Sub-environment i draws from its own generator, seeded `seed + i` as
    Gymnasium's SyncVectorEnv does, so it reproduces a scalar environment reset
    with that seed. `autoreset_mode` (Gymnasium's `AutoresetMode` or its name):
    NEXT_STEP (default, as Gymnasium): a finished sub-environment is reset by the
    next `step`, which ignores its action and returns its first observation with
    reward 0; SAME_STEP: reset within the step that ended it, the last observation
    and info in `info["final_obs"]` and `info["final_info"]` (masked by
    `info["_final_obs"]`, `info["_final_info"]`); DISABLED: reset finished
    sub-environments yourself with `reset(options={"reset_mask": mask})`.
    `info` has Gymnasium's vector layout: an array per key over the sub-environments
    and a boolean `_key` mask. `render()` draws sub-environment 0.
    """

    task_class = None

    def __init__(self, num_envs=8, autoreset_mode=AutoresetMode.NEXT_STEP, render_mode=None, **kwargs):
        if not (is_integer(num_envs) and num_envs >= 1):
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        try:
            self.autoreset_mode = AutoresetMode(autoreset_mode) if not isinstance(autoreset_mode, str) else \
                AutoresetMode[autoreset_mode.upper()]
        except (KeyError, ValueError):
            raise ValueError(f"autoreset_mode must be one of {[m.name for m in AutoresetMode]}, "
                             f"got {autoreset_mode!r}") from None
        self.metadata = {"autoreset_mode": self.autoreset_mode, "render_modes": RENDER_MODES, "render_fps": 25}
        self.num_envs = int(num_envs)
        self._engine = Engine(self.task_class, self.num_envs, **kwargs)
        self._init_rendering(render_mode)
        self.single_action_space = ACTION_SPACE
        self.single_observation_space = self.task_class.observation_space()
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._rngs = None
        self._spec = None
        self._seeds = (None,) * self.num_envs
        self._needs_reset = np.zeros(self.num_envs, dtype=bool)

    @property
    def np_random_seed(self):
        """The per-sub-environment seeds (a tuple, as SyncVectorEnv gives)."""
        return self._seeds

    def reset(self, *, seed=None, options=None):
        n = self.num_envs
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if mask is not None:
            mask = np.asarray(mask)
            if mask.shape != (n,) or mask.dtype != np.bool_ or not mask.any():
                raise ValueError(f"options['reset_mask'] must be a boolean array of shape ({n},) with at least "
                                 f"one True, got {mask!r}")
        if seed is not None or self._rngs is None:
            seed = _seed(seed) if seed is None or is_integer(seed) else [_seed(s) for s in seed]
            seeds = [seed + i for i in range(n)] if isinstance(seed, int) else (
                [None] * n if seed is None else list(seed))
            if len(seeds) != n:
                raise ValueError(f"need {n} seeds, got {len(seeds)}")
            pairs = [gym.utils.seeding.np_random(s) for s in seeds]
            rngs, new_seeds = [p[0] for p in pairs], tuple(p[1] for p in pairs)
            if mask is None or self._rngs is None:
                self._rngs, self._seeds = rngs, new_seeds
            else:
                self._rngs = [r if m else old for r, m, old in zip(rngs, mask, self._rngs, strict=True)]
                self._seeds = tuple(s if m else old for s, m, old in zip(new_seeds, mask, self._seeds, strict=True))
        rows = np.arange(n) if mask is None or self._rngs is None else np.flatnonzero(mask)
        self._engine.reset_rows(rows, self._rngs)
        self._needs_reset[rows] = False
        if 0 in rows:
            self._record(clear=True)
        return self._engine.observations(), self._engine.batch_info(rows)

    def step(self, actions):
        if self._rngs is None:
            raise RuntimeError("call reset() before step()")
        e = self._engine
        actions = check_actions(actions, self.num_envs)
        mode = self.autoreset_mode
        pending = np.flatnonzero(self._needs_reset)
        if pending.size and mode == AutoresetMode.DISABLED:
            raise RuntimeError(f"sub-environments {pending.tolist()} have ended; autoreset_mode is DISABLED: "
                               "reset them with reset(options={'reset_mask': mask})")
        hold = None
        if pending.size:                      # NEXT_STEP: for these, this step is the reset
            e.reset_rows(pending, self._rngs)
            hold = self._needs_reset
        rewards, terminated, truncated = e.step(actions, self._rngs, hold=hold)
        if pending.size:
            rewards[pending] = 0.0
            terminated[pending] = truncated[pending] = False
        done = terminated | truncated
        obs = e.observations()
        info = e.batch_info()
        if mode == AutoresetMode.SAME_STEP and done.any():
            ended = np.flatnonzero(done)
            final_obs = np.full(self.num_envs, None, dtype=object)
            for i in ended:
                final_obs[i] = obs[i].copy()
            final_info = e.batch_info(ended)
            e.reset_rows(ended, self._rngs)
            obs = e.observations()
            info = e.batch_info()
            info.update(final_obs=final_obs, _final_obs=done.copy(), final_info=final_info, _final_info=done.copy())
        else:
            self._needs_reset = done.copy()
        if 0 in pending or (mode == AutoresetMode.SAME_STEP and done[0]):
            self._record(clear=True)
        else:
            self._record()
        return obs, rewards.astype(np.float64), terminated, truncated, info


class HeadingVectorEnv(ParafoilVectorEnv):
    __doc__ = ParafoilVectorEnv.__doc__
    task_class = HeadingTask


class HeightLossVectorEnv(ParafoilVectorEnv):
    __doc__ = ParafoilVectorEnv.__doc__
    task_class = HeightLossTask


class LandingZoneVectorEnv(ParafoilVectorEnv):
    __doc__ = ParafoilVectorEnv.__doc__
    task_class = LandingTask
