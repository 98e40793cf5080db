"""Gymnasium environments on the 9-DOF parafoil-payload model (scalar and native vector)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from parafoil_env.envs.engine import Engine, check_actions
from parafoil_env.envs.tasks import COMMON_OBS, OBS_BOUND, TASKS

ACTION_SPACE = spaces.Box(-1.0, 1.0, (2,), np.float32)


def _obs_space(task):
    return spaces.Box(-OBS_BOUND, OBS_BOUND, (task.obs_dim,), np.float32)


def _obs_table(task_name):
    rows = COMMON_OBS + TASKS[task_name].obs_rows
    return "\n".join(f"    | {i} | {expr} | {meaning} |" for i, (expr, meaning) in enumerate(rows))


class ParafoilEnv(gym.Env):
    """Base class of the parafoil tasks; see the registered subclasses."""

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 25}
    task_name = ""

    def __init__(self, render_mode=None, **kwargs):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.render_mode = render_mode
        self._engine = Engine(self.task_name, 1, **kwargs)
        self.action_space = ACTION_SPACE
        self.observation_space = _obs_space(self._engine.task)
        self._renderer = None
        self._rngs = None

    @property
    def engine(self):
        return self._engine

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._rngs = [self.np_random]
        self._engine.reset_rows([0], self._rngs)
        if self.render_mode is not None:
            self._ensure_renderer().clear()
            self._renderer.record(self._engine)
        return self._engine.observations()[0], self._engine.info(0)

    def step(self, action):
        if self._rngs is None:
            raise RuntimeError("call reset() before step()")
        rewards, terminated, truncated = self._engine.step(check_actions(action, 1), self._rngs)
        info = self._engine.info(0)
        if self._renderer is not None:
            self._renderer.record(self._engine)
        if self.render_mode == "human":
            self.render()
        return (self._engine.observations()[0], float(rewards[0]), bool(terminated[0]), bool(truncated[0]), info)

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        return self._ensure_renderer().draw(self._engine)

    def _ensure_renderer(self):
        if self._renderer is None:
            from parafoil_env.envs.render import Renderer

            self._renderer = Renderer(self.render_mode)
            self._renderer.record(self._engine)
        return self._renderer

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


_COMMON_DOC = """
    ## Action Space
    `Box(-1, 1, (2,), float32)`: action[0] maps to the symmetric brake command
    delta_s = (a0 + 1) / 2 in [0, 1], action[1] to the asymmetric brake command
    delta_a = 0.24 a1 in [-0.24, 0.24] (positive: right brake, right turn).
    Actions outside the box are clipped; non-finite actions raise ValueError.
    An actuator sits between command and canopy: the brakes move at most full
    travel per `1 / brake_rate` seconds (default 1 s, the paper's ramps;
    `brake_rate=None` switches the limit off).

    ## Observation Space
    `Box(-5, 5, (n,), float32)`, every entry scaled to about [-1, 1] and clipped to +/-5:

    | index | observation | meaning |
    |---|---|---|
{table}

    ## Arguments
    `frame_skip` (1): 50 Hz frames per step, the action held; `brake_rate` (1.0 / s);
    `wind_speed` (low, high) m/s, steady, random direction; `turbulence_w20` (0: off)
    Dryden intensity, wind speed at 20 ft in m/s; `domain_randomization`
    {{"payload_mass": (lo, hi), "rigging_deg": (lo, hi), "lift_scale": (lo, hi),
    "drag_scale": (lo, hi)}} drawn per episode; `reward_weights` {{term: weight}};
    `params` a `ParafoilParams`; `max_episode_seconds`; and the task's own ranges below.

    ## Info
    `state` (the 18-state of the model), `brakes` (delta_s, delta_a), `joint_force`,
    `wind`, `time_s`, the task metrics, `reward_<term>` (each weighted reward
    term; they sum to the reward), `end_reason` when terminated, and
    `is_success` (tasks with success; True only on a successful final step).

    ## Version History
    * v0: initial version.
