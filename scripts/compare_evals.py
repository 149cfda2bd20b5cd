#!/usr/bin/env python
"""Is one network's protocol count really above another's?  A paired comparison of two evaluations
(issue 11: the figures that decide what is shipped).

A protocol count (trials without violation, of 60) is a sample: a 40 s ride is chaotic, so a change
of a few ulp in an action (another network, another CPU's float kernels) redraws which trials fall.
Two evaluations with the same ``--seed``, commands and trials draw the same Table I parameters, the
same perturbations and the same starts for trial j of command i, so they pair trial by trial.  This
script reads their ``trials.npz`` (``evaluate.py --save_trials``) and prints, per command and in all:

- each evaluation's trials without violation, with its 95 % Wilson interval (in all);
- the discordant pairs: ``a_only`` trials kept by A alone, ``b_only`` by B alone;
- the exact two-sided sign test on them (McNemar's exact test): the chance of a split at least as
  uneven if A and B kept trials equally often.  p >= 0.05: the counts do not tell the two apart;
- for every behaviour field both files hold (``FIELDS``: the mount's share and speeds, the board's speed
  in CARVING, its yaw rate in the direction of c_omega, the feet on the deck, the cycles ridden, ...),
  its mean over the trials where both evaluations have it, A's and B's, and the paired sign-flip
  permutation test of the mean difference
  (``permutation_p``: each trial's B - A flips sign at random; 20,000 draws of a fixed seed).  A skill
  can change while the count does not (session 17: the mounts);
- per phase window (CARVING, the dismount, PUSHING, the mount; papl/envs/phase_windows.py), the trials that
  fell there in A and in B, those that fell there in one alone and the sign test on them.  The windows are
  competing risks: a trial that B carries through the dismount may fall later in PUSHING, so a window's
  count can fall while the next one's rises.

The draws must match (the same x_int for every trial): otherwise the evaluations are not paired and
the script stops with an error naming the first trial that differs.  ``--ignore PARAM`` lets one parameter's
draws differ: an intervention on it (B rode with ``--set domain_rand.params.PARAM.test=[v, v]``); each column of
x_int is its own uniform draw, so the others still pair.

  python scripts/evaluate.py --checkpoint A ... --save_trials --out EA
  python scripts/evaluate.py --checkpoint B ... --save_trials --out EB
  python scripts/compare_evals.py EA EB            # folders or their trials.npz
"""
import argparse
import json
import math
import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from papl.envs.domain_rand import parameter_groups  # noqa: E402
from papl.envs.phase_windows import VIOLATION_WINDOWS, violation_window  # noqa: E402

# per-trial behaviour fields of evaluate.py's trials.npz (papl/eval/tracking.py: BEHAVIOUR_FIELDS), compared in pairs
FIELDS = ("mounted_share", "speed_mount_start", "speed_mount_end", "mean_speed_carving", "mean_speed_pushing",
          "yaw_rate_along_command", "feet_on_deck_carving", "left_feet_ground_pushing", "cycles", "cycles_ridden",
          "error", "distance_m", "calf_board_pushing", "calf_board_carving")
PERMUTATIONS = 20000


def load(path: str) -> dict:
    f = path if path.endswith(".npz") else os.path.join(path, "trials.npz")
    if not os.path.isfile(f):
        raise ValueError(f"{path}: no trials.npz (write it with evaluate.py --save_trials)")
    with np.load(f, allow_pickle=False) as z:
        missing = {"command", "violated", "x_int"} - set(z.files)
        if missing:
            raise ValueError(f"{f}: not a trials.npz of evaluate.py --save_trials (lacks {sorted(missing)})")
        out = {k: z[k] for k in ("command", "violated", "x_int", "x_int_names") + FIELDS if k in z.files}
        if "violation_phase" in z.files:              # where each violated trial fell ("" for a kept one)
            out["fell_in"] = np.where(out["violated"].astype(bool), violation_window(z["violation_phase"]), "")
        if "mean_yaw_rate_carving" in z.files:        # the turn in c_omega's direction (NaN for c_omega = 0)
            sign = np.sign(out["command"][:, 1])
            out["yaw_rate_along_command"] = np.where(sign != 0, z["mean_yaw_rate_carving"] * sign, np.nan)
        return out


