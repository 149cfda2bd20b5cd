#!/usr/bin/env python
"""Whether the first push's calf contacts come before a failed first mount (issue 11, session 25).

evaluate.py's ``calf_board_pushing`` is a share over the whole 40 s, and a rider a failed mount left beside the
board leans on it in every PUSHING after: the whole-trial share mixes cause and effect.  This rides only the
protocol's first cycle (the clock from phi_0 = pi: the first PUSHING is t = 1-4 s, the mount 4-6 s) and relates,
per trial, the share of its first PUSHING's steps with a calf on the board (SkateWorld.calf_board, any leg) to
whether all four feet are on the deck at 0.3 pi of the first CARVING (t = 6.5 s).  Trials violated before that
are left out.  The same draws as evaluate.py's trials of the same --commands, --trials and --seed.

  python scripts/first_mount.py --checkpoint resources/policies/papl_dcoast_wip --seed 0

Prints the correlation and the first mount's share by thirds of the calf share; the last line is a JSON summary.
"""
import argparse
import json
import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from papl.config import ConfigError  # noqa: E402
from papl.envs.phase_windows import violation_window  # noqa: E402
from papl.eval.report import ISSUE_COMMANDS, Evaluation  # noqa: E402
from papl.eval.tracking import Protocol, run_trials  # noqa: E402
from papl.runners.papl_runner import CheckpointError, resolve_policy  # noqa: E402

PUSH_END_S = 4.0          # the first PUSHING's end (phi 1.8 pi), from phi_0 = pi at T_phi = 10 s
MOUNT_CHECK_S = 6.5       # 0.3 pi: 0.5 s into the first CARVING


def first_push_and_mount(phase: np.ndarray, calf: np.ndarray, feet_on_deck: np.ndarray, ended: np.ndarray,
                         dt: float) -> tuple:
    """Per trial (arrays (steps, trials), phase in rad): the share of its first PUSHING's steps (the phase window
    "pushing", t < PUSH_END_S) with a calf on the board, and 1.0 / 0.0 for four feet on the deck at MOUNT_CHECK_S
    (NaN where the trial ended by then, or never pushed; every trial's NaN when the ride stopped before it, as
    run_trials does once all have ended)."""
    steps = len(phase)
    alive = np.cumsum(ended, 0) == 0
    t = dt * np.arange(1, steps + 1)
    push = (violation_window(phase).reshape(phase.shape) == "pushing") & alive & (t < PUSH_END_S + 1e-9)[:, None]
    n = push.sum(0)
    share = np.where(n > 0, (calf & push).sum(0) / np.maximum(n, 1), np.nan)
    k = int(round(MOUNT_CHECK_S / dt)) - 1
    if k >= steps:
        return share, np.full(share.shape, np.nan)
    mounted = np.where(alive[k], (feet_on_deck[k] == 4).astype(float), np.nan)
    return share, np.where(np.isfinite(share), mounted, np.nan)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", required=True, help="a model_N.pt, a run folder or a shipped policy folder")
    p.add_argument("--commands", default=ISSUE_COMMANDS)
    p.add_argument("--trials", type=int, default=10, help="trials per command")
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args(argv)
    duration = MOUNT_CHECK_S + 0.1
    try:
        ckpt, saved = resolve_policy(a.checkpoint)
        ev = Evaluation(ckpt, saved, None, Protocol(trials=a.trials, duration_s=duration, seed=a.seed), a.commands, None)
    except (ValueError, ConfigError, CheckpointError, FileNotFoundError) as e:
        print(f"first_mount.py: error: {e}", file=sys.stderr)
        return 2
    log = {k: [] for k in ("phase", "calf", "on", "ended")}

    def hook(env, t):
        log["phase"].append(env.phase.copy()); log["calf"].append(env.world.calf_board.any(1))
        log["on"].append(env.frames["foot_on_deck"].sum(1)); log["ended"].append(env.terminated.copy())

    n = len(ev.commands) * a.trials
    run_trials(ev.cfg.to_dict(), ckpt, ev.commands, 0, a.trials, None, n, duration, hook=hook)
    arr = {k: np.stack(v) for k, v in log.items()}
    share, mounted = first_push_and_mount(arr["phase"], arr["calf"], arr["on"], arr["ended"],
                                          ev.cfg.sim.dt * ev.cfg.sim.substeps)
    ok = np.isfinite(share) & np.isfinite(mounted)
    out = {"checkpoint": os.path.abspath(ckpt), "seed": a.seed, "trials": int(n), "counted": int(ok.sum()),
           "calf_share_first_push": float(np.mean(share[ok])) if ok.any() else None,
           "first_mount_share": float(np.mean(mounted[ok])) if ok.any() else None, "corr": None, "by_third": None}
    if ok.sum() >= 3 and share[ok].std() > 0 and mounted[ok].std() > 0:
        out["corr"] = float(np.corrcoef(share[ok], mounted[ok])[0, 1])
        lo, hi = np.quantile(share[ok], [1 / 3, 2 / 3])
        thirds = [share <= lo, (share > lo) & (share <= hi), share > hi]
        out["by_third"] = [{"calf_share_max": float(b), "trials": int((m & ok).sum()),
                            "first_mount_share": float(mounted[m & ok].mean()) if (m & ok).any() else None}
                           for m, b in zip(thirds, (lo, hi, share[ok].max()))]
        print(f"{out['counted']} of {n} trials reach the first CARVING: calf on the board in {out['calf_share_first_push']:.2f} "
              f"of the first push's steps, four feet on the deck at {MOUNT_CHECK_S} s in {out['first_mount_share']:.2f}; "
              f"corr {out['corr']:+.2f}")
        for name, row in zip(("lower", "middle", "upper"), out["by_third"]):
            print(f"  {name} third of the calf share (<= {row['calf_share_max']:.2f}): {row['trials']} trials, "
                  f"first mount {row['first_mount_share']:.2f}")
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
