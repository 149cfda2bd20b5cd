#!/usr/bin/env python
"""How a training run's episodes ended, in blocks of iterations: the share that fell (issue 11, session 36).

Reads the run's tensorboard scalars ``Episode_Termination/<cause>`` (papl/envs/skate_env.py logs, each
policy step, how many environments ended by each cause; rsl-rl writes their mean over the iteration's
rollout) and sums them over blocks of ``--block`` iterations.  ``fell`` is every cause but ``time_out``;
``fall_share`` = fell / (fell + time_out), the chance that an episode ends in a fall rather than at its
time-out.  In a stage whose episodes all start at one phase and last a fixed time (kick_recipe.sh's
HOPSTAGE: 5 s from 1.45 pi), that is the stage's failure rate under the training draws and the rollouts'
noise.  The sums are in units of "ended per step, averaged over a rollout"; only their ratios mean anything
across runs with other rollout lengths.  Blocks start at the run's first logged iteration; episodes that
start together end together (a resumed run's first wave of time-outs), so a block shorter than an episode
(--block below episode_length_s / (0.02 s x num_steps_per_env)) swings with the waves.  Runs with
env.snapshot_start (logged since session 45: ``Episode_Falls/snapshot_fell``, ``snapshot_time_out``) add
the same share over the episodes begun in a recorded state alone (``snapshot_fall_share``).

  python scripts/episode_ends.py logs/papl/<run> [more runs] --block 10

Prints one JSON object: per run, its blocks (first iteration, iterations, the sum of each cause, fell,
fall_share) and the whole run's.
"""
import argparse
import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from papl.utils.tb_events import NoEventsError, load_scalars  # noqa: E402

PREFIX = "Episode_Termination/"
SNAP_PREFIX = "Episode_Falls/snapshot_"


def summarise(counts: dict) -> dict:
    """``counts`` {cause: sum} -> the same with ``fell`` and ``fall_share`` (None where nothing ended)."""
    fell = sum(v for k, v in counts.items() if k != "time_out")
    ended = fell + counts.get("time_out", 0.0)
    out = {k: round(v, 4) for k, v in sorted(counts.items())}
    out["fell"] = round(fell, 4)
    out["fall_share"] = round(fell / ended, 4) if ended > 0 else None
    return out


def snapshot_summary(fell: float, time_out: float) -> dict:
    """The episodes begun in a recorded state (env.snapshot_start; logged since session 45): their fall share."""
    ended = fell + time_out
    return {"snapshot_fell": round(fell, 4), "snapshot_time_out": round(time_out, 4),
            "snapshot_fall_share": round(fell / ended, 4) if ended > 0 else None}


def episode_ends(run_dir: str, block: int) -> dict:
    scalars = load_scalars(run_dir)
    causes = {t[len(PREFIX):]: dict(v) for t, v in scalars.items() if t.startswith(PREFIX)}
    snap = {k: dict(scalars[f"{SNAP_PREFIX}{k}"]) for k in ("fell", "time_out") if f"{SNAP_PREFIX}{k}" in scalars}
    if "time_out" not in causes:
        raise ValueError(f"{run_dir}: no {PREFIX}time_out scalar (not a run of papl/envs/skate_env.py?)")
    iters = sorted(causes["time_out"])
    first = iters[0]
    blocks = {}
    for it in iters:
        b = blocks.setdefault(first + (it - first) // block * block, {"iterations": 0, "counts": {}, "snap": {}})
        b["iterations"] += 1
        for c, series in causes.items():
            b["counts"][c] = b["counts"].get(c, 0.0) + series.get(it, 0.0)
        for c, series in snap.items():
            b["snap"][c] = b["snap"].get(c, 0.0) + series.get(it, 0.0)
    rows, snap_total = [], {"fell": 0.0, "time_out": 0.0}
    for k, b in sorted(blocks.items()):
        row = {"from": k, "iterations": b["iterations"], **summarise(b["counts"])}
        if len(snap) == 2:
            row.update(snapshot_summary(b["snap"]["fell"], b["snap"]["time_out"]))
            for c in snap_total:
                snap_total[c] += b["snap"][c]
        rows.append(row)
    total = {c: sum(b["counts"][c] for b in blocks.values()) for c in causes}      # the blocks' sums, not a second pass
    whole = summarise(total)
    if len(snap) == 2:
        whole.update(snapshot_summary(snap_total["fell"], snap_total["time_out"]))
    return {"run": run_dir, "iterations": [first, iters[-1]], "blocks": rows, "all": whole}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="+", help="run folders (logs/papl/<run>) holding tensorboard event files")
    p.add_argument("--block", type=int, default=10, help="iterations a block (default 10)")
    a = p.parse_args(argv)
    if a.block < 1:
        p.error(f"--block must be >= 1, got {a.block}")
    out = []
    for r in a.runs:
        try:
            out.append(episode_ends(r, a.block))
        except (NoEventsError, ValueError) as e:
            p.error(str(e))
    print(json.dumps(out if len(out) > 1 else out[0], indent=1))


if __name__ == "__main__":
    main()