def permutation_p(diff: np.ndarray, draws: int = PERMUTATIONS, seed: int = 0) -> float:
    """Two-sided paired sign-flip permutation test of mean(diff) = 0: the share of random sign flips of the
    pairs' differences whose |mean| is at least the observed one (the observed counted once, so p > 0)."""
    diff = np.asarray(diff, float)
    if diff.size == 0:
        return float("nan")
    signs = np.random.default_rng(seed).choice((-1.0, 1.0), size=(draws, diff.size))
    observed = abs(diff.mean())
    hits = int((np.abs((signs * diff).mean(1)) >= observed - 1e-12).sum())
    return (hits + 1) / (draws + 1)


def compare_fields(a: dict, b: dict) -> list[dict]:
    """The paired comparison of every FIELDS entry in both evaluations (trials where both are finite)."""
    out = []
    for k in FIELDS:
        if k not in a or k not in b:
            continue
        x, y = a[k].astype(float), b[k].astype(float)
        ok = np.isfinite(x) & np.isfinite(y)
        n = int(ok.sum())
        out.append({"field": k, "trials": n, "mean_a": round(float(x[ok].mean()), 4) if n else None,
                    "mean_b": round(float(y[ok].mean()), 4) if n else None,
                    "p_permutation": round(permutation_p(y[ok] - x[ok]), 4) if n else None})
    return out


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a proportion k / n."""
    if n == 0:
        return float("nan"), float("nan")
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def sign_test(a_only: int, b_only: int) -> float:
    """Exact two-sided binomial test of a_only against b_only at p = 1/2 (McNemar's exact test)."""
    n = a_only + b_only
    if n == 0:
        return 1.0
    k = min(a_only, b_only)
    tail = sum(math.comb(n, i) for i in range(k + 1)) / 2.0 ** n
    return min(1.0, 2.0 * tail)


def compare(a: dict, b: dict, ignore=()) -> dict:
    """``ignore``: Table I parameters (x_int_violations' names: ``restitution``, ``com_shift``, ...) allowed to
    differ, an intervention on them (evaluate.py --set domain_rand.params.<name>.test=[v, v]); every
    other draw must match.  Each column of x_int is its own uniform, so fixing one leaves the rest."""
    if a["command"].shape != b["command"].shape or not np.array_equal(a["command"], b["command"]):
        raise ValueError("the evaluations rode other commands or trial counts: not paired")
    cols = np.ones(a["x_int"].shape[1], bool)
    if ignore:
        names = [str(n) for n in a.get("x_int_names", [])]
        groups = parameter_groups(names)
        for name in ignore:
            hit = [j for g, js in groups.items() if g == name or g.split("[")[0] == name for j in js]
            if not hit:
                raise ValueError(f"--ignore: unknown parameter {name!r}; one of {sorted({g.split('[')[0] for g in groups})}")
            cols[hit] = False
    same = np.all(np.isclose(a["x_int"][:, cols], b["x_int"][:, cols], rtol=0, atol=1e-9), axis=1)
    if not same.all():
        raise ValueError(f"trial {int(np.argmin(same))} drew another x_int in the two evaluations "
                         "(another --seed or --domain?): not paired")
    keep_a, keep_b = ~a["violated"].astype(bool), ~b["violated"].astype(bool)

    def row(m):
        n, ka, kb = int(m.sum()), int(keep_a[m].sum()), int(keep_b[m].sum())
        a_only, b_only = int((keep_a & ~keep_b)[m].sum()), int((~keep_a & keep_b)[m].sum())
        return {"trials": n, "kept_a": ka, "kept_b": kb, "a_only": a_only, "b_only": b_only,
                "p_sign": round(sign_test(a_only, b_only), 4)}

    cmds = [tuple(c) for c in np.unique(a["command"], axis=0)]
    per = []
    for c in sorted(cmds, key=lambda c: (c[0], c[1])):
        m = np.all(a["command"] == np.asarray(c), axis=1)
        per.append({"c_v": float(c[0]), "c_omega": float(c[1]), **row(m)})
    total = row(np.ones(len(keep_a), bool))
    n = total["trials"]
    total["ci_a"] = [round(x, 3) for x in wilson(total["kept_a"], n)]
    total["ci_b"] = [round(x, 3) for x in wilson(total["kept_b"], n)]
    return {"commands": per, "total": total, "fields": compare_fields(a, b), "windows": compare_windows(a, b)}


def compare_windows(a: dict, b: dict) -> list[dict]:
    """Per phase window: the trials that fell there in A, in B, in A alone and in B alone, and the sign test."""
    if "fell_in" not in a or "fell_in" not in b:
        return []
    rows = []
    for name, _, _ in VIOLATION_WINDOWS:
        fa, fb = a["fell_in"] == name, b["fell_in"] == name
        a_only, b_only = int((fa & ~fb).sum()), int((fb & ~fa).sum())
        rows.append({"window": name, "fell_a": int(fa.sum()), "fell_b": int(fb.sum()), "a_only": a_only,
                     "b_only": b_only, "p_sign": round(sign_test(a_only, b_only), 4)})
    return rows


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("a", help="evaluation A: its --out folder or its trials.npz")
    p.add_argument("b", help="evaluation B")
    p.add_argument("--ignore", action="append", default=[], metavar="PARAM",
                   help="a Table I parameter whose draws may differ (fixed by --set in one evaluation); repeatable")
    args = p.parse_args(argv)
    try:
        res = compare(load(args.a), load(args.b), args.ignore)
    except (OSError, ValueError) as e:
        sys.exit(f"error: {e}")
    print(f"A = {args.a}\nB = {args.b}")
    print(f"{'c_v':>5}{'c_omega':>9}{'trials':>8}{'kept A':>8}{'kept B':>8}{'A only':>8}{'B only':>8}{'p':>8}")
    for r in res["commands"] + [dict(res["total"], c_v=float("nan"), c_omega=float("nan"))]:
        label = "  all" + " " * 9 if not np.isfinite(r["c_v"]) else f"{r['c_v']:>5.2f}{r['c_omega']:>9.2f}"
        print(f"{label}{r['trials']:>8}{r['kept_a']:>8}{r['kept_b']:>8}{r['a_only']:>8}{r['b_only']:>8}"
              f"{r['p_sign']:>8.3f}")
    t = res["total"]
    print(f"kept, 95 % Wilson: A {t['ci_a'][0]:.2f}-{t['ci_a'][1]:.2f}, B {t['ci_b'][0]:.2f}-{t['ci_b'][1]:.2f}")
    if res["fields"]:
        print(f"{'field (paired means)':<26}{'trials':>7}{'A':>9}{'B':>9}{'p':>8}")
        for f in res["fields"]:
            if f["trials"]:
                print(f"{f['field']:<26}{f['trials']:>7}{f['mean_a']:>9.3f}{f['mean_b']:>9.3f}"
                      f"{f['p_permutation']:>8.3f}")
    if res["windows"]:
        print(f"{'fell in (window)':<18}{'A':>5}{'B':>5}{'A only':>8}{'B only':>8}{'p':>8}")
        for w in res["windows"]:
            print(f"{w['window']:<18}{w['fell_a']:>5}{w['fell_b']:>5}{w['a_only']:>8}{w['b_only']:>8}{w['p_sign']:>8.3f}")
    print(json.dumps(res))


if __name__ == "__main__":
    main()
