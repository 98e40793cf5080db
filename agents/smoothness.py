"""A smoothness term on SAC's actor: CAPS' spatial term (Mysore et al., "Regularizing Action Policies for
Smooth Control with Reinforcement Learning", ICRA 2021), on either backend.

`actor_smoothness: {weight: w, noise: s}` in a hyperparameter file (null: off) adds to the actor's loss
w * E ||mu(o) - mu(o + N(0, s^2 I))||_2, mu the deterministic action (the squashed mean) and o the
normalised observation: a policy whose action jumps under a small change of what it sees pays for it.
The reward is not changed (unlike `agents.shaping`); the critic, the entropy temperature and the saved
model are SAC's own, so a trained agent loads and acts as any SAC agent of its backend does.
On SBX the term is evaluated on the actor loss's batch; on SB3 (whose `train` has no place for another
loss) on a batch of its own from the replay buffer, its gradient added before each actor step.
"""

from __future__ import annotations

import math


def validate_smoothness(settings):
    """(weight, noise) of an `actor_smoothness` entry, both finite, weight >= 0 and noise > 0."""
    if not isinstance(settings, dict) or set(settings) != {"weight", "noise"}:
        raise ValueError(f"actor_smoothness must be {{weight: w, noise: s}}, got {settings!r}")
    weight, noise = settings["weight"], settings["noise"]
    if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in (weight, noise)) or weight < 0 or noise <= 0:
        raise ValueError(f"actor_smoothness needs a finite weight >= 0 and noise > 0, got {settings!r}")
    return float(weight), float(noise)


def action_distance(a, b):
    """||a - b||_2 per row (JAX), its gradient 0 where a == b: jnp.linalg.norm's is NaN there, and a
    saturated actor's two actions can be equal to the last bit (a NaN gradient makes the actor NaN)."""
    import jax.numpy as jnp

    squared = jnp.sum((a - b) ** 2, axis=-1)
    positive = squared > 0
    return jnp.where(positive, jnp.sqrt(jnp.where(positive, squared, 1.0)), 0.0)


def smooth_sac(weight, noise, backend="sbx"):
    """The backend's SAC class with the spatial smoothness term (`weight`, `noise`) in its actor loss."""
    base, members = (_sbx_members if backend == "sbx" else _sb3_members)(weight, noise)
    doc = f"{backend.upper()} SAC with CAPS' smoothness term, weight {weight}, noise {noise} (agents.smoothness)"
    return type("SmoothSAC", (base,), {**members, "__doc__": doc})


def _sb3_members(weight, noise):
    """SB3's SAC and the methods that add the term's gradient before each step of its actor's optimizer."""
    import torch
    from stable_baselines3 import SAC

    def _setup_model(self):
        SAC._setup_model(self)
        self.actor.optimizer.register_step_pre_hook(self._add_smoothness_gradient)

    def _add_smoothness_gradient(self, optimizer, args, kwargs):
        # the actor loss's gradient is in place when its optimizer steps: the term's is added to it
        observations = self.replay_buffer.sample(self.batch_size, env=self._vec_normalize_env).observations
        with torch.enable_grad():
            mode = self.actor(observations, deterministic=True)
            perturbed = self.actor(observations + noise * torch.randn_like(observations), deterministic=True)
            (weight * torch.linalg.vector_norm(mode - perturbed, dim=-1).mean()).backward()

    return SAC, {"_setup_model": _setup_model, "_add_smoothness_gradient": _add_smoothness_gradient}


def _sbx_members(weight, noise):
    """SBX's SAC and its `update_actor` with the term in the actor's loss."""
    import jax
    import jax.numpy as jnp
    from sbx import SAC

    @jax.jit
    def update_actor(actor_state, qf_state, ent_coef_state, observations, key):
        # sbx.SAC.update_actor's loss (the entropy-regularised critic value) plus the smoothness term
        key, dropout_key, noise_key, perturbation_key = jax.random.split(key, 4)
        perturbed = observations + noise * jax.random.normal(perturbation_key, observations.shape)

        def actor_loss(params):
            dist = actor_state.apply_fn(params, observations)
            actions = dist.sample(seed=noise_key)
            log_prob = dist.log_prob(actions).reshape(-1, 1)
            q = jnp.min(qf_state.apply_fn(qf_state.params, observations, actions, rngs={"dropout": dropout_key}),
                        axis=0)
            ent_coef = ent_coef_state.apply_fn({"params": ent_coef_state.params})
            jump = action_distance(dist.mode(), actor_state.apply_fn(params, perturbed).mode())
            return (ent_coef * log_prob - q).mean() + weight * jump.mean(), -log_prob.mean()

        (loss, entropy), grads = jax.value_and_grad(actor_loss, has_aux=True)(actor_state.params)
        return actor_state.apply_gradients(grads=grads), qf_state, loss, key, entropy

    return SAC, {"update_actor": staticmethod(update_actor)}
