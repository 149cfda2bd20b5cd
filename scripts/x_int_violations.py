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

- ``p``: the two-sided permutation p of ``corr`` (the outcomes shuffled over the draws; 20,000 shuffles
  of a fixed seed), and ``p_adj`` = p times the parameters tested (Bonferroni, capped at 1): among 25
  parameters one reaches p < 0.05 by chance alone, so read ``p_adj``.

The mean of 12 per-joint draws spreads far less than one draw, so its outer thirds hold few trials
and it never leaves the training range.  Sorted by |corr|.  The last line of stdout is the JSON of every row.

``--outcome FIELD`` asks the same of another per-trial field of trials.npz (session 24: ``mounted_share``, the
share of CARVING spent with four feet on the deck; ``speed_mount_start``): the rates are then the field's means,
and trials where it is NaN (a trial that never reached the window it measures) are left out.

Evaluations of the same draws (the same ``--seed``, commands and trials: other networks, session 18)
pool by draw: the draw is the unit and its outcome the share of those evaluations that violated it, so a
draw repeated by five evaluations is not counted as five trials.  Evaluations of other draws add their
draws.

  python scripts/evaluate.py --checkpoint resources/policies/papl_wip ... --trials 20 --save_trials --out D
  python scripts/x_int_violations.py D/trials.npz [E ...]       # trials.npz files or evaluate.py's --out folders
  python scripts/x_int_violations.py D E --outcome mounted_share  # which draws the rider does not mount in
"""
import argparse
import json
import os
import sys
import warnings

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from papl.envs.domain_rand import parameter_groups, range_thirds  # noqa: E402

SHUFFLES = 20000


def parameters(f) -> dict:
    """{name: (draws (N,), train range, test range)}: x_int's columns grouped as the docstring says."""
    x = f["x_int"]
    out = {}
    for key, cols in parameter_groups(f["x_int_names"]).items():
        out[key] = (x[:, cols].mean(1), (f["train_low"][cols].mean(), f["train_high"][cols].mean()),
                    (f["test_low"][cols].mean(), f["test_high"][cols].mean()))
    return out


def draws_and_outcomes(files, outcome: str = "violated") -> tuple:
    """The evaluations grouped by their draws: (one trials.npz of each group, each group's mean ``outcome``
    per draw (N,; the share violated by default; NaN where every evaluation's is NaN), the number of
    evaluations)."""
    paths = [os.path.join(p, "trials.npz") if os.path.isdir(p) else p for p in files]
    loaded = [np.load(p, allow_pickle=False) for p in paths]
    names = [str(n) for n in loaded[0]["x_int_names"]]
    groups: list = []                                 # [(first file, [violated arrays])]
    for p, f in zip(paths, loaded):
        if [str(n) for n in f["x_int_names"]] != names:
            raise ValueError(f"{p}: another x_int layout than {paths[0]}")
        if outcome not in f.files or f[outcome].shape != f["x_int"].shape[:1]:
            per_trial = [k for k in f.files if f[k].shape == f["x_int"].shape[:1] and f[k].dtype.kind in "biuf"]
            raise ValueError(f"{p}: no per-trial field {outcome!r} (it has: {', '.join(per_trial)})")
        y = f[outcome].astype(float)
        for g in groups:
            x0 = g[0]["x_int"]
            if x0.shape == f["x_int"].shape and np.allclose(x0, f["x_int"], rtol=0, atol=1e-9):
                g[1].append(y)
                break
        else:
            groups.append((f, [y]))
    with warnings.catch_warnings():                    # a draw no evaluation measured stays NaN, silently
        warnings.simplefilter("ignore", RuntimeWarning)
        means = [np.nanmean(g[1], axis=0) for g in groups]   # over the evaluations that measured it
    return [g[0] for g in groups], means, len(loaded)


def permutation_p(x: np.ndarray, v: np.ndarray, shuffles: int = SHUFFLES, seed: int = 0) -> float:
    """Two-sided: the share of shuffles of v whose |correlation with x| reaches the observed one."""
    if x.std() == 0 or v.std() == 0:
        return float("nan")
    xc, vc = (x - x.mean()) / x.std(), (v - v.mean()) / v.std()
    r = abs(float(xc @ vc)) / len(x)
    perm = np.random.default_rng(seed).permuted(np.broadcast_to(vc, (shuffles, len(vc))), axis=1)
    return float((np.sum(np.abs(perm @ xc) / len(x) >= r - 1e-12) + 1) / (shuffles + 1))


