"""One evaluation loop for every controller: fixed scenario seeds, per-episode task metrics.

A controller is anything with SB3's `predict(obs, state, episode_start, deterministic)`:
the analytic baselines (bound to the evaluation env) or a trained SB3 model with
its VecNormalize statistics. Scenario i is the native vector env's sub-environment
seeded `base_seed + i`, identical to a scalar env reset with that seed.
"""

from __future__ import annotations

import math
import pickle

import gymnasium as gym
import numpy as np

import parafoil_env  # noqa: F401  (registers the ids)
from baselines.landing import PrecisionLandingPolicy
from baselines.policies import NDIHeadingPolicy, OrbitPolicy, PumpedTurnNDIPolicy
from parafoil_env.envs.tasks import task_for
from parafoil_env.envs.tasks.heading import min_time_error, step_response
from parafoil_env.model import DELTA_A_MAX
from parafoil_env.turns import max_turn_rate

FRAME_SKIP = 5        # evaluation, benchmark and enjoy act at 10 Hz, as the agents are trained (hyperparams/)
# The benchmark's conditions, the same for every task (docs/MODEL.md explains the ranges).
# Dryden W20 (wind speed at 20 ft): 15 kt = 7.7 m/s is light turbulence, 30 kt = 15.4 m/s moderate.
# `mismatch`: the plant's payload mass, rigging angle, lift and drag drawn per episode, while the
# analytic controllers keep the nominal model (RL trains with the same domain randomisation).
MISMATCH = {"payload_mass": (110.0, 160.0), "rigging_deg": (8.0, 10.0), "lift_scale": (0.95, 1.05),
            "drag_scale": (0.95, 1.10)}
CONDITIONS = {
    "nominal": {},
    "wind+turbulence": {"wind_speed": (0.0, 5.0), "turbulence_w20": 7.7},
    "strong": {"wind_speed": (0.0, 8.0), "turbulence_w20": 15.4},
    "mismatch": {"domain_randomization": MISMATCH},
}
# What the RL agents train on (the hyperparameter files' `train_on: benchmark`): one agent for all
# four conditions, each episode with its own steady wind, turbulence intensity and plant.
TRAINING_MIX = {"wind_speed": (0.0, 8.0), "turbulence_w20": (0.0, 15.4), "domain_randomization": MISMATCH}


# Each task's analytic reference (the row RL is ranked against, and the base of the residual
# hybrids): sensors only, the wind estimated (docs/GUIDANCE.md), the nominal model (`plant="known"`:
# the oracle of benchmarks/reference_room.py).
REFERENCES = {
    "heading": ("NDI (best)",
                lambda env, plant="nominal": NDIHeadingPolicy(env, "best", wind="estimated", plant=plant)),
    "height_loss": ("orbit guidance + NDI",
                    lambda env, plant="nominal": OrbitPolicy(env, wind="estimated", plant=plant)),
    "landing_zone": ("precision guidance + NDI",
                     lambda env, plant="nominal": PrecisionLandingPolicy(env, plant=plant)),
}


# Analytic laws stronger than a task's reference, by task: rows of the benchmark beside it (the goals' verdicts
# stay the reference's), and bases a residual hybrid can fly on instead of the reference (`residual_on`).
STRONGER = {
    "heading": {"NDI + pumped turns":
                lambda env, plant="nominal": PumpedTurnNDIPolicy(env, wind="estimated", plant=plant)},
}


# The env keywords that change what an agent observes (`air_data`): an agent flies in its training
# run's, whatever the condition.
OBSERVATION_KEYWORDS = ("air_data",)


def observation_options(env_kwargs):
    """The entries of a run's `env_kwargs` that its agent's evaluation envs must share."""
    return {k: env_kwargs[k] for k in OBSERVATION_KEYWORDS if k in (env_kwargs or {})}


class AgentFactory:
    """env -> a trained agent's controller (`make(env)`), and the env keywords of what it observes
    (`env_options`, `observation_options` of its run), which every env it is evaluated in takes."""

    def __init__(self, make, env_options=None):
        self.make = make
        self.env_options = dict(env_options or {})

    def __call__(self, env):
        return self.make(env)


