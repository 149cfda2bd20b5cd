"""Intrinsic parameters x_int of the paper's Table I: sampling and normalisation.

The ranges live in ``domain_rand.params`` of the task YAML (training and testing
columns of Table I); ``domain_rand.mode`` picks the column, or ``nominal`` for the
centre of the training range (deterministic checks).  The order of the 35
dimensions of x_int is ``X_INT_LAYOUT``.
"""
from __future__ import annotations

from typing import Mapping

import numpy as np

from papl.config import is_number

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
# one name per column: "payload_mass", "com_shift[0]", ..., "joint_kp[11]", ...
X_INT_NAMES: tuple[str, ...] = tuple(n if dim == 1 else f"{n}[{i}]" for n, dim in X_INT_LAYOUT for i in range(dim))


def parameter_groups(names) -> dict:
    """{parameter: its x_int columns} from column names: each column its own, but the 12 per-joint gains of a
    kind (joint_kp, joint_kd) one parameter (the diagnostics' grouping: x_int_violations.py, probe_x_int.py)."""
    out: dict = {}
    for j, n in enumerate(names):
        base = str(n).split("[")[0]
        out.setdefault(base if base in ("joint_kp", "joint_kd") else str(n), []).append(j)
    return out


def range_thirds(x, low: float, high: float) -> np.ndarray:
    """0, 1, 2: the lower, middle and upper third of [low, high] each value of ``x`` falls in (values outside
    count in the outer thirds; an edge belongs to the third above it) -- the diagnostics' bins."""
    edges = np.linspace(low, high, 4)
    return np.clip(np.digitize(np.asarray(x, float), edges[1:-1]), 0, 2)


MODES = ("train", "test", "nominal")


def _draw_range(name: str, r, dim: int) -> tuple:
    """``domain_rand.draw_ranges.<name>`` as per-column (low (dim,), high (dim,)): one [low, high] for every
    column, or (a parameter of several columns: com_shift) one [low, high] per column, e.g. com_shift
    [[-0.1, 0.1], [0.03, 0.1], [-0.1, 0.1]] for draws with the CoM shifted left only (session 24)."""
    def pair(x) -> bool:
        return isinstance(x, (list, tuple)) and len(x) == 2 and all(is_number(v) for v in x) and x[0] <= x[1]
    if pair(r):
        return np.full(dim, float(r[0])), np.full(dim, float(r[1]))
    if dim > 1 and isinstance(r, (list, tuple)) and len(r) == dim and all(pair(x) for x in r):
        return np.array([x[0] for x in r], float), np.array([x[1] for x in r], float)
    per = f", or {dim} such pairs (one per column)" if dim > 1 else ""
    raise ValueError(f"domain_rand.draw_ranges.{name} must be [low, high] with low <= high{per}, got {r}")