def rows(files, shuffles: int = SHUFFLES, outcome: str = "violated") -> tuple:
    firsts, outcomes, evaluations = draws_and_outcomes(files, outcome)
    v = np.concatenate(outcomes)                     # per draw: the mean over its evaluations
    known = np.isfinite(v)                           # NaN: no evaluation measured it (mounted_share without CARVING)
    v = v[known]
    params = [parameters(f) for f in firsts]
    out = []
    for key in params[0]:
        x = np.concatenate([p[key][0] for p in params])[known]
        (tr_lo, tr_hi), (te_lo, te_hi) = params[0][key][1], params[0][key][2]
        corr = float(np.corrcoef(x, v)[0, 1]) if x.std() > 0 and v.std() > 0 else float("nan")
        third = range_thirds(x, te_lo, te_hi)
        rate = lambda m: float(v[m].mean()) if m.any() else None  # noqa: E731
        inside = (x >= tr_lo) & (x <= tr_hi)
        out.append({"parameter": key, "corr": round(corr, 3), "p": permutation_p(x, v, shuffles),
                    "rate_low": rate(third == 0), "rate_mid": rate(third == 1), "rate_high": rate(third == 2),
                    "rate_inside": rate(inside), "rate_outside": rate(~inside), "n_outside": int((~inside).sum()),
                    "train": [float(tr_lo), float(tr_hi)], "test": [float(te_lo), float(te_hi)]})
    tested = sum(np.isfinite(r["p"]) for r in out)
    for r in out:
        r["p_adj"] = round(min(1.0, r["p"] * tested), 5) if np.isfinite(r["p"]) else None
        r["p"] = round(r["p"], 5) if np.isfinite(r["p"]) else None
    out.sort(key=lambda r: -abs(r["corr"]) if np.isfinite(r["corr"]) else 0.0)
    return out, {"draws": int(len(v)), "evaluations": evaluations, "outcome": outcome,
                 "violated": round(float(v.sum()), 3) if outcome == "violated" else None,
                 "mean": round(float(v.mean()), 4) if len(v) else None,
                 "left_out": int((~known).sum())}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("trials", nargs="+", help="trials.npz files written by evaluate.py --save_trials")
    p.add_argument("--shuffles", type=int, default=SHUFFLES, help="permutations of the test of corr")
    p.add_argument("--outcome", default="violated",
                   help="the per-trial field of trials.npz the draws are tested against (violated, mounted_share, ...)")
    a = p.parse_args(argv)
    try:
        table, n = rows(a.trials, a.shuffles, a.outcome)
    except (OSError, KeyError, ValueError) as e:
        sys.exit(f"error: {e} (a trials.npz written by evaluate.py --save_trials is expected)")
    fmt = lambda r: "  -  " if r is None else f"{r:.2f}"  # noqa: E731
    if a.outcome == "violated":
        print(f"{n['draws']} draws of {n['evaluations']} evaluation(s), {n['violated']:g} violated "
              f"(per draw: the share of its evaluations)")
    else:
        print(f"{n['draws']} draws of {n['evaluations']} evaluation(s), {a.outcome}: mean {n['mean']} "
              f"({n['left_out']} draws where it is NaN left out; per draw: the mean of its evaluations)")
    print(f"{'parameter':<16}{'corr':>7}{'p':>8}{'p_adj':>8}{'low':>7}{'mid':>7}{'high':>7}{'inside':>8}{'outside':>8}"
          f"{'n_out':>7}")
    for r in table:
        pv = lambda x: "   -" if x is None else f"{x:.4f}"  # noqa: E731
        print(f"{r['parameter']:<16}{r['corr']:>7.2f}{pv(r['p']):>8}{pv(r['p_adj']):>8}{fmt(r['rate_low']):>7}"
              f"{fmt(r['rate_mid']):>7}{fmt(r['rate_high']):>7}{fmt(r['rate_inside']):>8}{fmt(r['rate_outside']):>8}"
              f"{r['n_outside']:>7}")
    print(json.dumps({"trials": n["draws"], "evaluations": n["evaluations"], "outcome": n["outcome"],
                      "violated": n["violated"], "mean": n["mean"], "left_out": n["left_out"], "rows": table}))


if __name__ == "__main__":
    main()
