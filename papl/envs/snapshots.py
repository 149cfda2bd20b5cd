"""Recorded start states (``env.snapshot_start``; issue 11): where one policy leaves the robot, as the
start of the next skill's training (the mount from where the push ends, not from a reference pose).

A file holds N states, each relative to the board's frame S at that moment (``SkateEnv.frames``):
the trunk's position and roll-pitch-yaw in S, its velocity in S, the 12 joint angles, the board's
forward speed and the clock's phase.  A start puts the board level at the environment's origin with
that speed and the robot on it as recorded.  Optional (``DYNAMIC_SHAPES``, written by
record_starts.py since session 12): the joint velocities, the last action a_{t-1} (an actor input),
the deck's roll psi_D and the two axles' yaw delta_F, delta_R with their rates; a start restores them
too (at 0 where a file lacks them: then a start is the recorded pose, not its dynamics).  Why they
matter: where papl_wip's push ends, the deck is rolled under the right feet and a_{t-1} holds the
pushing pose; started at a_{t-1} = 0, the mount's expert mounts from states where, with papl_wip's
a_{t-1}, it holds the stance (docs/RESULTS.md, session 12).
Optional too (``CONDITION_SHAPES``, written by record_starts.py since session 45): ``x_int``, the domain
parameters (Table I, raw) the state was reached under; ``env.snapshot_start.restore_x_int`` starts the episode
under them, so that a state reached with, say, the trunk's CoM shifted left is not resumed under another draw;
since session 46 also ``command``, the (c_v, c_omega) the state was ridden under, which
``env.snapshot_start.restore_command`` holds at the start (a board pushed to 1.4 m/s is not resumed under c_v 0.3).
Written by ``scripts/record_starts.py`` (numpy ``.npz``).
"""
from __future__ import annotations

import json
import os

import numpy as np

from papl.envs.domain_rand import X_INT_DIM

SNAPSHOT_SHAPES = {"body_pos_S": 3, "body_rpy_S": 3, "body_vel_S": 3, "q": 12, "board_speed": 0, "phase": 0}
DYNAMIC_SHAPES = {"qd": 12, "last_action": 12, "board_q": 3, "board_qd": 3}     # optional: psi_D, delta_F, delta_R
CONDITION_SHAPES = {"x_int": X_INT_DIM,         # optional: the domain parameters the state was recorded under
                    "command": 2}                # and the command (c_v, c_omega) it was ridden under (session 46)
OPTIONAL_SHAPES = DYNAMIC_SHAPES | CONDITION_SHAPES


ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def resolve_snapshot_file(path: str) -> str:
    """``path`` as given where it exists (or is absolute), else relative to the repository root."""
    if not path or os.path.isabs(path) or os.path.exists(path):
        return path
    return os.path.join(ROOT, path)


def save_snapshots(path: str, states: dict, meta: dict | None = None) -> None:
    """Write ``states`` (SNAPSHOT_SHAPES' arrays, one row per state) and ``meta`` (JSON) atomically."""
    check_snapshots(states, path)
    tmp = f"{path}.tmp.npz"
    keys = [k for k in (*SNAPSHOT_SHAPES, *OPTIONAL_SHAPES) if k in states]
    np.savez(tmp, meta=np.array(json.dumps(meta or {})), **{k: np.asarray(states[k], np.float64) for k in keys})
    os.replace(tmp, path)


def load_snapshots(path: str) -> dict:
    """The states of a snapshot file, checked; a clear error naming the file and what is wrong."""
    if not path:
        raise ValueError("env.snapshot_start.file is empty: name a file written by scripts/record_starts.py")
    if not os.path.isfile(path):
        raise ValueError(f"env.snapshot_start.file {path!r} not found (scripts/record_starts.py writes one)")
    try:
        with np.load(path, allow_pickle=False) as z:
            states = {k: np.array(z[k]) for k in z.files if k != "meta"}
    except Exception as e:  # not an npz, truncated
        raise ValueError(f"env.snapshot_start.file {path!r} cannot be read: {e}") from None
    check_snapshots(states, path)
    return states


def check_snapshots(states: dict, where: str) -> None:
    missing = [k for k in SNAPSHOT_SHAPES if k not in states]
    if missing:
        raise ValueError(f"snapshot states {where!r} lack {missing} (need {list(SNAPSHOT_SHAPES)})")
    n = len(np.asarray(states["phase"]))
    if n == 0:
        raise ValueError(f"snapshot states {where!r} hold no state")
    unknown = [k for k in states if k not in SNAPSHOT_SHAPES and k not in OPTIONAL_SHAPES]
    if unknown:
        raise ValueError(f"snapshot states {where!r} hold unknown arrays {unknown} "
                         f"(known: {list(SNAPSHOT_SHAPES) + list(OPTIONAL_SHAPES)})")
    for k, d in (SNAPSHOT_SHAPES | OPTIONAL_SHAPES).items():
        if k not in states:
            continue
        a = np.asarray(states[k])
        want = (n, d) if d else (n,)
        if a.shape != want:
            raise ValueError(f"snapshot states {where!r}: {k} has shape {a.shape}, expected {want}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"snapshot states {where!r}: {k} holds NaN or inf")
