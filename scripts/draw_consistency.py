#!/usr/bin/env python
"""Whether the protocol's violations belong to the draws or to the checkpoints (issue 11, session 29).

Evaluations of one ``--seed`` share their trials' draws (the command and x_int, checked here, and the impulses that
come from the same seed); only the checkpoint differs.
This counts, for every trial, in how many of the evaluations it was violated:

  python scripts/draw_consistency.py docs/results/session28_*_test_seed0 docs/results/session27_hop50_5400_test_seed0

- ``histogram``: how many trials were violated in 0, 1, ..., E of the E evaluations.  Violations that belong to
  the draw pile up at E (every checkpoint falls there); violations that belong to the checkpoint spread over the
  middle.  ``independent``: the histogram expected were every trial equally likely to fall in an evaluation (each
  evaluation's own violated share for all its trials: a Poisson-binomial), and ``dispersion``: the variance of the
  per-trial counts over that model's (1: the falls spread over the trials by chance alone; above 1: some draws
  fall more often than others).
- ``hard``: the trials violated in at least ``--hard`` of the evaluations (a share; 0.75 unless told), per command,
  with their draw's parameters (``--params``): kept ≥ 8 of 10 in a command needs at most two of them there.
- ``never``: the trials no evaluation violated, per command.
- ``expected_kept``: per command, the sum over its trials of the share of evaluations that kept it (the mean kept
  count of the pooled checkpoints).
- ``--score E ...``: further evaluations on the same draws, not pooled: each one's violations on the hard draws and
  on the others (session 29: whether a recipe trained on the hard draws falls less there, or only elsewhere).

Evaluations whose trials' commands or x_int differ are not on the same draws: that is an error (compare like with
like).  The last line of stdout is the JSON of the figures.
"""
import argparse
import json
import os
import sys

import numpy as np

PARAMS = "payload_mass,bushing_kp,com_shift[1],com_shift[2]"


def load(folders: list) -> tuple:
    """violated (E, N) as 0/1, the commands (N, 2), x_int (N, P) and x_int's names, checked equal across folders."""
    violated, ref = [], None
    for f in folders:
        path = f if f.endswith(".npz") else os.path.join(f, "trials.npz")
        if not os.path.isfile(path):
            raise ValueError(f"{f}: no trials.npz (write it with evaluate.py --save_trials)")
        with np.load(path, allow_pickle=False) as z:
            for k in ("violated", "command", "x_int", "x_int_names"):
                if k not in z.files:
                    raise ValueError(f"{path} has no {k!r} field (an evaluate.py --save_trials file has)")
            cur = (np.asarray(z["command"], float), np.asarray(z["x_int"], float), [str(n) for n in z["x_int_names"]])
            if ref is None:
                ref, ref_path = cur, path
            elif (cur[0].shape != ref[0].shape or not np.allclose(cur[0], ref[0]) or cur[1].shape != ref[1].shape
                  or not np.allclose(cur[1], ref[1]) or cur[2] != ref[2]):
                raise ValueError(f"{path} and {ref_path} are not on the same draws (their commands or x_int differ): "
                                 "give evaluations of one --seed and one protocol")
            violated.append(np.asarray(z["violated"], bool).astype(int))
    return np.stack(violated), ref[0], ref[1], ref[2]


def independent_histogram(violated: np.ndarray) -> tuple:
    """The per-trial violation count's distribution (length E + 1) and variance if every trial fell in evaluation e
    with that evaluation's violated share p_e (a Poisson-binomial, by convolution)."""
    rates = violated.mean(1)
    dist = np.array([1.0])
    for p in rates:
        dist = np.convolve(dist, [1.0 - p, p])
    return dist, float((rates * (1.0 - rates)).sum())


