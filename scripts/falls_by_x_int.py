#!/usr/bin/env python
"""The protocol's violations by one domain parameter and by phase (issue 11, sessions 44-45): the trials of
evaluation folders (evaluate.py --save_trials) pooled, cut into bins of one x_int column (Table I's raw
value; by default the trunk's lateral CoM shift c_y, ``com_shift[1]``), and in each bin the trials, the
violations, their rate, and the violations whose phase lies in each of --phases' ranges (units of pi,
``LO,HI`` pairs separated by ``;``; papl/envs/phase_windows.py: in_phase_range, so LO > HI wraps through 0:
``1.8,0.2`` is the mount's window).

  python scripts/falls_by_x_int.py docs/results/<eval A>_seed0 docs/results/<eval A>_seed1 \\
      [--column "com_shift[1]"] [--edges=-0.1,-0.05,0,0.05,0.1] [--phases "0,1.6;1.6,1.8;1.8,2.0"] [--c_v 1.0]

--c_v keeps the trials of that commanded speed alone (session 46: the left shift's hop falls most at c_v 1.0).
Values outside the edges are counted in the end bins.  One row per bin on stdout, a JSON summary as the last line.
"""
import argparse
import json
import math
import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from papl.envs.phase_windows import in_phase_range, parse_phase_range  # noqa: E402
from papl.utils.cli import numbers  # noqa: E402


def parse_phases(text: str) -> list[tuple[float, float]]:
    """``"0,1.6;1.6,1.8"`` -> [(0, 1.6), (1.6, 1.8)] (units of pi; phase_windows.parse_phase_range each)."""
    return [parse_phase_range(part, "--phases") for part in text.split(";")]


def load_trials(folders: list[str], column: str, c_v: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The column's value, whether the trial violated, and the violation's phase (rad) of every trial (of the
    trials commanded c_v alone, where given)."""
    values, violated, phase = [], [], []
    for d in folders:
        path = os.path.join(d, "trials.npz")
        if not os.path.isfile(path):
            raise FileNotFoundError(f"{path} not found: evaluate.py --save_trials writes it")
        z = np.load(path, allow_pickle=True)
        names = [str(n) for n in z["x_int_names"]]
        if column not in names:
            raise ValueError(f"{path}: no x_int column {column!r}; one of {names}")
        keep = np.ones(len(z["violated"]), bool) if c_v is None else np.isclose(z["command"][:, 0], c_v, atol=1e-6)
        values.append(z["x_int"][keep, names.index(column)])
        violated.append(z["violated"][keep].astype(bool))
        phase.append(np.mod(z["violation_phase"][keep], 2 * math.pi))
    if c_v is not None and not sum(len(v) for v in values):
        raise ValueError(f"--c_v {c_v}: no trial of {folders} was commanded that speed")
    return np.concatenate(values), np.concatenate(violated), np.concatenate(phase)


def falls_by_bin(values, violated, phase, edges, phases) -> list[dict]:
    """One row per bin of ``edges``: trials, violations, rate and the violations in each phase range."""
    b = np.clip(np.searchsorted(edges, values, side="right") - 1, 0, len(edges) - 2)
    rows = []
    for k in range(len(edges) - 1):
        m = b == k
        v = violated & m
        rows.append({"low": edges[k], "high": edges[k + 1], "trials": int(m.sum()), "violations": int(v.sum()),
                     "rate": round(float(v.sum() / m.sum()), 4) if m.any() else None,
                     "by_phase": [int((v & in_phase_range(phase, lo, hi)).sum()) for lo, hi in phases]})
    return rows


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("folders", nargs="+", help="evaluate.py --out folders with trials.npz")
    p.add_argument("--column", default="com_shift[1]", help="the x_int column (papl/envs/domain_rand.py X_INT_NAMES)")
    p.add_argument("--edges", default="-0.1,-0.05,0,0.05,0.1", help="the bins' edges, increasing (the column's units)")
    p.add_argument("--phases", default="0,1.6;1.6,1.8;1.8,2.0", help="phase ranges LO,HI (units of pi), ';' between")
    p.add_argument("--c_v", type=float, help="the trials commanded this c_v (m/s) alone")
    a = p.parse_args(argv)
    try:
        edges = numbers(a.edges, "--edges")
        if len(edges) < 2 or any(hi <= lo for lo, hi in zip(edges, edges[1:])):
            raise ValueError(f"--edges must be at least two increasing numbers, got {a.edges!r}")
        phases = parse_phases(a.phases)
        values, violated, phase = load_trials(a.folders, a.column, a.c_v)
    except (FileNotFoundError, ValueError, KeyError) as e:
        sys.exit(f"error: {e}")
    rows = falls_by_bin(values, violated, phase, edges, phases)
    ranges = ", ".join(f"{lo:g}-{hi:g} pi" for lo, hi in phases)
    which = "" if a.c_v is None else f" commanded c_v {a.c_v:g}"
    print(f"{int(violated.sum())} violations in {len(violated)} trials{which} of {len(a.folders)} evaluations, by {a.column}")
    print(f"{a.column:>16s}  trials  violations  rate   by phase ({ranges})")
    for r in rows:
        rate = "  -  " if r["rate"] is None else f"{r['rate']:.3f}"
        print(f"[{r['low']:+.3f}, {r['high']:+.3f})  {r['trials']:6d}  {r['violations']:10d}  {rate}  {r['by_phase']}")
    print(json.dumps({"folders": a.folders, "column": a.column, "c_v": a.c_v, "edges": edges, "phases_pi": phases,
                      "trials": int(len(violated)), "violations": int(violated.sum()), "bins": rows}))


if __name__ == "__main__":
    main()
