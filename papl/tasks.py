"""Task registry behind ``--task``: a task name is a YAML file in papl/configs/ (legged_gym's registry)."""
from __future__ import annotations

from papl.config import Config, ConfigError, load_config

TASKS = {
    "papl": "papl.yaml",                      # the full method (paper Sec. IV)
    "papl_no_film": "papl_no_film.yaml",      # ablations of Fig. 6
    "papl_no_extero": "papl_no_extero.yaml",
    "papl_no_priv": "papl_no_priv.yaml",
    "papl_moe": "papl_moe.yaml",
    "papl_distill": "papl_distill.yaml",      # second stage: DAgger estimators (needs --teacher)
    "go1_walk": "go1_walk.yaml",              # control: the plain Go1 walking on flat ground (legged_gym's recipe)
}
DISTILL_TASKS = ("papl_distill",)
STAGE2_SECTIONS = ("camera", "distill")       # what a distillation task takes from its own file


RUN_KEYS = ("task", "world_size")            # what train.py writes into a run's config.yaml beside the config


def split_run_config(saved: dict | None) -> tuple[str | None, dict]:
    """A run's config.yaml (as loaded) -> (the task it stored or None, the config keys without ``RUN_KEYS``)."""
    saved = dict(saved or {})
    task = saved.get("task")
    return task, {k: v for k, v in saved.items() if k not in RUN_KEYS}


def run_task_config(saved: dict | None, default_task: str = "papl") -> tuple[str, Config]:
    """A run's config.yaml (as loaded) -> (its task, ``default_task`` where it stores none; that task's config with
    the stored keys set): the task's defaults fill in the keys a config saved before they were added lacks.  An
    unknown task or key is a ``ConfigError``."""
    task, keys = split_run_config(saved)
    task = task or default_task
    return task, get_task_config(task, keys)


def task_names() -> list[str]:
    return sorted(TASKS)


def get_task_config(name: str, overrides: dict | None = None) -> Config:
    if name not in TASKS:
        raise ConfigError(f"unknown task {name!r}; valid tasks: {task_names()}")
    return load_config(TASKS[name], overrides)


def train_cfg(cfg: Config) -> dict:
    """The rsl-rl train config of a task: ``cfg.runner`` with the scan encoder's grid filled in."""
    tc = cfg.runner.to_dict()
    for model in ("actor", "critic"):
        e = tc[model]["encoders"].get("x_scan")
        if e is not None:
            e["rows"] = e["rows"] or len(cfg.scan.x_points)
            e["cols"] = e["cols"] or len(cfg.scan.y_points)
    return tc


def distill_config(task: str, teacher_saved: dict) -> Config:
    """A distillation task's config: the teacher's stored config (its networks, rewards, environment),
    with ``camera`` and ``distill`` from the distillation task's own file."""
    saved = {k: v for k, v in split_run_config(teacher_saved)[1].items() if k not in STAGE2_SECTIONS}
    own = get_task_config(task)
    cfg = get_task_config(task, saved)
    for k in STAGE2_SECTIONS:
        cfg[k] = own[k]
    return cfg
