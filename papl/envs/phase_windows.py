"""The clock's four phase windows a fall is counted in (Sec. IV-A's M(phi), the TRANSITION split at pi).

CARVING [0.2 pi, 0.8 pi), the dismount [0.8 pi, 1.2 pi), PUSHING [1.2 pi, 1.8 pi) and the mount
[1.8 pi, 0.2 pi): the protocol's violations (papl/eval/tracking.py) and the training's falls
(SkateEnv's ``Episode_Falls/<window>``) are counted by the same windows.
"""
from __future__ import annotations

import math

import numpy as np

from papl.config import is_number
from papl.utils.cli import numbers

# name -> [start, end) in units of pi
VIOLATION_WINDOWS = (("carving", 0.2, 0.8), ("dismount", 0.8, 1.2), ("pushing", 1.2, 1.8), ("mount", 1.8, 2.2))


def violation_window(phase) -> np.ndarray:
    """The VIOLATION_WINDOWS name of each phase (rad; NaN: "")."""
    u = np.mod(np.asarray(phase, float).ravel() / math.pi - 0.2, 2.0) + 0.2      # in [0.2, 2.2); NaN stays NaN
    out = np.array([""] * u.size, dtype=object)
    for name, a, b in VIOLATION_WINDOWS:                  # NaN is in none of them
        out[(u >= a) & (u < b)] = name
    return out


def in_phase_range(phase, lo_pi: float, hi_pi: float) -> np.ndarray:
    """Whether each clock phase (rad, any real) lies in [lo_pi pi, hi_pi pi), taken modulo 2 pi; lo_pi > hi_pi
    wraps through 0 ([1.8, 0.2]: the mount's window).  The BC term's ``runner.kickstart.phase_weights``
    (papl/runners/kickstart.py) and probe_lateral_offset.py's ``--phases`` select stretches of the clock by it."""
    u = np.mod(np.asarray(phase, float), 2 * math.pi) / math.pi
    return (u >= lo_pi) & (u < hi_pi) if lo_pi <= hi_pi else (u >= lo_pi) | (u < hi_pi)


def phase_entry_values(entries, phase, default) -> np.ndarray:
    """Each phase's (rad, any real) value under ``[[from, to, value], ...]`` (units of pi, as check_phase_entries
    returns them): the last entry whose [from pi, to pi) holds it (in_phase_range), ``default`` (a number or an
    array of the phases' shape) where none does.  runner.kickstart.phase_weights and command_offsets read it."""
    out = np.broadcast_to(np.asarray(default, float), np.shape(phase)).copy()
    for lo, hi, v in entries:
        out = np.where(in_phase_range(phase, lo, hi), float(v), out)
    return out


def check_phase_entries(entries, key: str, value: str, positive: bool = False,
                        signed: bool = False) -> list[tuple[float, float, float]]:
    """``[[from, to, value], ...]`` (units of pi; the config's stretches of the clock with a number each:
    runner.kickstart.phase_weights, runner.actor.phase_std_scales, runner.kickstart.command_offsets) checked and
    returned as tuples: three numbers (not bools), 0 <= from < to <= 2, the value >= 0 (``positive``: > 0 and
    finite; ``signed``: any finite number); a ValueError names ``key``."""
    out = []
    for e in entries or []:
        ok = (isinstance(e, (list, tuple)) and len(e) == 3
              and all(is_number(v) for v in e))
        if ok:
            lo, hi, v = (float(x) for x in e)
            ok = 0.0 <= lo < hi <= 2.0 and (math.isfinite(v) if signed else
                                             (v > 0 and math.isfinite(v)) if positive else v >= 0)
        if not ok:
            bound = "finite" if signed else "> 0 and finite" if positive else ">= 0"
            raise ValueError(f"{key} entries must be [from, to, {value}]: from, to and {value} must be numbers, "
                             f"0 <= from < to <= 2 (units of pi), {value} {bound}; got {e!r}")
        out.append((lo, hi, v))
    return out


def parse_phase_range(text: str, flag: str) -> tuple[float, float]:
    """``"LO,HI"`` (units of pi) as ``in_phase_range`` takes it: two different numbers (LO != HI), LO in [0, 2),
    HI in [0, 2]; LO > HI wraps through 0.  probe_lateral_offset.py's ``--phases`` and falls_by_x_int.py's ranges
    read it; a ValueError names ``flag`` and what is wrong."""
    r = numbers(text, flag)
    if len(r) != 2 or not (0.0 <= r[0] < 2.0 and 0.0 <= r[1] <= 2.0) or r[0] == r[1]:
        raise ValueError(f"{flag} takes LO,HI, two different numbers (LO != HI), LO in [0, 2), HI in [0, 2] "
                         f"(units of pi; LO > HI wraps through 0), got {text!r}")
    return r[0], r[1]
