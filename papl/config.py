"""Task configurations: YAML files with inheritance and strict keys.

Every key is defined (and documented, in a comment beside it) in
``papl/configs/base.yaml``.  A task file names its parent with ``inherit:`` and
overrides keys of the parent; a key that the base does not define is an error
that names the key and lists the valid ones at that level.  Values are type
checked against the base (an int may stand for a float; ``null`` in the base
admits anything).
"""
from __future__ import annotations

import copy
import difflib
import os
from typing import Any, Iterable, Mapping

import yaml

CONFIG_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "configs")
BASE_FILE = "base.yaml"


class ConfigError(ValueError):
    """A configuration names a key that does not exist, or has a value of the wrong type."""


class Config(dict):
    """A nested dict whose keys can also be read as attributes (``cfg.sim.dt``)."""

    def __getattr__(self, name: str) -> Any:
        try:
            return self[name]
        except KeyError:
            raise AttributeError(f"config has no key {name!r}; keys: {sorted(self)}") from None

    def __setattr__(self, name: str, value: Any) -> None:
        if name not in self:
            raise ConfigError(f"config has no key {name!r}; keys: {sorted(self)}")
        self[name] = value

    def to_dict(self) -> dict:
        return {k: v.to_dict() if isinstance(v, Config) else copy.deepcopy(v) for k, v in self.items()}


def _wrap(d: Any) -> Any:
    if isinstance(d, Mapping):
        return Config({k: _wrap(v) for k, v in d.items()})
    return d


