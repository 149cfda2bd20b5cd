#!/usr/bin/env python
"""When the rider hops onto the deck in each clock cycle, and how often a cycle falls after each timing (issue 11).

Reads the per-step traces that ``trace_falls.py --trace_out`` writes (every trial's phase, feet on the deck and
terminations).  For every cycle of every trial that is alive when the clock reaches 1.4 pi (PUSHING's second
half), the hop is the first step in [1.4 pi, 2.2 pi) with at least --feet feet on the deck; the cycle falls if
the trial ends before the clock reaches 0.6 pi of the CARVING that follows (the mount and the first half of the
carve, where a failed hop ends).  The clock is unwrapped, so any T_phi and phi_0 are read from the phase itself.

  python scripts/hop_timing.py docs/results/<trace>.npz [more traces: pooled]

Prints the cycles and their falls by the hop's phase (0.1 pi bins, "none": no hop in the window) and by cycle
index; the last line is a JSON summary.
"""
import argparse
import json
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from papl.envs.phase_windows import VIOLATION_WINDOWS  # noqa: E402

MOUNT_END = {name: end for name, _, end in VIOLATION_WINDOWS}["mount"]      # 2.2: the mount window's end
HOP_WINDOW = (1.4, MOUNT_END)     # units of pi: PUSHING's second half and the mount window
FALL_BY = 2.6               # units of pi: a fall before this (0.6 pi of the next CARVING) counts against the hop


def hop_cycles(phase: np.ndarray, feet_on_deck: np.ndarray, ended: np.ndarray, feet: int = 3) -> list[dict]:
    """One record per (trial, cycle) alive at the cycle's 1.4 pi: {trial, cycle, hop (the phase in units of pi,
    in [1.4, 2.2), of the first step with >= feet on the deck; NaN: none), fell}.  Arrays (steps, trials)."""
    phase, feet_on_deck, ended = (np.asarray(x) for x in (phase, feet_on_deck, ended))
    if not (phase.shape == feet_on_deck.shape == ended.shape) or phase.ndim != 2:
        raise ValueError(f"phase, feet_on_deck and ended must be (steps, trials) arrays of one shape, got "
                         f"{phase.shape}, {feet_on_deck.shape}, {ended.shape}")
    ended = ended.astype(bool)
    steps = len(phase)
    cum = np.unwrap(phase, axis=0) / math.pi                  # units of pi, increasing
    end_step = np.where(ended.any(0), ended.argmax(0), steps)  # the first termination (the trial's violation)
    out = []
    for j in range(phase.shape[1]):
        e = int(end_step[j])
        c = np.where(np.arange(steps) < e, cum[:, j], np.inf)   # after the first termination the clock restarts
        k = int(np.floor((c[0] - HOP_WINDOW[0]) / 2.0)) + 1 if c[0] > HOP_WINDOW[0] else 0   # whole windows only
        while True:
            lo, hi = HOP_WINDOW[0] + 2 * k, HOP_WINDOW[1] + 2 * k
            start = int(np.searchsorted(c, lo))
            if start >= e:                  # ended (or the ride stopped) before this cycle's 1.4 pi
                break
            on = feet_on_deck[start:int(np.searchsorted(c, hi)), j] >= feet
            hop = float(c[start + int(on.argmax())] - 2 * k) if on.any() else math.nan
            by = int(np.searchsorted(c, FALL_BY + 2 * k))     # e where it ended first
            if by >= steps:                 # the ride stopped before the cycle could be judged
                break
            out.append({"trial": j, "cycle": k, "hop": hop, "fell": bool(by == e)})
            if by == e:
                break
            k += 1
    return out


def summarize(records: list[dict]) -> dict:
    """Cycles and falls by the hop's 0.1 pi bin ("none": no hop) and by cycle index."""
    by_bin, by_cycle = {}, {}
    for r in records:
        b = "none" if math.isnan(r["hop"]) else f"{math.floor(r['hop'] * 10 + 1e-9) / 10:.1f}"
        for table, key in ((by_bin, b), (by_cycle, str(r["cycle"]))):
            c = table.setdefault(key, {"cycles": 0, "fell": 0})
            c["cycles"] += 1; c["fell"] += int(r["fell"])
    hops = [r["hop"] for r in records if not math.isnan(r["hop"])]
    return {"cycles": len(records), "fell": sum(r["fell"] for r in records),
            "hop_median_pi": float(np.median(hops)) if hops else None,
            "by_hop_phase_pi": dict(sorted(by_bin.items())), "by_cycle": dict(sorted(by_cycle.items(), key=lambda t: int(t[0])))}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("traces", nargs="+", help="trace_falls.py --trace_out files (.npz), pooled")
    p.add_argument("--feet", type=int, default=3, help="feet on the deck that make a hop (1-4)")
    a = p.parse_args(argv)
    if not 1 <= a.feet <= 4:
        print(f"hop_timing.py: error: --feet must be 1-4, got {a.feet}", file=sys.stderr)
        return 2
    records = []
    for f in a.traces:
        try:
            d = np.load(f)
            recs = hop_cycles(d["phase"], d["feet_on_deck"], d["ended"], a.feet)
        except (OSError, KeyError, ValueError) as e:
            print(f"hop_timing.py: error: {f}: {e} (expected a trace_falls.py --trace_out file)", file=sys.stderr)
            return 2
        records += recs
    s = summarize(records)
    print(f"{'hop at (pi)':>12s} {'cycles':>7s} {'fell':>5s} {'share':>6s}")
    for b, c in s["by_hop_phase_pi"].items():
        print(f"{b:>12s} {c['cycles']:7d} {c['fell']:5d} {c['fell'] / c['cycles']:6.2f}")
    print(f"{'cycle':>12s} {'cycles':>7s} {'fell':>5s}")
    for b, c in s["by_cycle"].items():
        print(f"{b:>12s} {c['cycles']:7d} {c['fell']:5d}")
    s["traces"] = a.traces; s["feet"] = a.feet
    print(json.dumps(s))
    return 0


if __name__ == "__main__":
    sys.exit(main())
