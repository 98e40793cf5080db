"""Gymnasium environments of the 9-DOF parafoil model (registered on `import parafoil_env`)."""

from gymnasium.envs.registration import register, registry

from parafoil_env.envs.tasks import TASKS

ENV_IDS = {"heading": "Parafoil9DOF-Heading-v0", "height_loss": "Parafoil9DOF-HeightLoss-v0",
           "landing_zone": "Parafoil9DOF-LandingZone-v0"}
_CLASSES = {"heading": "HeadingEnv", "height_loss": "HeightLossEnv", "landing_zone": "LandingZoneEnv"}


def register_envs():
    """Register the three tasks (50 Hz steps; max_episode_steps at frame_skip 1)."""
    for task, env_id in ENV_IDS.items():
        if env_id in registry:
            continue
        register(id=env_id, entry_point=f"parafoil_env.envs.env:{_CLASSES[task]}",
                 vector_entry_point=f"parafoil_env.envs.env:{task}_vector_env",
                 max_episode_steps=int(round(TASKS[task].max_episode_seconds / 0.02)))


register_envs()
