#!/usr/bin/env python
"""Which of Table I's parameters the protocol's violations follow (issue 11: the testing column).

Reads the ``trials.npz`` that ``evaluate.py --save_trials`` writes (several are pooled) and, for every
parameter of x_int (a per-joint parameter, joint_kp and joint_kd, as its mean over the 12 joints; the
centre-of-mass shift per axis), prints how the violated trials' draws differ from the others':

- ``corr``: the point-biserial correlation of the draw with "violated" (its sign: more violations at
  larger values);
- ``rate_low`` / ``rate_mid`` / ``rate_high``: the share of trials violated with the draw in the lower,
  middle or upper third of the testing column's range;
- ``rate_inside`` / ``rate_outside``: the share violated with the draw inside the training column's
  range and outside it (n_outside trials), the question a curriculum from one column to the other asks.

The mean of 12 per-joint draws spreads far less than one draw, so its outer thirds hold few trials
and it never leaves the training range.  Sorted by |corr|.  The last line of stdout is the JSON of every row.  With 60-120 trials a |corr| below
~0.2 is within the noise (the 95 % band of a correlation of n independent trials is about 2 / sqrt(n)).

  python scripts/evaluate.py --checkpoint resources/policies/papl_wip ... --trials 20 --save_trials --out D
  python scripts/x_int_violations.py D/trials.npz
"""
import argparse
import json
import sys

import numpy as np


def parameters(f) -> dict:
    """{name: (draws (N,), train range, test range)}: x_int's columns grouped as the docstring says."""
    names = [str(n) for n in f["x_int_names"]]
    x = f["x_int"]
    groups: dict = {}
    for j, n in enumerate(names):
        base = n.split("[")[0]
        key = base if base in ("joint_kp", "joint_kd") else n
        groups.setdefault(key, []).append(j)
    out = {}
    for key, cols in groups.items():
        out[key] = (x[:, cols].mean(1), (f["train_low"][cols].mean(), f["train_high"][cols].mean()),
                    (f["test_low"][cols].mean(), f["test_high"][cols].mean()))
    return out


def rows(files) -> list[dict]:
    loaded = [np.load(p, allow_pickle=False) for p in files]
    names = [str(n) for n in loaded[0]["x_int_names"]]
    for p, f in zip(files, loaded):
        if [str(n) for n in f["x_int_names"]] != names:
            raise ValueError(f"{p}: another x_int layout than {files[0]}")
    violated = np.concatenate([f["violated"].astype(bool) for f in loaded])
    params = [parameters(f) for f in loaded]
    out = []
    for key in params[0]:
        x = np.concatenate([p[key][0] for p in params])
        (tr_lo, tr_hi), (te_lo, te_hi) = params[0][key][1], params[0][key][2]
        v = violated.astype(float)
        corr = float(np.corrcoef(x, v)[0, 1]) if x.std() > 0 and v.std() > 0 else float("nan")
        edges = np.linspace(te_lo, te_hi, 4)
        third = np.clip(np.digitize(x, edges[1:-1]), 0, 2)
        rate = lambda m: float(v[m].mean()) if m.any() else None  # noqa: E731
        inside = (x >= tr_lo) & (x <= tr_hi)
        out.append({"parameter": key, "corr": round(corr, 3),
                    "rate_low": rate(third == 0), "rate_mid": rate(third == 1), "rate_high": rate(third == 2),
                    "rate_inside": rate(inside), "rate_outside": rate(~inside), "n_outside": int((~inside).sum()),
                    "train": [float(tr_lo), float(tr_hi)], "test": [float(te_lo), float(te_hi)]})
    out.sort(key=lambda r: -abs(r["corr"]) if np.isfinite(r["corr"]) else 0.0)
    return out, int(len(violated)), int(violated.sum())


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("trials", nargs="+", help="trials.npz files written by evaluate.py --save_trials")
    a = p.parse_args(argv)
    try:
        table, n, bad = rows(a.trials)
    except (OSError, KeyError, ValueError) as e:
        sys.exit(f"error: {e} (a trials.npz written by evaluate.py --save_trials is expected)")
    fmt = lambda r: "  -  " if r is None else f"{r:.2f}"  # noqa: E731
    print(f"{n} trials, {bad} violated")
    print(f"{'parameter':<16}{'corr':>7}{'low':>7}{'mid':>7}{'high':>7}{'inside':>8}{'outside':>8}{'n_out':>7}")
    for r in table:
        print(f"{r['parameter']:<16}{r['corr']:>7.2f}{fmt(r['rate_low']):>7}{fmt(r['rate_mid']):>7}"
              f"{fmt(r['rate_high']):>7}{fmt(r['rate_inside']):>8}{fmt(r['rate_outside']):>8}{r['n_outside']:>7}")
    print(json.dumps({"trials": n, "violated": bad, "rows": table}))


if __name__ == "__main__":
    main()
