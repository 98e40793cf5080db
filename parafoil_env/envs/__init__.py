"""Gymnasium environments of the 9-DOF parafoil model (registered on `import parafoil_env`)."""

from gymnasium.envs.registration import register, registry

from parafoil_env.envs.tasks import ENV_IDS, TASKS, task_for


def register_envs():
    """Register the three tasks. The time limit is the env's own (`max_episode_seconds`,
    the same at every frame skip), so the registry holds no step count; `env.spec`
    of a made env reports its limit in steps."""
    for task in TASKS.values():
        if task.env_id in registry:
            continue
        register(id=task.env_id, entry_point=f"parafoil_env.envs.env:{task.env_class()}",
                 vector_entry_point=f"parafoil_env.envs.env:{task.vector_env_class()}")


register_envs()

__all__ = ["ENV_IDS", "TASKS", "task_for", "register_envs"]
