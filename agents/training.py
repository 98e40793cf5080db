"""Train Stable-Baselines3 PPO or SAC on the parafoil environments (`python train.py`).

A run directory holds: `config.yml` (the resolved hyperparameters and arguments),
`progress.csv` and the TensorBoard event file (SB3 logs), `evaluations.npz` (EvalCallback),
`checkpoints/` (periodic and Ctrl-C checkpoints: model, VecNormalize statistics,
replay buffer, and the environments' state for an exact resume),
`best_model.zip` + `best_vecnormalize.pkl` and `final_model.zip` + `vecnormalize.pkl`.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import pickle
import random
import re
import sys
import time
import zipfile
from importlib import resources
from pathlib import Path

import numpy as np
import yaml

RUN_KEYS = ("n_timesteps", "n_envs", "env_kwargs", "normalize", "eval_freq", "n_eval_episodes", "train_on",
            "residual_scale", "residual_on", "yaw_rate_max_deg", "features", "action_rate_penalty",
            "actor_smoothness", "exploration_noise", "warm_start")
# "<algo>_residual": the algorithm as a residual on the task's reference controller; "<algo>_yawrate": the
# algorithm as the outer loop of NDI, commanding a yaw rate to its inner loop (agents/hybrid.py)
ALGOS = ("ppo", "sac", "ppo_residual", "ppo_yawrate", "sac_residual")
# each hybrid's hyperparameter (a hybrid algorithm needs its own and no other)
HYBRID_KEYS = {"_residual": "residual_scale", "_yawrate": "yaw_rate_max_deg"}
# "sb3": Stable-Baselines3 with torch (the default and the reference); "sbx": SBX, its JAX port by the
# same authors (same API, `pip install -e ".[sbx]"`; twice SB3's gradient steps/s for SAC here, docs/TRAINING.md)
BACKENDS = ("sb3", "sbx")
EVAL_SEED_OFFSET = 10_000
CHECKPOINT = re.compile(r"rl_model_(\d+)_steps\.zip$")
PARTIAL = ".partial"  # a checkpoint's model file while the checkpoint is being written


class TrainingDiverged(RuntimeError):
    """A run that stopped because its policy's outputs were no longer finite (not a bad argument)."""


def base_algorithm(algo):
    """The RL algorithm under a name of ALGOS ('sac_residual' -> 'sac')."""
    return algo.partition("_")[0]


def algorithms(backend="sb3"):
    """{name in ALGOS: its class} in one of BACKENDS."""
    if backend == "sb3":
        from stable_baselines3 import PPO, SAC
    elif backend == "sbx":
        # one XLA thread per process, as torch's (threads spinning against each other on 2 cores)
        os.environ.setdefault("XLA_FLAGS", "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1")
        try:
            from sbx import PPO, SAC
        except ImportError as err:
            raise ValueError('backend "sbx" needs SBX: pip install -e ".[sbx]"') from err
    else:
        raise ValueError(f"unknown backend {backend!r}; choose from {BACKENDS}")
    classes = {"ppo": PPO, "sac": SAC}
    return {name: classes[base_algorithm(name)] for name in ALGOS}


def backend_of(model_path):
    """The backend a saved model .zip was trained with (its policy class's package)."""
    with zipfile.ZipFile(model_path) as archive:
        module = json.loads(archive.read("data"))["policy_class"]["__module__"]
    return "sbx" if module.split(".")[0] == "sbx" else "sb3"


def load_model(cls, path, **kwargs):
    """`cls.load(path, **kwargs)` without the warning SB3 gives for a model saved with n-step returns: its
    buffer class and `replay_buffer_kwargs` (n_steps, gamma) are saved with it and the loaded model keeps
    them, but `_setup_model` reads the saved class as a custom one and says `n_steps` is ignored."""
    import warnings

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=r"`n_steps=\d+` is ignored because a custom `replay_buffer_class` "
                                                  r"\(`NStepReplayBuffer`\)")
        return cls.load(path, **kwargs)


def run_name(algo, env_id, seed):
    """The run directory's name, `<algo>_<task>_seed<k>` ("ppo_heightloss_seed0")."""
    from parafoil_env.envs import task_for

    return f"{algo}_{task_for(env_id).short_name()}_seed{seed}"


