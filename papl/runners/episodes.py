"""``EpisodeTally``: the episodes that end while a policy rides, and the environment's logged figures.

Shared by the runners that roll out without rsl-rl's own bookkeeping (``DaggerRunner``, ``MergeRunner``)
and by ``merge_experts.py --ride_only``.
"""
from __future__ import annotations

import numpy as np


class EpisodeTally:
    """Per environment the running return and length; per ended episode (return, length, environment);
    the environment's per-step ``extras["log"]`` figures since the last ``clear`` (one report's worth:
    an iteration, a ride).  Returns and lengths run on across ``clear``."""

    def __init__(self, num_envs: int):
        self.ret, self.length = np.zeros(num_envs), np.zeros(num_envs)
        self.clear()

    def clear(self) -> None:
        self.ended, self.logs = [], []

    def record(self, rew, done, extras=None) -> None:
        done = done.cpu().numpy().astype(bool)
        self.ret += rew.cpu().numpy(); self.length += 1
        self.ended += [(self.ret[k], self.length[k], int(k)) for k in np.nonzero(done)[0]]
        self.ret[done] = 0.0; self.length[done] = 0
        if extras and extras.get("log"):
            self.logs.append(extras["log"])

    def episodes(self, envs: np.ndarray | None = None) -> tuple[float, float] | None:
        """(mean return, mean length) of the ended episodes, of the environments where the boolean
        ``envs`` is true (all by default); None where none ended."""
        eps = [e for e in self.ended if envs is None or envs[e[2]]]
        if not eps:
            return None
        return float(np.mean([e[0] for e in eps])), float(np.mean([e[1] for e in eps]))

    def log_means(self) -> dict:
        """Each logged key's mean over the recorded steps, of its finite values (None where it has none)."""
        out = {}
        for k in sorted({k for d in self.logs for k in d}):
            vals = [float(d[k]) for d in self.logs if k in d and np.isfinite(float(d[k]))]
            out[k] = float(np.mean(vals)) if vals else None
        return out