def consistency(violated: np.ndarray, commands: np.ndarray, x_int: np.ndarray, names: list, hard: float,
                params: list) -> dict:
    """The figures of the module's docstring."""
    missing = [p for p in params if p not in names]
    if missing:
        raise ValueError(f"x_int has no parameter {', '.join(missing)}; it has: {', '.join(names)}")
    if not 0.0 < hard <= 1.0:
        raise ValueError(f"--hard is a share of the evaluations in (0, 1], got {hard}")
    e = violated.shape[0]
    counts = violated.sum(0)
    is_hard = counts >= hard * e
    cols = [names.index(p) for p in params]
    rows = []
    for c in np.unique(commands, axis=0):
        m = np.all(np.isclose(commands, c), axis=1)
        rows.append({"c_v": float(c[0]), "c_omega": float(c[1]), "trials": int(m.sum()),
                     "hard": int((is_hard & m).sum()), "never": int(((counts == 0) & m).sum()),
                     "expected_kept": round(float((1.0 - counts[m] / e).sum()), 2)})
    hard_draws = [{"trial": int(i), "c_v": float(commands[i, 0]), "c_omega": float(commands[i, 1]),
                   "violated_in": int(counts[i]), **{p: round(float(x_int[i, j]), 3) for p, j in zip(params, cols)}}
                  for i in np.where(is_hard)[0]]
    dist, var = independent_histogram(violated)
    return {"evaluations": e, "trials": int(violated.shape[1]), "hard_share": hard,
            "histogram": np.bincount(counts, minlength=e + 1).tolist(),
            "independent": [round(float(x), 2) for x in dist * violated.shape[1]],
            "dispersion": round(float(counts.var()) / var, 2) if var > 0 else None,
            "commands": rows, "hard_draws": hard_draws,
            "hard_total": int(is_hard.sum()), "never_total": int((counts == 0).sum())}


def score(pooled: np.ndarray, others: np.ndarray, names: list, hard: float) -> list:
    """Each of ``others`` (evaluations on the same draws, not pooled): its violations on the pool's hard draws (those
    violated in at least ``hard`` of ``pooled``) and on the rest."""
    is_hard = pooled.sum(0) >= hard * pooled.shape[0]
    return [{"evaluation": e, "hard_violated": int(row[is_hard].sum()), "hard": int(is_hard.sum()),
             "other_violated": int(row[~is_hard].sum()), "other": int((~is_hard).sum())} for e, row in zip(names, others)]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("evaluations", nargs="+", help="evaluate.py --save_trials folders (or trials.npz) of one seed")
    p.add_argument("--hard", type=float, default=0.75, help="share of the evaluations a hard trial is violated in")
    p.add_argument("--params", default=PARAMS, help="x_int parameters printed for the hard draws (comma-separated)")
    p.add_argument("--score", nargs="*", default=[], metavar="E",
                   help="evaluations on the same draws whose violations are counted on the hard draws and the rest")
    a = p.parse_args(argv)
    try:
        if len(a.evaluations) < 2:
            raise ValueError("give at least two evaluations of the same seed to pool (--score ones are not pooled)")
        v, c, x, names = load(a.evaluations + a.score)
        n = len(a.evaluations)
        out = consistency(v[:n], c, x, names, a.hard, [s.strip() for s in a.params.split(",") if s.strip()])
        out["scored"] = score(v[:n], v[n:], a.score, a.hard)
    except ValueError as err:
        print(f"draw_consistency.py: {err}", file=sys.stderr)
        return 2
    print(f"{out['trials']} trials in {out['evaluations']} evaluations on the same draws")
    print("violated in k of them, k = 0..E:", " ".join(str(n) for n in out["histogram"]))
    print("expected by chance alone:       ", " ".join(f"{n:.1f}" for n in out["independent"]))
    print(f"dispersion (variance of the counts over chance's): {out['dispersion']}")
    print(f"{'c_v':>5} {'c_omega':>7} {'trials':>6} {'hard':>4} {'never':>5} {'expected_kept':>13}")
    for r in out["commands"]:
        print(f"{r['c_v']:5.2f} {r['c_omega']:7.2f} {r['trials']:6d} {r['hard']:4d} {r['never']:5d} "
              f"{r['expected_kept']:13.2f}")
    print(f"hard draws (violated in >= {a.hard:g} of the evaluations):")
    for h in out["hard_draws"]:
        print("  " + ", ".join(f"{k} {v}" for k, v in h.items()))
    for r in out["scored"]:
        print(f"scored {r['evaluation']}: violated on {r['hard_violated']} of the {r['hard']} hard draws, "
              f"{r['other_violated']} of the {r['other']} others")
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