def _read_yaml(path: str) -> dict:
    if not os.path.isfile(path):
        raise ConfigError(f"config file not found: {path}")
    with open(path) as fh:
        data = yaml.safe_load(fh) or {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: top level must be a mapping, got {type(data).__name__}")
    return data


def _suggest(key: str, valid: Iterable[str]) -> str:
    close = difflib.get_close_matches(key, list(valid), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def is_number(value: Any) -> bool:
    """A config value that is an int or a float and not a bool (YAML's ``true`` is an int to Python): the
    test behind the checks of numeric lists and scalars (phase windows, draw ranges, gains, ramps)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _type_ok(base: Any, value: Any) -> bool:
    if base is None or value is None:
        return True
    if isinstance(base, bool) or isinstance(value, bool):
        return isinstance(base, bool) and isinstance(value, bool)
    if isinstance(base, float):
        return isinstance(value, (int, float))
    if isinstance(base, int):
        return isinstance(value, int)
    if isinstance(base, (list, tuple)):
        return isinstance(value, (list, tuple))
    return isinstance(value, type(base))


def open_paths(base: Mapping, where: str = "") -> set:
    """Dotted paths whose value in base.yaml is an empty mapping ``{}``: open tables such as the
    per-term reward scales, whose keys are validated by their user (the environment), not here."""
    out = set()
    for key, value in base.items():
        path = f"{where}.{key}" if where else key
        if isinstance(value, Mapping):
            out |= {path} if not value else open_paths(value, path)
    return out


def merge_strict(base: Mapping, override: Mapping, where: str = "", open_: set | frozenset = frozenset()) -> dict:
    """Return ``base`` updated by ``override``; every key of ``override`` must exist in ``base``
    (except under the open paths ``open_``)."""
    out = copy.deepcopy(dict(base))
    if where in open_:
        out.update(copy.deepcopy(dict(override)))
        return out
    for key, value in override.items():
        path = f"{where}.{key}" if where else key
        if key not in base:
            raise ConfigError(f"unknown config key {path!r}{_suggest(key, base)}; "
                              f"valid keys{' under ' + where if where else ''}: {sorted(base)}")
        bval = base[key]
        if isinstance(bval, Mapping) and (bval or path in open_):
            if not isinstance(value, Mapping):
                raise ConfigError(f"config key {path!r} must be a mapping, got {value!r}")
            out[key] = merge_strict(bval, value, path, open_)
        else:
            if not _type_ok(bval, value):
                raise ConfigError(f"config key {path!r} must be of type {type(bval).__name__} "
                                  f"(as in {BASE_FILE}), got {value!r}")
            if isinstance(bval, (list, tuple)) and len(bval) and len(value) != len(bval) \
                    and not isinstance(bval[0], (list, Mapping)) and key.endswith(("_range", "_xy")):
                raise ConfigError(f"config key {path!r} must have {len(bval)} entries, got {value!r}")
            out[key] = copy.deepcopy(value)
    return out


def _resolve_file(name_or_path: str) -> str:
    if os.path.isfile(name_or_path):
        return name_or_path
    candidate = os.path.join(CONFIG_DIR, name_or_path)
    if not candidate.endswith(".yaml"):
        candidate += ".yaml"
    return candidate


def load_config(name_or_path: str, overrides: Mapping | None = None) -> Config:
    """Load a task file, follow its ``inherit:`` chain down to ``base.yaml``, apply ``overrides``."""
    chain: list[dict] = []
    seen: set[str] = set()
    path = _resolve_file(name_or_path)
    while True:
        real = os.path.realpath(path)
        if real in seen:
            raise ConfigError(f"inheritance cycle through {path}")
        seen.add(real)
        data = _read_yaml(path)
        parent = data.pop("inherit", None)
        chain.append(data)
        if os.path.basename(path) == BASE_FILE and parent is None:
            break
        if parent is None:
            raise ConfigError(f"{path}: a task file must say 'inherit: <parent>.yaml' (ultimately {BASE_FILE})")
        path = os.path.join(os.path.dirname(path), parent)
    cfg = chain.pop()                      # base.yaml defines every key
    open_ = open_paths(cfg)
    for layer in reversed(chain):
        cfg = merge_strict(cfg, layer, "", open_)
    if overrides:
        cfg = merge_strict(cfg, overrides, "", open_)
    return _wrap(cfg)


_BASE_OPEN: set | None = None


def _base_open_paths() -> set:
    """open_paths of base.yaml, read once: the tables whose keys their user validates."""
    global _BASE_OPEN
    if _BASE_OPEN is None:
        _BASE_OPEN = open_paths(_read_yaml(os.path.join(CONFIG_DIR, BASE_FILE)))
    return _BASE_OPEN


def set_by_path(cfg: Config, dotted: str, value: Any) -> None:
    """Set ``cfg['a']['b'] = value`` for ``dotted == 'a.b'``, refusing unknown keys (a new key is
    allowed directly under an open table of base.yaml, e.g. ``domain_rand.draw_ranges.restitution``)."""
    parts = dotted.split(".")
    node = cfg
    for i, part in enumerate(parts):
        if i == len(parts) - 1 and isinstance(node, Mapping) and part not in node \
                and ".".join(parts[:i]) in _base_open_paths():
            node[part] = _wrap(value)
            return
        if not isinstance(node, Mapping) or part not in node:
            where = ".".join(parts[:i]) or "<top>"
            keys = sorted(node) if isinstance(node, Mapping) else []
            raise ConfigError(f"unknown config key {dotted!r}: {part!r} not under {where}; valid: {keys}")
        if i == len(parts) - 1:
            if dotted in _base_open_paths() and isinstance(value, Mapping):    # an open table, whole
                node[part] = _wrap(dict(value))
                return
            if not _type_ok(node[part], value):
                raise ConfigError(f"config key {dotted!r} must be of type {type(node[part]).__name__}, got {value!r}")
            node[part] = _wrap(value)
        else:
            node = node[part]


def apply_overrides(cfg: Config, items) -> None:
    """Apply command-line ``KEY=VALUE`` overrides (VALUE read as YAML), refusing unknown keys."""
    for item in items:
        if "=" not in item:
            raise ConfigError(f"--set wants KEY=VALUE, got {item!r}")
        key, value = item.split("=", 1)
        set_by_path(cfg, key, yaml.safe_load(value))
