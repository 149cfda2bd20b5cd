"""Read the scalars of a training run from its tensorboard event files."""
from __future__ import annotations

import glob
import os


class NoEventsError(FileNotFoundError):
    """The directory has no tensorboard event file."""


def load_scalars(run_dir: str, wall_time: bool = False) -> dict:
    """``{tag: [(iteration, value), ...]}``, or ``(iteration, value, wall_time_s)`` triples."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
    if not glob.glob(os.path.join(run_dir, "events.out.tfevents.*")):
        raise NoEventsError(f"no tensorboard event file in {run_dir}")
    acc = EventAccumulator(run_dir, size_guidance={"scalars": 0})
    acc.Reload()
    if wall_time:
        return {t: [(e.step, e.value, e.wall_time) for e in acc.Scalars(t)] for t in acc.Tags()["scalars"]}
    return {t: [(e.step, e.value) for e in acc.Scalars(t)] for t in acc.Tags()["scalars"]}