def load_hyperparams(algo, env_id, path=None):
    """The hyperparameter entry of `env_id` in `path` (default agents/hyperparams/<algo>.yml). An entry's
    `base: <algo>` starts from that algorithm's shipped entry for the same env id, the entry's keys on top."""
    from parafoil_env.envs import ENV_IDS

    if env_id not in ENV_IDS.values():
        raise ValueError(f"unknown env id {env_id!r}; choose from {sorted(ENV_IDS.values())}")
    if path is None:
        text = resources.files("agents").joinpath(f"hyperparams/{algo}.yml").read_text()
        path = f"agents/hyperparams/{algo}.yml"
    else:
        text = Path(path).read_text()
    try:
        table = yaml.safe_load(text)
    except yaml.YAMLError as err:
        raise ValueError(f"malformed hyperparameter file {path}: {err}") from err
    if not isinstance(table, dict) or env_id not in table or not isinstance(table[env_id], dict):
        raise ValueError(f"hyperparameter file {path} must map env ids to settings and contain {env_id!r}")
    entry = dict(table[env_id])
    if "base" in entry:
        base = entry.pop("base")
        if base not in ALGOS:
            raise ValueError(f"{path}: {env_id}.base must be one of {ALGOS}, got {base!r}")
        entry = {**load_hyperparams(base, env_id), **entry}
    for key, kind in (("n_timesteps", (int, float)), ("n_envs", int), ("env_kwargs", dict), ("normalize", dict),
                      ("eval_freq", int), ("n_eval_episodes", int), ("train_on", str), ("residual_scale", float),
                      ("residual_on", str),
                      ("yaw_rate_max_deg", (int, float)), ("features", list), ("action_rate_penalty", (int, float))):
        if key in entry and not isinstance(entry[key], kind):
            raise ValueError(f"{path}: {env_id}.{key} must be {kind}, got {entry[key]!r}")
    return entry


def linear_schedules(algo_kwargs):
    """rl-zoo3's `lin_<start>` for `learning_rate` or `clip_range`: the value falls linearly from
    <start> at the run's first step to 0 at its last (SB3's `LinearSchedule`, picklable with the model)."""
    from stable_baselines3.common.utils import LinearSchedule

    out = dict(algo_kwargs)
    for key in ("learning_rate", "clip_range"):
        value = out.get(key)
        if isinstance(value, str):
            kind, _, number = value.partition("_")
            try:
                start = float(number) if kind == "lin" else math.nan
            except ValueError:
                start = math.nan
            if not (math.isfinite(start) and start > 0):
                raise ValueError(f"{key} must be a positive number or 'lin_<start>', got {value!r}")
            out[key] = LinearSchedule(start, 0.0, 1.0)
    return out


TRAIN_ON = ("benchmark", "conditions")


def training_distribution(name):
    """Environment keywords of a `train_on` entry: None (the env's defaults), "benchmark"
    (`agents.evaluation.TRAINING_MIX`: the benchmark's winds, turbulence and plant ranges, every episode
    drawing each from its whole range) or "conditions" (the benchmark's four conditions themselves, one
    drawn per episode: the test scenarios' distribution)."""
    if name is None:
        return {}
    if name not in TRAIN_ON:
        raise ValueError(f"train_on must be one of {TRAIN_ON} or absent, got {name!r}")
    import json

    from agents.evaluation import CONDITIONS, TRAINING_MIX

    kwargs = TRAINING_MIX if name == "benchmark" else {"condition_mix": list(CONDITIONS.values())}
    return json.loads(json.dumps(kwargs))          # lists, as a YAML file would give them


def make_venv(env_id, n_envs, env_kwargs, seed, reset_seed=None, residual_scale=None, residual_on=None,
              yaw_rate_max=None, features=(), action_rate_penalty=None):
    """The SB3 vector env of a run: the native env, then the residual hybrid's reference action (on the
    reference, or the stronger analytic law `residual_on` names; or the
    yaw-rate hybrid's inner loop, `yaw_rate_max` rad/s) and the observation features (`agents.features`)
    appended to the observation, the action-rate penalty (`agents.shaping`; none if None), then the
    episode monitor."""
    from stable_baselines3.common.vec_env import VecMonitor

    from agents.features import Features, FeatureVecEnv
    from parafoil_env.envs.sb3 import ParafoilSB3VecEnv

    venv = ParafoilSB3VecEnv(env_id, num_envs=n_envs, reset_seed=reset_seed, **env_kwargs)
    venv.seed(seed)
    if residual_scale is not None:
        from agents.hybrid import ResidualVecEnv

        venv = ResidualVecEnv(venv, residual_scale, residual_on)
    if yaw_rate_max is not None:
        from agents.hybrid import YawRateVecEnv

        venv = YawRateVecEnv(venv, yaw_rate_max)
    if features:
        venv = FeatureVecEnv(venv, Features(env_id, features))
    if action_rate_penalty is not None:
        from agents.shaping import ActionRatePenalty

        venv = ActionRatePenalty(venv, action_rate_penalty)
    return VecMonitor(venv, info_keywords=("is_success",) if "Heading" not in env_id else ())


