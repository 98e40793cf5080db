"""The tasks, one module each: schema, compiled evaluation, starts (see `base.Task`)."""

from parafoil_env.envs.tasks.base import END_REASONS, RUNNING, Task
from parafoil_env.envs.tasks.heading import HeadingTask
from parafoil_env.envs.tasks.height_loss import HeightLossTask
from parafoil_env.envs.tasks.landing import LandingTask

TASKS = {cls.name: cls for cls in (HeadingTask, HeightLossTask, LandingTask)}
ENV_IDS = {name: cls.env_id for name, cls in TASKS.items()}


def task_for(env_id_or_name):
    """The Task class of an env id ("Parafoil9DOF-Heading-v0") or a task name ("heading")."""
    for cls in TASKS.values():
        if env_id_or_name in (cls.env_id, cls.name):
            return cls
    raise ValueError(f"unknown parafoil env id or task {env_id_or_name!r}; choose from {sorted(ENV_IDS.values())}")


__all__ = ["TASKS", "ENV_IDS", "task_for", "Task", "END_REASONS", "RUNNING", "HeadingTask", "HeightLossTask",
           "LandingTask"]
