"""The smoothness term on SAC's actor (agents/smoothness.py): a smoother map from observation to action."""

import gymnasium as gym
import numpy as np
import pytest

import parafoil_env  # noqa: F401
from agents.evaluation import SB3Controller
from agents.smoothness import action_distance
from agents.training import train

HEADING = "Parafoil9DOF-Heading-v0"
TINY = {"learning_starts": 100, "eval_freq": 100_000}


def sensitivity(controller, obs, noise=0.1):
    """Mean |mu(o) - mu(o + noise N(0, I))|_2 over a batch, o the normalised observation."""
    o = controller.norm.normalize_obs(obs).astype(np.float32)
    perturbed = (o + noise * np.random.default_rng(0).standard_normal(o.shape)).astype(np.float32)
    return np.linalg.norm(controller.model.predict(o, deterministic=True)[0]
                          - controller.model.predict(perturbed, deterministic=True)[0], axis=1).mean()


@pytest.mark.parametrize("backend", ["sbx", "sb3"])
def test_the_smoothness_term_makes_the_actor_less_sensitive_to_its_observation(tmp_path, backend):
    agents = {}
    # 500 steps (800 gradient steps) at weight 100: smooth / plain 6e-5 (SB3), 0.12 (SBX); weight 10 needed
    # 1000 steps (1800 gradient steps), about twice the time; at 300 steps SBX's ratio was 0.54
    for name, extra in (("plain", {}), ("smooth", {"actor_smoothness": {"weight": 100.0, "noise": 0.1}})):
        run = train("sac", HEADING, timesteps=500, n_envs=2, seed=0, output=tmp_path / name, progress_bar=False,
                    backend=backend, overrides={**TINY, **extra})
        agents[name] = SB3Controller("sac", run / "final_model.zip", run / "vecnormalize.pkl")  # plain SAC loads it
    obs, _ = gym.make_vec(HEADING, num_envs=64, frame_skip=5).reset(seed=5)
    assert sensitivity(agents["smooth"], obs) < 0.3 * sensitivity(agents["plain"], obs)


def test_the_distance_has_a_finite_gradient_where_the_actions_are_equal():
    """A saturated actor gives equal actions for o and o + noise; a NaN gradient there ended a run with NaN
    actions (weight 10, heading, at 0.2M steps)."""
    import jax
    import jax.numpy as jnp

    a = jnp.array([[1.0, -1.0], [0.3, 0.2]])
    b = jnp.array([[1.0, -1.0], [0.0, 0.6]])
    assert np.allclose(action_distance(a, b), [0.0, 0.5])
    grad = jax.grad(lambda x: action_distance(x, b).sum())(a)
    assert np.allclose(grad, [[0.0, 0.0], [0.6, -0.8]])
    # SB3's (torch's vector_norm)
    import torch

    a = torch.tensor(np.asarray(a), requires_grad=True)
    torch.linalg.vector_norm(a - torch.tensor(np.asarray(b)), dim=-1).sum().backward()
    assert np.allclose(a.grad.numpy(), [[0.0, 0.0], [0.6, -0.8]])


@pytest.mark.parametrize("settings, algo, match", [
    ({"weight": 1.0, "noise": 0.1}, "ppo", "not of ppo"),
    ({"weight": -1.0, "noise": 0.1}, "sac", "weight >= 0"),
    ({"weight": 1.0, "noise": 0.0}, "sac", "noise > 0"),
    ({"weight": 1.0}, "sac", "weight: w, noise: s"),
])
def test_bad_smoothness_settings_are_refused(tmp_path, settings, algo, match):
    with pytest.raises(ValueError, match=match):
        train(algo, HEADING, timesteps=10, output=tmp_path / "run", progress_bar=False, backend="sbx",
              overrides={**({} if algo == "ppo" else TINY), "actor_smoothness": settings})
