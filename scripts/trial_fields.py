#!/usr/bin/env python
"""How one per-trial field of the protocol follows another, in one or more evaluations (issue 11).

x_int_violations.py asks which Table I draw an outcome follows; this asks which behaviour it follows:
e.g. whether the riders whose calves lean on the deck in PUSHING mount less (session 25):

  python scripts/trial_fields.py D0 D1 --x calf_board_pushing --y mounted_share

D0, D1, ...: evaluate.py --save_trials folders (or their trials.npz), pooled as trials (each evaluation's
trials are its own).  Trials where either field is NaN (one never reached the window it measures) are left
out.  Prints the Pearson correlation with its two-sided permutation p (x_int_violations.permutation_p: 20,000
shuffles of a fixed seed), and y's mean in the lower, middle and upper third of x (by x's tertiles over the
pooled trials).  ``violated`` (0/1) may be either field.  ``--c_v V`` keeps the trials of the commands with
c_v = V only (session 28: the push's speed against the falls at one speed).  A field ``x_int:NAME`` is that
column of the trial's Table I draw (``x_int_names``, e.g. ``x_int:com_shift[1]``, the lateral CoM shift c_y), and
``--edges E0,E1,...`` gives y's mean in the bins [E0, E1), [E1, E2), ..., [E_{n-1}, E_n] of x instead of its thirds
(session 41: the falls by c_y).  The last line of stdout is the JSON of the figures.

  python scripts/trial_fields.py D0 D1 --x "x_int:com_shift[1]" --y violated --edges=-0.1,-0.05,0,0.05,0.1

(``--edges=...`` with the "=": argparse would read a leading "-0.1" as an option.)
"""
import argparse
import json
import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
sys.path.insert(0, os.path.join(ROOT, "scripts"))

from x_int_violations import SHUFFLES, permutation_p  # noqa: E402


X_INT_PREFIX = "x_int:"


def x_int_column(z, name: str, path: str) -> np.ndarray:
    """The column ``name`` of a trials.npz's Table I draws (x_int, by x_int_names)."""
    if "x_int" not in z.files or "x_int_names" not in z.files:
        raise ValueError(f"{path} has no x_int draws (x_int, x_int_names)")
    names = [str(n) for n in z["x_int_names"]]
    if name not in names:
        raise ValueError(f"{path} has no x_int column {name!r}; it has: {', '.join(names)}")
    return np.asarray(z["x_int"][:, names.index(name)], float)


def load_fields(files: list, names: tuple, c_v: float | None = None) -> list:
    """The fields ``names`` of every trial of ``files`` (trials.npz paths or their folders), pooled: one array each;
    with ``c_v`` only the trials whose command's c_v is that."""
    out = [[] for _ in names]
    for f in files:
        path = f if f.endswith(".npz") else os.path.join(f, "trials.npz")
        if not os.path.isfile(path):
            raise ValueError(f"{f}: no trials.npz (write it with evaluate.py --save_trials)")
        with np.load(path, allow_pickle=False) as z:
            keep = slice(None)
            if c_v is not None:
                if "command" not in z.files:
                    raise ValueError(f"{path} has no 'command' field to select c_v by")
                keep = np.isclose(z["command"][:, 0], c_v)
                if not keep.any():
                    speeds = ", ".join(f"{v:g}" for v in np.unique(z["command"][:, 0]))
                    raise ValueError(f"{path} has no trial with c_v = {c_v:g}; its c_v: {speeds}")
            for name, arrays in zip(names, out):
                if name.startswith(X_INT_PREFIX):
                    arrays.append(x_int_column(z, name[len(X_INT_PREFIX):], path)[keep])
                    continue
                if name not in z.files:
                    n = len(z["violated"])
                    numeric = sorted(k for k in z.files if z[k].shape == (n,) and z[k].dtype.kind in "bif")
                    raise ValueError(f"{path} has no per-trial field {name!r}; it has: {', '.join(numeric)}")
                arrays.append(np.asarray(z[name], float)[keep])
    return [np.concatenate(a) for a in out]


def relate(x: np.ndarray, y: np.ndarray, shuffles: int = SHUFFLES) -> dict:
    """corr(x, y) over the trials where both are finite, its permutation p, and y's mean by thirds of x."""
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if len(x) < 3:
        raise ValueError(f"only {len(x)} trials have both fields")
    corr = float(np.corrcoef(x, y)[0, 1]) if x.std() > 0 and y.std() > 0 else float("nan")
    lo, hi = np.quantile(x, [1 / 3, 2 / 3])
    thirds = [x <= lo, (x > lo) & (x <= hi), x > hi]
    return {"trials": int(len(x)), "corr": corr, "p": permutation_p(x, y, shuffles),
            "x_tertiles": [float(lo), float(hi)],
            "y_by_x_third": [float(y[m].mean()) if m.any() else float("nan") for m in thirds],
            "n_by_x_third": [int(m.sum()) for m in thirds]}


def by_edges(x: np.ndarray, y: np.ndarray, edges: list[float]) -> list[dict]:
    """y's mean and the trials in each bin [e_i, e_i+1) of x (the last bin closed), over the trials where both
    are finite; x outside [e_0, e_n] is in no bin."""
    e = np.asarray(edges, float)
    if len(e) < 2 or not np.all(np.diff(e) > 0):
        raise ValueError(f"--edges must be two or more increasing numbers, got {list(edges)}")
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    out = []
    for i in range(len(e) - 1):
        m = (x >= e[i]) & ((x < e[i + 1]) if i < len(e) - 2 else (x <= e[i + 1]))
        out.append({"from": float(e[i]), "to": float(e[i + 1]), "trials": int(m.sum()),
                    "y_mean": float(y[m].mean()) if m.any() else float("nan"), "y_sum": float(y[m].sum())})
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("evaluations", nargs="+", help="evaluate.py --save_trials folders or trials.npz files")
    p.add_argument("--x", required=True, help="the per-trial field split into thirds")
    p.add_argument("--y", required=True, help="the per-trial field whose means are compared")
    p.add_argument("--c_v", type=float, default=None, help="only the trials of the commands with this c_v")
    p.add_argument("--edges", default=None, help="comma-separated bin edges of x: y by those bins too")
    a = p.parse_args(argv)
    try:
        x, y = load_fields(a.evaluations, (a.x, a.y), a.c_v)
        r = relate(x, y)
        if a.edges is not None:
            try:
                edges = [float(v) for v in a.edges.split(",")]
            except ValueError:
                raise ValueError(f"--edges {a.edges!r} is not comma-separated numbers") from None
            r["bins"] = by_edges(x, y, edges)
    except ValueError as e:
        print(f"trial_fields.py: error: {e}", file=sys.stderr)
        return 2
    lo, hi = r["x_tertiles"]
    print(f"{a.y} against {a.x}: {r['trials']} trials, corr {r['corr']:+.2f} (p {r['p']:.4f})")
    for name, v, n in zip((f"{a.x} <= {lo:.3f}", f"{lo:.3f} < {a.x} <= {hi:.3f}", f"{a.x} > {hi:.3f}"),
                          r["y_by_x_third"], r["n_by_x_third"]):
        print(f"  {name:40s} {a.y} {v:.3f}  ({n} trials)")
    for b in r.get("bins", []):
        print(f"  [{b['from']:+.3f}, {b['to']:+.3f}{']' if b is r['bins'][-1] else ')'}  {a.y} mean {b['y_mean']:.3f}, "
              f"sum {b['y_sum']:g}  ({b['trials']} trials)")
    print(json.dumps({"x": a.x, "y": a.y, "c_v": a.c_v, "evaluations": a.evaluations, **r}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