class DomainRandomizer:
    """Draws x_int per environment and normalises it for the network (train range -> [-1, 1])."""

    def __init__(self, params_cfg: Mapping, mode: str, draw_ranges: Mapping | None = None,
                 draw_ranges_share: float = 1.0):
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
        # training aid (issue 11, session 22; base.yaml: domain_rand.draw_ranges): these parameters are drawn
        # from their own [low, high] in training, whatever the column and its share; normalise() keeps Table I's
        self.draw_low, self.draw_high = self.train_low.copy(), self.train_high.copy()
        self.drawn_apart = np.zeros(X_INT_DIM, bool)
        for name, r in dict(draw_ranges or {}).items():
            if name not in self.slices:
                raise ValueError(f"domain_rand.draw_ranges: unknown parameter {name!r}; one of {names}")
            lo_r, hi_r = _draw_range(name, r, self.slices[name].stop - self.slices[name].start)
            self.draw_low[self.slices[name]], self.draw_high[self.slices[name]] = lo_r, hi_r
            self.drawn_apart[self.slices[name]] = True
        # training aid (issue 11, session 30; base.yaml: domain_rand.draw_ranges_share): the share of draws that take
        # draw_ranges; the others take the (widened) column, so a hard corner is trained beside the rest
        if not 0.0 <= float(draw_ranges_share) <= 1.0:
            raise ValueError(f"domain_rand.draw_ranges_share must be in [0, 1], got {draw_ranges_share}")
        self.draw_ranges_share = float(draw_ranges_share)
        if mode == "train" and self.draw_ranges_share < 1.0 and not self.drawn_apart.any():
            raise ValueError(f"domain_rand.draw_ranges_share {draw_ranges_share} has no domain_rand.draw_ranges to share")

    def sample(self, rngs, share: float = 0.0) -> np.ndarray:
        """(len(rngs), 35) raw parameters drawn uniformly from the selected column of Table I,
        one row from each environment's own generator.  ``share`` (mode train only; a training aid,
        base.yaml: domain_rand.test_share): each range widened that share of the way from the training
        column's ends to the testing column's (0: the training column, 1: the testing column).  In mode train
        the parameters of ``draw_ranges`` come from their own ranges instead, in every row, or (``draw_ranges_share``
        below 1) in a row with that chance, decided by one more number of the row's generator, drawn first."""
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
        if not len(rngs):
            return np.zeros((0, X_INT_DIM))
        if self.mode == "train" and self.drawn_apart.any():
            alo, ahi = np.where(self.drawn_apart, self.draw_low, lo), np.where(self.drawn_apart, self.draw_high, hi)
            if self.draw_ranges_share >= 1.0:
                lo, hi = alo, ahi
            else:                                   # per row: draw_ranges with the share's chance, else the column
                return np.stack([r.uniform(alo, ahi) if r.random() < self.draw_ranges_share else r.uniform(lo, hi)
                                 for r in rngs])
        return np.stack([r.uniform(lo, hi) for r in rngs])

    def normalise(self, x: np.ndarray) -> np.ndarray:
        """Map the training range of each dimension to [-1, 1] (test values may fall outside)."""
        half = 0.5 * (self.train_high - self.train_low)
        half = np.where(half > 0, half, 1.0)
        return (x - 0.5 * (self.train_high + self.train_low)) / half

    def denormalise(self, x: np.ndarray) -> np.ndarray:
        """The inverse of ``normalise``: raw Table I values from normalised ones."""
        half = 0.5 * (self.train_high - self.train_low)
        half = np.where(half > 0, half, 1.0)
        return 0.5 * (self.train_high + self.train_low) + half * x

    def get(self, x: np.ndarray, name: str) -> np.ndarray:
        """The columns of parameter ``name`` from raw x_int (N, 35); 1-dim parameters come back as (N,)."""
        out = x[:, self.slices[name]]
        return out[:, 0] if out.shape[1] == 1 else out


class FailureReplay:
    """Redraw a share of resets from the x_int of recent episodes that fell (issue 11, session 18; a
    training aid, not in the paper; base.yaml: domain_rand.failure_replay).

    The testing column's falls concentrate in a corner of Table I (scripts/violation_factors.py:
    a trunk CoM shifted right), which uniform draws visit no more often than any other.  As
    Prioritized Level Replay (Jiang et al. 2021) replays the levels an agent does worst on, this keeps
    the newest ``buffer`` draws whose episodes ended in a fall (time-outs and blow-ups excluded) and
    gives each reset, with ``probability``, one of them instead of a fresh draw.  A draw that falls
    again re-enters, so the persistently hard draws are replayed most.  Draws kept under an earlier
    test-column share lie inside the current ranges (the share only rises).  The buffer belongs to
    each environment process and is not checkpointed: a resumed run refills it within a few hundred steps."""

    def __init__(self, probability: float, buffer: int):
        if not 0.0 <= float(probability) <= 1.0 or int(buffer) < 1:
            raise ValueError(f"domain_rand.failure_replay needs 0 <= probability <= 1 and buffer >= 1, "
                             f"got probability {probability}, buffer {buffer}")
        self.probability, self.size = float(probability), int(buffer)
        self.kept = np.zeros((0, X_INT_DIM))
        self.replayed = 0                         # resets given a kept draw (logged)

    @classmethod
    def from_config(cls, domain_cfg):
        c = domain_cfg.failure_replay
        return cls(c.probability, c.buffer) if c.enabled else None

    def record(self, x_fallen: np.ndarray) -> None:
        """Keep the draws (rows of raw x_int) of episodes that just fell; the oldest leave first."""
        x_fallen = np.asarray(x_fallen, float).reshape(-1, X_INT_DIM)
        if len(x_fallen):
            self.kept = np.concatenate([self.kept, x_fallen])[-self.size:]

    def draw(self, x_fresh: np.ndarray, rngs) -> np.ndarray:
        """``x_fresh`` (len(rngs), 35) with each row replaced, at ``probability``, by a kept draw chosen
        uniformly; every choice from that environment's own generator."""
        if not len(self.kept) or not len(rngs):
            return x_fresh
        u = np.array([r.random() for r in rngs])
        pick = np.array([r.integers(len(self.kept)) for r in rngs])
        take = u < self.probability
        out = x_fresh.copy()
        out[take] = self.kept[pick[take]]
        self.replayed += int(take.sum())
        return out