def make_eval_env(env_id, n, condition, frame_skip=FRAME_SKIP, env_options=None):
    """The native vector env (same-step autoreset) of one benchmark condition (a name of
    `CONDITIONS`, or the env options of another), with a controller's `env_options` on top."""
    options = CONDITIONS[condition] if isinstance(condition, str) else condition
    return gym.make_vec(env_id, num_envs=n, autoreset_mode="SAME_STEP", frame_skip=frame_skip,
                        **{**options, **(env_options or {})})


def env_options_of(make_controller):
    """The env keywords a controller factory's observations need (none for the analytic controllers)."""
    return getattr(make_controller, "env_options", None)


CHUNK = 64                # rows per network evaluation (SB3Controller.predict)


class SB3Controller:
    """A trained SB3 (or SBX) model with its observation features (`agents.features.Features`, those
    of its training run) and normalisation. With the `previous_action` or `previous_observation` feature
    it remembers its last actions and observations, per row: `episode_start` (SB3's argument) marks the
    rows whose episode begins (all, on the first call or a batch of another size)."""

    def __init__(self, algo, model_path, vecnormalize_path=None, features=None):
        import torch

        from agents.training import algorithms, backend_of, load_model

        torch.set_num_threads(1)        # results to the last digit need a fixed thread count (training uses 1)

        self.model = load_model(algorithms(backend_of(model_path))[algo], model_path, device="cpu")
        self.features = features
        self._previous = None
        self._previous_obs = None
        self.norm = None
        if vecnormalize_path is not None:
            with open(vecnormalize_path, "rb") as fh:
                self.norm = pickle.load(fh)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        """Actions for a batch; row i of the batch goes through the network at row i % CHUNK of a
        block of CHUNK rows (zero-padded), so that its action is the same float for float whatever
        the batch size (the linear algebra's rounding depends on the block it is computed in)."""
        obs = np.atleast_2d(observation)
        if self.features:
            no_action = np.zeros((len(obs), *self.model.action_space.shape), dtype=np.float32)
            previous_action = _remembered(self._previous, no_action, episode_start)
            previous_obs = _remembered(self._previous_obs, obs, episode_start)
            self._previous_obs = obs.copy()
            obs = self.features(obs, previous_action, previous_obs)
        obs = self.norm.normalize_obs(obs) if self.norm is not None else obs
        obs = np.asarray(obs, dtype=np.float32)
        padded = np.zeros((-(-len(obs) // CHUNK) * CHUNK, obs.shape[1]), dtype=np.float32)
        padded[:len(obs)] = obs
        blocks = padded.reshape(-1, CHUNK, obs.shape[1])
        actions = np.concatenate([self.model.predict(block, deterministic=deterministic)[0] for block in blocks])
        self._previous = actions[:len(obs)].copy()
        return (actions[0] if np.ndim(observation) == 1 else actions[:len(obs)]), state


def _remembered(previous, fresh, episode_start):
    """A controller's memory of the last step per row (`previous`), with `fresh` in the rows whose episode
    begins (`episode_start`) and in every row when nothing of this batch's size is remembered."""
    if previous is None or previous.shape != fresh.shape:
        return fresh
    if episode_start is None:
        return previous
    return np.where(np.reshape(episode_start, (len(fresh), 1)), fresh, previous)


class RandomController:
    def __init__(self, env, seed=0):
        self.rng = np.random.default_rng(seed)
        self.n = env.num_envs

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return self.rng.uniform(-1, 1, (self.n, 2)).astype(np.float32), state


def run_episodes(env, controller, base_seed, max_steps=None):
    """One episode per sub-environment; returns per-episode series and final infos."""
    n = env.num_envs
    obs, info = env.reset(seed=base_seed)
    done = np.zeros(n, dtype=bool)
    finals = [None] * n
    series = {"heading_error_deg": [], "heading_command_deg": [], "brakes": []}
    returns = np.zeros(n)
    steps = 0
    while not done.all():
        action, _ = controller.predict(obs, episode_start=np.full(n, steps == 0), deterministic=True)
        obs, reward, term, trunc, info = env.step(action)
        active = ~done
        returns[active] += reward[active]
        keep = active & ~(term | trunc)          # a finished row's info already shows its next episode
        for key in series:
            if key in info:
                series[key].append(np.where(keep[:, None] if info[key].ndim > 1 else keep, info[key], np.nan))
        for i in np.flatnonzero((term | trunc) & active):
            finals[i] = {k: v[i] for k, v in info["final_info"].items()
                         if not k.startswith("_") and info["final_info"][f"_{k}"][i]}
            done[i] = True
        steps += 1
        if max_steps is not None and steps >= max_steps:
            break
    return {k: np.array(v) for k, v in series.items() if v}, finals, returns


def heading_metrics(series, dt, rate_max, ramp_s, band_deg=5.0):
    """Per episode: the mean |heading error| in excess of the minimum-time turn for the same
    commands (`tasks.heading.min_time_error` with the canopy's `rate_max` rad/s and the
    actuator's `ramp_s`; 0 for a perfect minimum-time controller), heading RMS, mean settling
    time and overshoot after command changes, mean |delta_a| and brake travel."""
    err = series["heading_error_deg"]            # (T, n)
    cmd = series["heading_command_deg"]
    brakes = series["brakes"]                    # (T, n, 2)
    out = []
    for i in range(err.shape[1]):
        valid = ~np.isnan(err[:, i])
        e, c, b = err[valid, i], cmd[valid, i], brakes[valid, i]
        jumps = np.flatnonzero(np.abs(np.diff(c)) > 1e-9) + 1      # the command changed
        settles, overshoots = step_response(e, jumps, dt, band_deg)
        settled = [s for s in settles if math.isfinite(s)]
        ideal = min_time_error(c, e[0], dt, rate_max, ramp_s)
        out.append({"heading_excess_deg": float(np.mean(np.abs(e)) - np.mean(np.abs(ideal))),
                    "heading_rms_deg": float(np.sqrt(np.mean(e ** 2))),
                    "settling_s": float(np.mean(settled)) if settled else math.nan,
                    "unsettled_steps": len(settles) - len(settled),
                    "overshoot_deg": float(np.mean(overshoots)) if overshoots else 0.0,
                    "mean_abs_delta_a": float(np.mean(np.abs(b[:, 1]))),
                    "brake_travel": float(np.sum(np.abs(np.diff(b[:, 0]))) + np.sum(np.abs(np.diff(b[:, 1]))))})
    return out


def height_loss_metrics(finals):
    return [{"success": bool(f["is_success"]), "time_s": f["time_s"], "max_distance_m": f["max_distance_m"]}
            for f in finals]


def landing_metrics(finals):
    return [{"success": bool(f["is_success"]), "miss_m": f["distance_m"],
             "touchdown_vertical_m_s": f["vertical_speed_m_s"], "touchdown_horizontal_m_s": f["horizontal_speed_m_s"],
             "touchdown": f.get("end_reason") == "touchdown"} for f in finals]


EPISODE_METRICS = {"height_loss": height_loss_metrics, "landing_zone": landing_metrics}


def ideal_turn(sim):
    """(rate_max rad/s, ramp_s) of the minimum-time turn the heading score is measured against: the
    canopy's steady maximum turn rate and the actuator's time for the full asymmetric travel."""
    ramp_s = DELTA_A_MAX / sim.rates[1] if sim.rates[1] > 0 else 0.0
    return max_turn_rate(sim.model), ramp_s


def evaluate(env_id, make_controller, condition, n_episodes, base_seed, frame_skip=FRAME_SKIP):
    """Per-episode metrics of one controller on `n_episodes` fixed scenarios."""
    env = make_eval_env(env_id, n_episodes, condition, frame_skip, env_options_of(make_controller))
    controller = make_controller(env)
    series, finals, returns = run_episodes(env, controller, base_seed)
    task = task_for(env_id).name
    if task == "heading":
        rows = heading_metrics(series, env.unwrapped.engine.dt, *ideal_turn(env.unwrapped.engine.sim))
    else:
        rows = EPISODE_METRICS[task](finals)
    for row, ret in zip(rows, returns, strict=True):
        row["return"] = float(ret)
    return rows


def _one_thread_per_process():
    import numba

    numba.set_num_threads(1)        # the processes share the cores (torch's count is SB3Controller's, 1)


def in_processes(function, calls, workers):
    """[function(*args) for args in calls], in order, in `workers` spawned processes when more than one
    (a module-level function and picklable arguments; one thread each, the results those of one process)."""
    calls = list(calls)
    if workers <= 1 or len(calls) <= 1:
        return [function(*args) for args in calls]
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(min(workers, len(calls)), mp_context=multiprocessing.get_context("spawn"),
                             initializer=_one_thread_per_process) as pool:
        return list(pool.map(function, *zip(*calls, strict=True)))