def checkpoint_paths(directory, steps):
    """The files of the checkpoint at `steps` in a checkpoints directory: model, vecnormalize, replay, state."""
    d = Path(directory)
    return {"model": d / f"rl_model_{steps}_steps.zip", "vecnormalize": d / f"rl_model_vecnormalize_{steps}_steps.pkl",
            "replay": d / f"rl_model_replay_buffer_{steps}_steps.pkl", "state": d / f"rl_model_state_{steps}_steps.pkl"}


def save_checkpoint(model, directory):
    """Model, normalisation, replay buffer and the exact training state (env + RNGs). The model file appears
    last (written under another name, then renamed): a run killed mid-checkpoint leaves no model file that
    `latest_checkpoint` would pick with its other files missing."""
    import torch

    paths = checkpoint_paths(directory, model.num_timesteps)
    Path(directory).mkdir(parents=True, exist_ok=True)
    partial = paths["model"].with_name(paths["model"].name + PARTIAL)
    model.save(partial)
    venv = model.get_env()
    venv.save(paths["vecnormalize"])
    if hasattr(model, "replay_buffer") and model.replay_buffer is not None:
        model.save_replay_buffer(paths["replay"])
    state = {"raw_env": venv.venv.venv, "monitor": _monitor_state(venv.venv), "last_obs": model._last_obs,
             "last_original_obs": getattr(model, "_last_original_obs", None),
             "last_episode_starts": model._last_episode_starts, "torch_rng": torch.get_rng_state(),
             "normalized_returns": venv.returns.copy(),      # VecNormalize's running returns (load zeroes them)
             "python_rng": random.getstate(), "jax_keys": _jax_keys(model),
             "numpy_rng": np.random.get_state()}  # noqa: NPY002  (SB3 seeds the legacy global RNG)
    with open(paths["state"], "wb") as fh:
        pickle.dump(state, fh)
    os.replace(partial, paths["model"])
    return paths["model"]


def remove_unfinished_checkpoints(directory):
    """Delete what a run killed mid-checkpoint left (`save_checkpoint` renames the model file last): each
    `.zip.partial` and, where no whole model file of that step exists, the step's other files (a resumed
    or restarted run starts from a clean checkpoint folder)."""
    for partial in Path(directory).glob(f"rl_model_*_steps.zip{PARTIAL}"):
        others = checkpoint_paths(directory, int(CHECKPOINT.search(partial.stem).group(1)))
        model = others.pop("model")
        for path in [partial, *([] if model.exists() else others.values())]:
            path.unlink(missing_ok=True)


def _jax_keys(model):
    """SBX's random keys (the algorithm's and its policy's exploration keys; none for SB3): a loaded
    model starts from its seed's key, so an exact resume puts them back."""
    owners = {"model": model, "policy": model.policy}
    return {(owner, name): getattr(obj, name) for owner, obj in owners.items() for name in ("key", "noise_key")
            if type(getattr(obj, name, None)).__module__.startswith("jax")}


def _monitor_state(monitor):
    return {k: getattr(monitor, k).copy() for k in ("episode_returns", "episode_lengths")} | {
        "episode_count": monitor.episode_count}


