"""Warm start: a PPO policy taught to fly an analytic law before RL (behaviour cloning with DAgger).

`warm_start: {law: NAME, rounds: R, steps: T, epochs: E}` in a PPO run's hyperparameters (a fresh SB3 run,
not a resume): round 0 flies the law (the task's reference, or the stronger analytic law NAME of
`evaluation.STRONGER`) for T steps in every training env; each later round flies the policy as it then is.
Every visited state is labelled with the law's action at it (DAgger, Ross et al. 2011: the policy learns the
law on the states it reaches itself), and after each round the actor's mean action is fitted to the labels
of all rounds (E epochs of mean squared error in the action box, the observations normalised with the
statistics as they are then) and the critic to the discounted normalised returns each round flew. The exploration
noise (`log_std`) is left as configured. RL then starts from that policy; the env steps flown here are not
in the run's `n_timesteps`, and `warm_start.json` in the run directory records them and each round's fit.
"""

from __future__ import annotations

import json

import numpy as np

KEYS = {"law": (str, type(None)), "rounds": int, "steps": int, "epochs": int}
BATCH = 2048
TAIL = 100          # the last steps of a round get no value target (their returns are cut short)


def validate_warm_start(entry, algo, backend):
    """The warm start's settings with defaults, or a ValueError that says what is wrong."""
    if algo != "ppo":
        raise ValueError(f"warm_start teaches a plain PPO policy, not {algo}")
    if backend != "sb3":
        raise ValueError("warm_start needs the sb3 backend (it fits the torch policy); on sbx set warm_start: null "
                         "to train without it")
    if not isinstance(entry, dict) or set(entry) - set(KEYS):
        raise ValueError(f"warm_start must be a mapping of {sorted(KEYS)}, got {entry!r}")
    settings = {"law": None, "rounds": 4, "steps": 1500, "epochs": 10, **entry}
    for key, kind in KEYS.items():
        if not isinstance(settings[key], kind) or (kind is int and settings[key] < 1):
            raise ValueError(f"warm_start.{key} must be {'a positive integer' if kind is int else 'a law name'}, "
                             f"got {settings[key]!r}")
    if settings["steps"] <= TAIL:
        raise ValueError(f"warm_start.steps must exceed {TAIL} (the value targets of a round's last steps are cut)")
    return settings


def discounted_returns(rewards, dones, gamma):
    """(T, n) returns of each step within the flown round, restarting after each done."""
    out = np.zeros_like(rewards)
    running = np.zeros(rewards.shape[1])
    for t in range(len(rewards) - 1, -1, -1):
        running = rewards[t] + gamma * running * (1.0 - dones[t])
        out[t] = running
    return out


def fly_round(model, law, steps, by_law):
    """One round in the model's training envs: (raw observations, law actions, value targets), flat, the
    last TAIL steps' observations without a value target (NaN)."""
    venv = model.get_env()
    obs = venv.reset()
    raw, labels, rewards, dones = [], [], [], []
    for _ in range(steps):
        label, _ = law.predict(obs)
        raw.append(venv.get_original_obs())
        labels.append(np.asarray(label, dtype=np.float32))
        action = label if by_law else model.predict(obs, deterministic=True)[0]
        obs, reward, done, _ = venv.step(action)
        rewards.append(reward)
        dones.append(done)
    targets = discounted_returns(np.asarray(rewards, dtype=np.float64), np.asarray(dones, dtype=np.float64),
                                 model.gamma)
    targets[-TAIL:] = np.nan
    width = raw[0].shape[1]
    return np.reshape(raw, (-1, width)), np.reshape(labels, (-1, labels[0].shape[1])), targets.reshape(-1)


def fit(model, raw, labels, targets, epochs, rng):
    """Epochs of minibatch Adam on the actor's mean (MSE to the labels) and the critic (MSE to the
    targets where given); returns the last epoch's mean actor and critic losses."""
    import torch

    policy = model.policy
    obs = torch.as_tensor(model.get_env().normalize_obs(raw), dtype=torch.float32)
    act = torch.as_tensor(np.clip(labels, -1.0, 1.0), dtype=torch.float32)
    ret = torch.as_tensor(targets, dtype=torch.float32)
    optimizer = torch.optim.Adam(policy.parameters(), lr=1e-3)
    for _ in range(epochs):
        losses = []
        for batch in np.array_split(rng.permutation(len(obs)), max(1, len(obs) // BATCH)):
            features = policy.extract_features(obs[batch])
            latent_pi, latent_vf = policy.mlp_extractor(features)
            actor = torch.mean((policy.action_net(latent_pi) - act[batch]) ** 2)
            value, given = policy.value_net(latent_vf).squeeze(-1), torch.isfinite(ret[batch])
            critic = torch.mean((value[given] - ret[batch][given]) ** 2)
            optimizer.zero_grad()
            (actor + critic).backward()
            optimizer.step()
            losses.append((actor.detach().item(), critic.detach().item()))
    return np.mean(losses, axis=0).tolist()


def action_gap(model, raw, labels):
    """Mean |policy action - law action| over a round's states (both clipped to the action box), with
    the policy as it was when the round was flown: on round 0 the untrained policy on the law's states, later
    the policy on the states it reached itself (the error DAgger corrects)."""
    actions, _ = model.predict(model.get_env().normalize_obs(raw), deterministic=True)
    return float(np.mean(np.abs(np.clip(actions, -1.0, 1.0) - np.clip(labels, -1.0, 1.0))))


def warm_start(model, env_id, settings, seed, run):
    """Teach `model` (SB3 PPO on its VecNormalize training envs) the law of `settings`; the record goes to
    `run`/warm_start.json."""
    from agents.hybrid import reference_factory

    law = reference_factory(env_id, settings["law"])(model.get_env().unwrapped)
    rng = np.random.default_rng(seed)
    data, record = [], []
    for k in range(settings["rounds"]):
        data.append(fly_round(model, law, settings["steps"], by_law=k == 0))
        gap = action_gap(model, *data[-1][:2])
        raw, labels, targets = (np.concatenate(parts) for parts in zip(*data, strict=True))
        actor, critic = fit(model, raw, labels, targets, settings["epochs"], rng)
        record.append({"round": k, "flown_by": "law" if k == 0 else "policy", "samples": len(raw),
                       "action_gap_before_fit": gap, "actor_mse": actor, "critic_mse": critic})
    env_steps = settings["rounds"] * settings["steps"] * model.get_env().num_envs
    (run / "warm_start.json").write_text(json.dumps({"settings": settings, "env_steps": env_steps,
                                                     "rounds": record}, indent=1))
    return env_steps
