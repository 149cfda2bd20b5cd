"""A run's folder, as train.py, merge_experts.py and the other trainers write it."""
from __future__ import annotations

import datetime
import os

import yaml


def new_run_dir(log_root: str, task: str, run_name: str | None, cfg, world: int = 1, note: str = "") -> str:
    """``<log_root>/<task>/<date_time>[_<run_name>]/`` with config.yaml (the resolved config, with its task
    and the number of ranks that train it) and git.txt (the commit it ran from, then ``note``)."""
    from papl.utils.gitinfo import git_state
    stamp = datetime.datetime.now().strftime("%Y-%m-%d_%H-%M-%S")
    log_dir = os.path.join(log_root, task, stamp + (f"_{run_name}" if run_name else ""))
    os.makedirs(log_dir, exist_ok=True)
    with open(os.path.join(log_dir, "config.yaml"), "w") as fh:
        yaml.safe_dump({"task": task, "world_size": world, **cfg.to_dict()}, fh, sort_keys=False)
    with open(os.path.join(log_dir, "git.txt"), "w") as fh:
        fh.write(git_state() + note)
    return log_dir