"""


class HeadingEnv(ParafoilEnv):
    __doc__ = """Track a sequence of heading commands (the paper's Fig. 14).

    ## Description
    The 9-DOF parafoil-payload model of Prakash and Ananthkrishnan (AIAA 2006-6130)
    at rigging 9 deg, stepped at 50 Hz. The commanded heading jumps by a random
    amount in [-180, 180] deg every 15-30 s; the agent turns with the brakes.

    ## Rewards
    Per step: `heading` = -|psi_cmd - psi_p| / pi (weight 1) and `effort` =
    -|delta_a| / 0.24 (weight 0.05).

    ## Starting State
    The trimmed zero-brake glide at 1000 m (`start_height` range), random heading;
    the first command is a random jump from it.

    ## Episode End
    Truncated at 150 s (`max_episode_seconds`; 7500 steps at frame_skip 1).
    Terminated on touchdown or a diverged state (non-finite, pitch beyond 80 deg,
    airspeed above 60 m/s or a rate above 10 rad/s: `info["end_reason"]`).
    Task keywords: `start_height`, `command_interval` (15, 30) s, `command_step_deg` (-180, 180).
    """ + _COMMON_DOC.format(table=_obs_table("heading"))
    task_name = "heading"


class HeightLossEnv(ParafoilEnv):
    __doc__ = """Lose excess height over the landing zone (the paper's height-loss turn, Sec. V).

    ## Description
    Arrive over the zone with 500-700 m of height and come down to 100 m as fast
    as possible while staying within 100 m (horizontally) of its centre.

    ## Rewards
    Per step: `descent` = sink rate / 6 m/s (weight 1); `outside` = -(distance -
    radius) / radius beyond the radius (weight 1); at the end `terminal` = +1 on
    success, -1 otherwise (weight 50).

    ## Starting State
    Trimmed zero-brake glide, height in `start_height` (500, 700) m, 0-50 m
    (`start_offset`) from the centre, random heading.

    ## Episode End
    Terminated when the target height (`target_height` 100 m) is reached (success if
    within `radius` 100 m of the centre), when farther than `region_radius` (300 m),
    or on a diverged state; truncated at 200 s.
    """ + _COMMON_DOC.format(table=_obs_table("height_loss"))
    task_name = "height_loss"


class LandingZoneEnv(ParafoilEnv):
    __doc__ = """Land on a target from a release point, in wind, with a low touchdown speed.

    ## Description
    Released 300-600 m high and 200-800 m from the target in a random direction,
    with steady wind of 0-5 m/s from any direction (`wind_speed`) and optional
    Dryden turbulence (`turbulence_w20`). Touchdown is when the payload's CG
    reaches the ground; a flare with the symmetric brake lowers its speed.

    ## Rewards
    Per step `progress` = reduction of the horizontal distance / 10 m (weight 1);
    at touchdown `miss` = -distance / success radius (weight 10) and
    `touchdown_speed` = -|payload velocity| / 5 m/s (weight 5). Leaving the region
    (3 km) or diverging gives `miss` = -3000 m / success radius.

    ## Starting State
    Trimmed zero-brake glide in the air mass, random heading; `start_height`
    (300, 600) m, `start_distance` (200, 800) m.

    ## Episode End
    Terminated at touchdown (success when within `success_radius` 50 m), beyond
    3 km or on a diverged state; truncated at 300 s.
    """ + _COMMON_DOC.format(table=_obs_table("landing_zone"))
    task_name = "landing_zone"


ENV_CLASSES = {cls.task_name: cls for cls in (HeadingEnv, HeightLossEnv, LandingZoneEnv)}


class ParafoilVectorEnv(VectorEnv):
    """Native vector environment: all sub-environments in one batched model call.

    Sub-environment i draws from its own generator, seeded `seed + i` as
    Gymnasium's SyncVectorEnv does, so it reproduces a scalar environment reset
    with that seed. Autoreset is same-step: a finished sub-environment is reset
    within `step`; its last observation and info are in `info["final_obs"]` and
    `info["final_info"]` (masked by `info["_final_obs"]`).
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(self, task_name, num_envs=8, **kwargs):
        kwargs.pop("render_mode", None)
        self.num_envs = int(num_envs)
        if self.num_envs < 1:
            raise ValueError(f"num_envs must be positive, got {num_envs!r}")
        self._engine = Engine(task_name, self.num_envs, **kwargs)
        self.single_action_space = ACTION_SPACE
        self.single_observation_space = _obs_space(self._engine.task)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._rngs = None

    @property
    def engine(self):
        return self._engine

    def reset(self, *, seed=None, options=None):
        if seed is not None or self._rngs is None:
            seeds = [seed + i for i in range(self.num_envs)] if isinstance(seed, int) else (
                [None] * self.num_envs if seed is None else list(seed))
            if len(seeds) != self.num_envs:
                raise ValueError(f"need {self.num_envs} seeds, got {len(seeds)}")
            self._rngs = [gym.utils.seeding.np_random(s)[0] for s in seeds]
        self._engine.reset_rows(range(self.num_envs), self._rngs)
        return self._engine.observations(), self._batch_info()

    def step(self, actions):
        if self._rngs is None:
            raise RuntimeError("call reset() before step()")
        rewards, terminated, truncated = self._engine.step(check_actions(actions, self.num_envs), self._rngs)
        done = np.flatnonzero(terminated | truncated)
        obs = self._engine.observations()
        info = self._batch_info()
        if done.size:
            final_obs = np.array([None] * self.num_envs, dtype=object)
            final_info = [None] * self.num_envs
            for i in done:
                final_obs[i] = obs[i].copy()
                final_info[i] = self._engine.info(i)
            self._engine.reset_rows(done, self._rngs)
            obs = self._engine.observations()
            info = self._batch_info()
            mask = np.zeros(self.num_envs, dtype=bool)
            mask[done] = True
            info.update(final_obs=final_obs, _final_obs=mask, final_info=final_info, _final_info=mask)
        return obs, rewards.astype(np.float64), terminated, truncated, info

    def _batch_info(self):
        """Batched info in Gymnasium's vector form: arrays per key with '_key' masks."""
        e, s = self._engine, self._engine.sim
        info = {"state": s.X.copy(), "brakes": s.B.copy(), "time_s": s.t.copy()}
        for j, name in enumerate(e.task.metric_names):
            info[name] = e.METRICS[:, j].copy()
        for j, name in enumerate(e.task.term_names):
            info[f"reward_{name}"] = e.TERMS[:, j] * e._w[j]
        if e.task.name != "heading":
            info["is_success"] = e.SUCCESS.copy()
        return info


def _vector_factory(task_name):
    def factory(num_envs=8, max_episode_steps=None, **kwargs):
        if max_episode_steps is not None:
            kwargs.setdefault("max_episode_seconds", max_episode_steps * 0.02 * kwargs.get("frame_skip", 1))
        return ParafoilVectorEnv(task_name, num_envs=num_envs, **kwargs)
    factory.__doc__ = f"Native vector env of the {task_name} task (see ParafoilVectorEnv)."
    return factory


heading_vector_env = _vector_factory("heading")
height_loss_vector_env = _vector_factory("height_loss")
landing_zone_vector_env = _vector_factory("landing_zone")
