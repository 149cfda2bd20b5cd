#!/usr/bin/env python
"""Where in the clock's cycle the protocol's violations happen, finer than evaluate.py's four windows
(issue 11, session 23): the phase of each violation in bins of --bin (units of pi) and the time of the
trial it happened at, pooled over evaluation folders (evaluate.py --save_trials).

  python scripts/fall_phases.py docs/results/<eval A> docs/results/<eval B> ... [--bin 0.1]

Prints one row per phase bin (violations, share, the window its middle lies in) and the violations by the
clock's cycle they happened in (t // T_phi, T_phi read from each folder's summary.json: the protocol's 10 s),
then by window and occurrence (session 41): the k-th time that window came round in the trial, counted from
the clock's start phi_0 (summary.json's phase0; 0: the window the trial started in; none for a held clock,
evaluate.py --hold_phase).  With the protocol's
phi_0 = pi, occurrence 1 of the mount window is the first hop onto the deck after the first push from rest,
occurrence 1 of the dismount the first step off a rolling deck.  Then a JSON summary as its last line.
"""
import argparse
import json
import math
import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from papl.envs.phase_windows import VIOLATION_WINDOWS, violation_window  # noqa: E402


def load_violations(folders: list[str]) -> tuple[np.ndarray, np.ndarray, np.ndarray, int, np.ndarray]:
    """The phase (rad, mod 2 pi), the time (s) and the clock's cycle (t // T_phi; -1 where a folder has no
    summary.json with its protocol's phase_period) of every violation in ``folders``' trials.npz, the
    number of trials read, and each violation's occurrence of its window (``window_occurrence``; -1 without
    the protocol's phase_period and phase0)."""
    phases, times, cycles, trials, occurrences = [], [], [], 0, []
    for d in folders:
        path = os.path.join(d, "trials.npz")
        if not os.path.isfile(path):
            raise FileNotFoundError(f"{path} not found: evaluate.py --save_trials writes it")
        z = np.load(path, allow_pickle=True)
        v = z["violated"].astype(bool)
        trials += len(v)
        phases.append(np.mod(z["violation_phase"][v], 2 * math.pi))
        times.append(z["violation_time_s"][v])
        protocol = {}
        summary = os.path.join(d, "summary.json")
        if os.path.isfile(summary):
            with open(summary) as fh:
                protocol = json.load(fh).get("protocol") or {}
        period, phase0 = protocol.get("phase_period"), protocol.get("phase0")
        cycles.append(np.floor(times[-1] / period).astype(int) if period else np.full(int(v.sum()), -1))
        running = period and phase0 is not None and protocol.get("hold_phase") is None   # a held clock: no occurrences
        occurrences.append(window_occurrence(phases[-1], times[-1], period, phase0)
                           if running else np.full(int(v.sum()), -1))
    return (np.concatenate(phases), np.concatenate(times), np.concatenate(cycles), trials,
            np.concatenate(occurrences))


def window_occurrence(phase: np.ndarray, time_s: np.ndarray, period: float, phase0: float) -> np.ndarray:
    """How many times the window of each violation (``violation_window`` of its phase, rad) had begun
    between the trial's start (the clock at ``phase0``, running at 2 pi / ``period``) and the violation at
    ``time_s``: 1 for the first time it comes round, 0 for the window the clock started in."""
    starts = {name: a * math.pi for name, a, _ in VIOLATION_WINDOWS}
    unwrapped = phase0 + 2.0 * math.pi * np.asarray(time_s, float) / period
    # snapped to the recorded phase (the nearest unwrapped angle equal to it mod 2 pi), so that a fall recorded
    # just inside a window's start is counted in that window's occurrence whatever the time's rounding
    phase = np.asarray(phase, float)
    unwrapped = unwrapped + np.mod(phase - unwrapped + math.pi, 2 * math.pi) - math.pi
    out = np.zeros(len(unwrapped), int)
    for i, (w, psi) in enumerate(zip(violation_window(phase), unwrapped)):
        a = starts[w]
        out[i] = int(math.floor((psi - a) / (2 * math.pi)) - math.floor((phase0 - a) / (2 * math.pi)))
    return out


def phase_histogram(phase: np.ndarray, bin_pi: float) -> list[dict]:
    """Violations per phase bin of ``bin_pi`` x pi, each with the window its middle lies in."""
    n = int(round(2.0 / bin_pi))
    if n < 1 or abs(n * bin_pi - 2.0) > 1e-9:
        raise ValueError(f"--bin must divide 2 (units of pi), got {bin_pi}")
    counts = np.histogram(phase / math.pi, bins=n, range=(0.0, 2.0))[0]
    mids = (np.arange(n) + 0.5) * bin_pi * math.pi
    return [{"from_pi": round(i * bin_pi, 6), "to_pi": round((i + 1) * bin_pi, 6), "violations": int(c),
             "window": str(w)} for i, (c, w) in enumerate(zip(counts, violation_window(mids)))]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("folders", nargs="+", help="evaluate.py --out folders with trials.npz")
    p.add_argument("--bin", type=float, default=0.1, help="bin width, units of pi (must divide 2)")
    a = p.parse_args(argv)
    try:
        phase, t, cycle, trials, occurrence = load_violations(a.folders)
        rows = phase_histogram(phase, a.bin)
    except (FileNotFoundError, ValueError, KeyError) as e:
        sys.exit(f"error: {e}")
    total = max(len(phase), 1)
    print(f"{len(phase)} violations in {trials} trials of {len(a.folders)} evaluations")
    print("phase/pi      violations  share  window")
    for r in rows:
        print(f"{r['from_pi']:4.2f}-{r['to_pi']:4.2f}  {r['violations']:10d}  {r['violations'] / total:5.3f}  {r['window']}")
    by_cycle = {int(c): int((cycle == c).sum()) for c in np.unique(cycle)}
    print("by cycle (t // T_phi; -1: no summary.json): " + ", ".join(f"{c}: {n}" for c, n in by_cycle.items()))
    windows = violation_window(phase)
    by_occurrence = {name: {int(k): int(((windows == name) & (occurrence == k)).sum())
                            for k in np.unique(occurrence[windows == name])}
                     for name, _, _ in VIOLATION_WINDOWS}
    print("by window and occurrence (1: the first time it comes round; 0: the window the clock started in; "
          "-1: no protocol in summary.json, or the clock held):")
    for name, counts in by_occurrence.items():
        print(f"  {name:9s} " + ", ".join(f"{k}: {n}" for k, n in counts.items()))
    print(json.dumps({"folders": a.folders, "by_cycle": by_cycle, "by_occurrence": by_occurrence, "trials": trials, "violations": int(len(phase)), "bin_pi": a.bin,
                      "bins": rows, "times_s": [round(float(x), 2) for x in t]}))


if __name__ == "__main__":
    main()