def _checkpoint_callback(every_steps, directory):
    """Checkpoint at the first rollout start after every `every_steps` steps: there the model has
    trained on everything collected so far (a checkpoint taken inside a rollout would skip, on
    resume, the gradient steps that followed it), so a resumed run continues exactly."""
    from stable_baselines3.common.callbacks import BaseCallback

    class Checkpoint(BaseCallback):
        def _on_training_start(self):
            self.next_save = (self.model.num_timesteps // every_steps + 1) * every_steps

        def _on_rollout_start(self):
            if self.model.num_timesteps >= self.next_save:
                save_checkpoint(self.model, directory)
                self.next_save = (self.model.num_timesteps // every_steps + 1) * every_steps

        def _on_step(self):
            return True

    return Checkpoint()


def _after_evaluation(report):
    from stable_baselines3.common.callbacks import BaseCallback

    class AfterEvaluation(BaseCallback):
        def _on_step(self):
            report(self.model.num_timesteps, float(self.parent.last_mean_reward))
            return True

    return AfterEvaluation()


def latest_checkpoint(run):
    """The newest periodic checkpoint of a run directory (its model .zip), or None."""
    found = [(int(m.group(1)), p) for p in Path(run, "checkpoints").glob("rl_model_*_steps.zip")
             if (m := CHECKPOINT.search(p.name))]
    return max(found)[1] if found else None


def _save_best_normalization(path):
    from stable_baselines3.common.callbacks import BaseCallback

    class SaveNormalization(BaseCallback):
        def _on_step(self):
            self.model.get_env().save(path)
            return True

    return SaveNormalization()


def train(algo, env_id="Parafoil9DOF-Heading-v0", timesteps=None, seed=0, n_envs=None, hyperparams=None,
          output=None, resume=None, device="cpu", progress_bar=True, verbose=0, checkpoint_freq=None,
          overrides=None, env_kwargs=None, threads=1, on_evaluation=None, backend="sb3"):
    """Train and return the run directory. Ctrl-C saves a checkpoint and stops cleanly.

    `backend` is one of BACKENDS (a resumed run keeps its checkpoint's); `overrides` replace
    entries of the hyperparameter file (any key, `eval_freq` included), `env_kwargs` are merged
    into its `env_kwargs`; `threads` is torch's thread count (one per core the run may use; SBX
    runs on one XLA thread); `on_evaluation(timesteps, mean_reward)` is called after each
    evaluation (the sweeps report to Ray Tune through it)."""
    import torch
    from stable_baselines3.common.callbacks import CallbackList, EvalCallback
    from stable_baselines3.common.logger import configure
    from stable_baselines3.common.utils import set_random_seed
    from stable_baselines3.common.vec_env import VecNormalize

    torch.set_num_threads(int(threads))
    if resume:
        backend = backend_of(resume)
    algos = algorithms(backend)
    if algo not in algos:
        raise ValueError(f"unknown algorithm {algo!r}; choose from {sorted(algos)}")
    entry = {**load_hyperparams(algo, env_id, hyperparams), **(overrides or {})}
    for suffix, key in HYBRID_KEYS.items():
        if (key in entry) != algo.endswith(suffix):
            raise ValueError(f"{algo}: {key} belongs to the *{suffix} algorithms (and they need it)")
    if entry.get("residual_on") is not None and not algo.endswith("_residual"):
        raise ValueError(f"{algo}: residual_on belongs to the *_residual algorithms")
    smoothness = None
    if entry.get("actor_smoothness") is not None:         # null: off
        from agents.smoothness import validate_smoothness

        if base_algorithm(algo) != "sac":
            raise ValueError(f"actor_smoothness is a term of SAC's actor, not of {algo}")
        smoothness = validate_smoothness(entry["actor_smoothness"])
    warm = None
    if entry.get("warm_start") is not None:                 # null: off
        from agents.warm_start import validate_warm_start

        warm = validate_warm_start(entry["warm_start"], algo, backend)
    residual = entry.get("residual_scale")
    yaw_rate_max = math.radians(entry["yaw_rate_max_deg"]) if "yaw_rate_max_deg" in entry else None
    total = int(timesteps if timesteps is not None else entry.get("n_timesteps", 100_000))
    n_envs = int(n_envs if n_envs is not None else entry.get("n_envs", 1))
    env_kwargs = {**training_distribution(entry.get("train_on")), **entry.get("env_kwargs", {}), **(env_kwargs or {})}
    entry["env_kwargs"] = env_kwargs
    normalize = dict(entry.get("normalize", {}))
    eval_freq = max(1, int(entry.get("eval_freq", 10_000)) // n_envs)
    n_eval = int(entry.get("n_eval_episodes", 8))
    algo_kwargs = linear_schedules({k: v for k, v in entry.items() if k not in RUN_KEYS})
    policy = algo_kwargs.pop("policy", "MlpPolicy")
    noise = None
    if entry.get("exploration_noise") is not None:          # null: off
        from agents.exploration import noise_ceiling, validate_noise_schedule

        noise = noise_ceiling(*validate_noise_schedule(entry["exploration_noise"], algo, algo_kwargs, backend))
    run = Path(output or f"runs/{run_name(algo, env_id, seed)}")
    run.mkdir(parents=True, exist_ok=True)
    (run / "config.yml").write_text(yaml.safe_dump({"algo": algo, "backend": backend, "env_id": env_id, "seed": seed,
                                                    "n_envs": n_envs, "timesteps": total, "hyperparameters": entry}))
    set_random_seed(seed)
    features = entry.get("features", [])
    penalty = entry.get("action_rate_penalty") or None              # 0: off
    hybrid = {"residual_scale": residual, "residual_on": entry.get("residual_on"), "yaw_rate_max": yaw_rate_max}
    venv = make_venv(env_id, n_envs, env_kwargs, seed, features=features, action_rate_penalty=penalty, **hybrid)
    # training-only shaping: the evaluations score the task's reward, through the same chain of wrappers
    # (SB3 copies the normalisation statistics along it), the penalty's at weight 0
    eval_venv = make_venv(env_id, min(n_eval, 8), env_kwargs, seed + EVAL_SEED_OFFSET,
                          reset_seed=seed + EVAL_SEED_OFFSET, features=features, **hybrid,
                          action_rate_penalty=None if penalty is None else 0.0)
    cls = algos[algo]
    if smoothness is not None:
        from agents.smoothness import smooth_sac

        cls = smooth_sac(*smoothness, backend)
    if resume:
        step = int(CHECKPOINT.search(str(resume)).group(1))
        paths = checkpoint_paths(Path(resume).parent, step)
        history = RunHistory.until(Path(resume).parent.parent, step)      # <run>/checkpoints/<checkpoint>
        venv = VecNormalize.load(paths["vecnormalize"], venv)
        model = load_model(cls, paths["model"], env=venv, device=device)
        if paths["replay"].exists() and hasattr(model, "load_replay_buffer"):
            model.load_replay_buffer(paths["replay"])
        _restore_state(model, venv, paths["state"])
    else:
        venv = VecNormalize(venv, **normalize)
        try:
            model = cls(policy, venv, seed=seed, device=device, verbose=verbose, **algo_kwargs)
        except TypeError as err:
            raise ValueError(f"bad {algo} hyperparameters for {env_id}: {err}") from err
        if warm is not None:
            from agents.warm_start import warm_start

            warm_start(model, env_id, warm, seed, run)
    eval_venv = VecNormalize(eval_venv, training=False, norm_reward=False,
                             **{k: v for k, v in normalize.items() if k not in ("norm_reward", "training")})
    model.set_logger(configure(str(run), ["csv", "tensorboard"] + (["stdout"] if verbose else [])))
    checkpoints = run / "checkpoints"
    remove_unfinished_checkpoints(checkpoints)
    evaluation = EvalCallback(eval_venv, n_eval_episodes=n_eval, eval_freq=eval_freq, log_path=str(run),
                              best_model_save_path=str(run), deterministic=True, verbose=verbose,
                              callback_on_new_best=_save_best_normalization(run / "best_vecnormalize.pkl"),
                              callback_after_eval=None if on_evaluation is None else _after_evaluation(on_evaluation))
    if resume:
        history.restore(model.logger, evaluation)
    callbacks = CallbackList([evaluation, _checkpoint_callback(max(1, checkpoint_freq or 5 * eval_freq * n_envs),
                                                               checkpoints)] + ([] if noise is None else [noise]))
    remaining = total - model.num_timesteps
    started = time.time()
    try:
        if remaining > 0:
            model.learn(remaining, callback=callbacks, progress_bar=progress_bar, reset_num_timesteps=not resume)
    except ValueError as err:       # the environment refusing a NaN action, torch a NaN distribution parameter
        last = latest_checkpoint(run)
        raise TrainingDiverged(f"training stopped at {model.num_timesteps} steps: {str(err).splitlines()[0]}\n"
                               "non-finite actions or network outputs: the training diverged (try a lower learning "
                               "rate or another seed); last checkpoint: "
                               f"{last if last is not None else 'none'}") from err
    except KeyboardInterrupt:
        path = save_checkpoint(model, checkpoints)
        print(f"\ninterrupted at {model.num_timesteps} steps; checkpoint saved: {path}\n"
              f"continue with: python train.py --algo {algo} --env {env_id} --resume {path} --output {run}")
        return run
    finally:
        model.logger.close()        # progress.csv and the TensorBoard file, whole on disk
    model.save(run / "final_model.zip")
    model.get_env().save(run / "vecnormalize.pkl")
    (run / "train_time.txt").write_text(f"{time.time() - started:.1f} s for {remaining} steps\n")
    return run


class RunHistory:
    """A run's learning curve up to a checkpoint: its `progress.csv` lines and EvalCallback evaluations
    at or before the checkpoint's step. A resumed run starts its logs from them (SB3 would start both
    files afresh, and its best model from no evaluation), so its curve is the uninterrupted run's."""

    def __init__(self, header, lines, evaluations):
        self.header, self.lines, self.evaluations = header, lines, evaluations

    @classmethod
    def until(cls, run, steps):
        header, lines, evaluations = None, [], {}
        if (run / "progress.csv").exists():
            text = (run / "progress.csv").read_text().splitlines(keepends=True)
            rows = csv.DictReader(text)
            header = rows.fieldnames
            lines = [line for line, row in zip(text[1:], rows, strict=True)
                     if float(row["time/total_timesteps"] or "inf") <= steps]
        if (run / "evaluations.npz").exists():
            data = np.load(run / "evaluations.npz")
            kept = data["timesteps"] <= steps
            evaluations = {key: data[key][kept] for key in data.files}
        return cls(header, lines, evaluations)

    def restore(self, logger, evaluation):
        """Write the lines into the logger's new progress.csv and the evaluations into the EvalCallback
        (its lists, which it saves whole at each evaluation, and its best mean return)."""
        from stable_baselines3.common.logger import CSVOutputFormat

        for output in logger.output_formats:
            if isinstance(output, CSVOutputFormat) and self.header:
                output.keys = list(self.header)         # the format adds columns as rows bring new keys
                output.file.write(",".join(self.header) + "\n")
                output.file.writelines(self.lines)
                output.file.flush()
        names = {"timesteps": "evaluations_timesteps", "results": "evaluations_results",
                 "ep_lengths": "evaluations_length", "successes": "evaluations_successes"}
        for key, values in self.evaluations.items():
            setattr(evaluation, names[key], [v.tolist() for v in values])
        if len(self.evaluations.get("results", [])):
            evaluation.best_mean_reward = float(np.mean(self.evaluations["results"], axis=1).max())


def _restore_state(model, venv, path):
    """Put back the environments, RNGs and last observation saved with a checkpoint."""
    import torch

    if not Path(path).exists():
        return
    with open(path, "rb") as fh:
        state = pickle.load(fh)
    monitor = venv.venv
    monitor.venv = state["raw_env"]
    for key, value in state["monitor"].items():
        setattr(monitor, key, value)
    model._last_obs = state["last_obs"]
    if state["last_original_obs"] is not None:
        model._last_original_obs = state["last_original_obs"]
    model._last_episode_starts = state["last_episode_starts"]
    if "normalized_returns" in state:
        venv.returns = state["normalized_returns"]
    torch.set_rng_state(state["torch_rng"])
    for (owner, name), key in state.get("jax_keys", {}).items():
        setattr(model if owner == "model" else model.policy, name, key)
    np.random.set_state(state["numpy_rng"])  # noqa: NPY002
    random.setstate(state["python_rng"])


def main(argv=None):
    parser = argparse.ArgumentParser(description="Train PPO or SAC on a parafoil environment.")
    parser.add_argument("--algo", required=True, choices=ALGOS)
    parser.add_argument("--env", default="Parafoil9DOF-Heading-v0", help="environment id")
    parser.add_argument("--timesteps", type=int, help="total environment steps (default: the file's n_timesteps)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--n-envs", type=int, help="parallel environments (default: the file's n_envs)")
    parser.add_argument("--hyperparams", help="YAML file (default agents/hyperparams/<algo>.yml)")
    parser.add_argument("--output", help="run directory (default runs/<algo>_<task>_seed<seed>)")
    parser.add_argument("--resume", help="checkpoint .zip to continue from")
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--backend", choices=BACKENDS, default="sb3",
                        help="sb3: Stable-Baselines3 with torch (default); sbx: its JAX port")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--verbose", type=int, default=0)
    args = parser.parse_args(argv)
    try:
        run = train(args.algo, args.env, args.timesteps, args.seed, args.n_envs, args.hyperparams, args.output,
                    args.resume, args.device, progress_bar=not args.no_progress, verbose=args.verbose,
                    backend=args.backend)
    except (ValueError, FileNotFoundError) as err:
        parser.error(str(err))
    except TrainingDiverged as err:
        print(f"{parser.prog}: {err}", file=sys.stderr)
        return 1
    print(f"run directory: {run}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
