"""A falling ceiling on PPO's exploration noise, as `lin_<start>` makes its learning rate fall.

`exploration_noise: {final_log_std: f}` in a hyperparameter file (absent: off) caps the log standard
deviation of PPO's Gaussian policy (SB3's state-independent `log_std`, one per action) before each rollout
at f + (s - f) * p, s the run's `log_std_init` (SB3's default 0) and p the share of the run still to come
(SB3's progress remaining: 1 at the first rollout, near 0 at the last). The policy explores as widely as
it was set up to at the start, and the last rollouts are flown close to the deterministic policy the
benchmark scores; a policy that learns a smaller deviation than the cap keeps its own. The saved model is
PPO's own and loads as any.
"""

from __future__ import annotations

import math

ALGOS = ("ppo", "ppo_residual", "ppo_yawrate")


def validate_noise_schedule(settings, algo, algo_kwargs, backend="sb3"):
    """(s, f): the log standard deviation the cap starts from and the one it ends at, checked."""
    if algo not in ALGOS:
        raise ValueError(f"exploration_noise caps PPO's log_std, not {algo}'s")
    if backend != "sb3":
        raise ValueError(f"exploration_noise caps SB3's torch log_std; backend {backend!r} is not supported")
    if not isinstance(settings, dict) or set(settings) != {"final_log_std"}:
        raise ValueError(f"exploration_noise must be {{final_log_std: f}}, got {settings!r}")
    if algo_kwargs.get("use_sde"):
        raise ValueError("exploration_noise caps the Gaussian policy's log_std; with use_sde it scales a noise "
                         "matrix instead (not supported)")
    final = settings["final_log_std"]
    start = algo_kwargs.get("policy_kwargs", {}).get("log_std_init", 0.0)
    if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in (final, start)) or final > start:
        raise ValueError(f"exploration_noise needs a finite final_log_std at most log_std_init ({start}), "
                         f"got {settings!r}")
    return float(start), float(final)


def noise_ceiling(start, final):
    """The callback that applies the cap at each rollout's start and logs it (`train/log_std_cap`)."""
    import torch
    from stable_baselines3.common.callbacks import BaseCallback

    class NoiseCeiling(BaseCallback):
        def _on_rollout_start(self):
            cap = final + (start - final) * self.model._current_progress_remaining
            with torch.no_grad():
                self.model.policy.log_std.clamp_(max=cap)
            self.logger.record("train/log_std_cap", cap)

        def _on_step(self):
            return True

    return NoiseCeiling()
