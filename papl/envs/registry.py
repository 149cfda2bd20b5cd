"""The environment class of a task, resolved from ``env.class_name`` ("module:Class"), rsl-rl style."""
from __future__ import annotations

import importlib

from papl.config import ConfigError


def env_class(cfg):
    """The class named by ``cfg.env.class_name``; a name that does not resolve is a ConfigError."""
    name = cfg.env.class_name
    module, _, attr = str(name).partition(":")
    try:
        cls = getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError, ValueError):
        raise ConfigError(f"env.class_name {name!r} does not name a class ('package.module:Class')") from None
    from papl.envs.skate_env import SkateEnv
    if not (isinstance(cls, type) and issubclass(cls, SkateEnv)):
        raise ConfigError(f"env.class_name {name!r} is not a SkateEnv subclass")
    return cls
