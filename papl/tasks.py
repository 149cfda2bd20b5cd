"""Task registry behind ``--task``: a task name is a YAML file in papl/configs/ (legged_gym's registry)."""
from __future__ import annotations

from papl.config import Config, ConfigError, load_config

TASKS = {
    "papl": "papl.yaml",          # the full method (paper Sec. IV)
}


def task_names() -> list[str]:
    return sorted(TASKS)


def get_task_config(name: str, overrides: dict | None = None) -> Config:
    if name not in TASKS:
        raise ConfigError(f"unknown task {name!r}; valid tasks: {task_names()}")
    return load_config(TASKS[name], overrides)
