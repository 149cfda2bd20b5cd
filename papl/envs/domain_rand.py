"""Intrinsic parameters x_int of the paper's Table I: sampling and normalisation.

The ranges live in ``domain_rand.params`` of the task YAML (training and testing
columns of Table I); ``domain_rand.mode`` picks the column, or ``nominal`` for the
centre of the training range (deterministic checks).  The order of the 35
dimensions of x_int is ``X_INT_LAYOUT``.
"""
from __future__ import annotations

from typing import Mapping

import numpy as np

# (name, dimensions), in the order of Table I.
X_INT_LAYOUT: tuple[tuple[str, int], ...] = (
    ("payload_mass", 1),      # kg, added to the trunk at its centre of mass
    ("com_shift", 3),         # m, trunk centre-of-mass shift (x, y, z) in the body frame
    ("friction", 1),          # robot's lateral friction coefficient (all links)
    ("restitution", 1),       # robot's restitution coefficient
    ("joint_kp", 12),         # leg-joint PD stiffness, per joint, N m/rad
    ("joint_kd", 12),         # leg-joint PD damping, per joint, N m s/rad
    ("deck_mass", 1),         # kg
    ("truck_kp", 1),          # truck-yaw PD stiffness, N m/rad
    ("truck_kd", 1),          # truck-yaw PD damping, N m s/rad
    ("bushing_kp", 1),        # bushing roll stiffness, N m/rad
    ("bushing_kd", 1),        # bushing roll damping, N m s/rad
)
X_INT_DIM = sum(d for _, d in X_INT_LAYOUT)
assert X_INT_DIM == 35
MODES = ("train", "test", "nominal")


class DomainRandomizer:
    """Draws x_int per environment and normalises it for the network (train range -> [-1, 1])."""

    def __init__(self, params_cfg: Mapping, mode: str):
        if mode not in MODES:
            raise ValueError(f"domain_rand.mode must be one of {MODES}, got {mode!r}")
        names = [n for n, _ in X_INT_LAYOUT]
        missing = [n for n in names if n not in params_cfg]
        extra = [n for n in params_cfg if n not in names]
        if missing or extra:
            raise ValueError(f"domain_rand.params must define exactly {names}; missing {missing}, unknown {extra}")
        self.mode = mode
        lo, hi, tlo, thi = [], [], [], []
        for name, dim in X_INT_LAYOUT:
            entry = params_cfg[name]
            for col in ("train", "test"):
                r = entry[col]
                if len(r) != 2 or not r[0] <= r[1]:
                    raise ValueError(f"domain_rand.params.{name}.{col} must be [low, high] with low <= high, got {r}")
            lo += [entry["train"][0]] * dim
            hi += [entry["train"][1]] * dim
            tlo += [entry["test"][0]] * dim
            thi += [entry["test"][1]] * dim
        self.train_low, self.train_high = np.array(lo, float), np.array(hi, float)
        self.test_low, self.test_high = np.array(tlo, float), np.array(thi, float)
        self.slices = {}
        i = 0
        for name, dim in X_INT_LAYOUT:
            self.slices[name] = slice(i, i + dim)
            i += dim

    def sample(self, rngs, share: float = 0.0) -> np.ndarray:
        """(len(rngs), 35) raw parameters drawn uniformly from the selected column of Table I,
        one row from each environment's own generator.  ``share`` (mode train only; a training aid,
        base.yaml: domain_rand.test_share): each range widened that share of the way from the training
        column's ends to the testing column's (0: the training column, 1: the testing column)."""
        if self.mode == "nominal":
            return np.tile(0.5 * (self.train_low + self.train_high), (len(rngs), 1))
        if not 0.0 <= share <= 1.0:
            raise ValueError(f"the testing column's share must be in [0, 1], got {share}")
        if share and self.mode != "train":
            raise ValueError(f"a share of the testing column widens the training column: domain_rand.mode is "
                             f"{self.mode!r}, not 'train'")
        lo, hi = (self.train_low, self.train_high) if self.mode == "train" else (self.test_low, self.test_high)
        if share:
            lo = lo + share * (self.test_low - lo)
            hi = hi + share * (self.test_high - hi)
        return np.stack([r.uniform(lo, hi) for r in rngs]) if len(rngs) else np.zeros((0, X_INT_DIM))

    def normalise(self, x: np.ndarray) -> np.ndarray:
        """Map the training range of each dimension to [-1, 1] (test values may fall outside)."""
        half = 0.5 * (self.train_high - self.train_low)
        half = np.where(half > 0, half, 1.0)
        return (x - 0.5 * (self.train_high + self.train_low)) / half

    def get(self, x: np.ndarray, name: str) -> np.ndarray:
        """The columns of parameter ``name`` from raw x_int (N, 35); 1-dim parameters come back as (N,)."""
        out = x[:, self.slices[name]]
        return out[:, 0] if out.shape[1] == 1 else out
