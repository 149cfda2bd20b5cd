#!/usr/bin/env python
"""Does the static CoM compensation help a trained rider?  The protocol's trials with the policy's actions
plus ``gain`` x ``ComCorrection.delta_actions`` (issue 11, session 19: the joint change that moves the trunk
against the draw's CoM shift, papl/runners/com_correction.py), for each gain of ``--gains``: 0 is the policy as
it is, 1 the whole correction that kick_comfix's labels carried.  No training: the same draws and
perturbations for every gain, those of ``evaluate.py --trials`` with the same ``--trials`` and ``--seed``.

Prints per gain the trials violated (of all), by phase window, and the share violated among the draws with
the CoM shifted right (c_y in the lower third of the testing column), then one JSON line.

  python scripts/probe_com_correction.py --checkpoint resources/policies/papl_merged_wip --gains 0,0.5,1
  python scripts/probe_com_correction.py --checkpoint resources/policies/papl_merged_wip --gains 0.5,1 --windows dismount
  python scripts/probe_com_correction.py --checkpoint resources/policies/papl_calf_wip --gains 0,0.4,0.8 --windows pushing --axes y
  python scripts/probe_com_correction.py --checkpoint resources/policies/papl_calf_wip --gains 0.4 --windows pushing --axes y --sides right
"""
import argparse
import json
import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from papl.config import ConfigError  # noqa: E402
from papl.envs.domain_rand import range_thirds  # noqa: E402
from papl.eval.report import ISSUE_COMMANDS, Evaluation  # noqa: E402
from papl.eval.tracking import VIOLATION_WINDOWS, Protocol, run_trials, violation_window  # noqa: E402
from papl.runners.papl_runner import CheckpointError, resolve_policy  # noqa: E402

WINDOW_NAMES = tuple(w for w, _, _ in VIOLATION_WINDOWS)          # carving, dismount, pushing, mount


def corrected(correction, gain: float, windows=None):
    """A ``run_trials`` policy wrapper: the mean action plus ``gain`` times the correction of this step, in
    the phase windows named in ``windows`` only (None: in all)."""
    import torch

    def wrap(policy, env):
        def act(obs):
            a = policy(obs)
            if gain == 0.0:
                return a
            d = correction.delta_actions(obs["x_int"].cpu().numpy(), env.phase)
            if windows is not None:
                d = d * np.isin(violation_window(env.phase), list(windows))[:, None]
            return a + gain * torch.as_tensor(d, dtype=a.dtype, device=a.device)
        return act
    return wrap


def summary(rec: dict, column: int, low: float, high: float) -> dict:
    """Trials violated, by window, and among the draws whose x_int ``column`` (c_y) lies in the lower third of
    [low, high]."""
    v = np.asarray(rec["violated"], bool)
    right = range_thirds(rec["x_int"][:, column], low, high) == 0
    windows = violation_window(rec["violation_phase"][v])
    return {"trials": int(len(v)), "violated": int(v.sum()),
            "windows": {w: int((windows == w).sum()) for w in WINDOW_NAMES},
            "com_right_trials": int(right.sum()),
            "com_right_violated": float(v[right].mean()) if right.any() else None}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", required=True)
    p.add_argument("--gains", default="0,0.5,1", help="comma-separated multiples of the correction")
    p.add_argument("--commands", default=ISSUE_COMMANDS)
    p.add_argument("--trials", type=int, default=5, help="trials per command")
    p.add_argument("--duration_s", type=float, default=40.0)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--windows", default=None,
                   help="comma-separated phase windows the correction acts in (carving, dismount, pushing, mount; "
                        "default: all)")
    p.add_argument("--axes", default="x,y",
                   help="comma-separated axes the trunk is moved along (x, y; runner.kickstart.com_correction_axes)")
    p.add_argument("--sides", default="right,left",
                   help="comma-separated sides of a lateral shift corrected (right: c_y < 0, left; "
                        "runner.kickstart.com_correction_sides)")
    a = p.parse_args(argv)
    try:
        try:
            gains = [float(g) for g in a.gains.split(",")]
        except ValueError:
            raise ValueError(f"--gains takes comma-separated numbers, got {a.gains!r}") from None
        if a.trials < 1:
            raise ValueError("--trials must be >= 1")
        windows = None if a.windows is None else [w.strip() for w in a.windows.split(",")]
        if windows is not None and (not windows or any(w not in WINDOW_NAMES for w in windows)):
            raise ValueError(f"--windows takes names among {list(WINDOW_NAMES)}, got {a.windows!r}")
        ckpt, saved = resolve_policy(a.checkpoint)
        protocol = Protocol(trials=a.trials, duration_s=a.duration_s, seed=a.seed)
        ev = Evaluation(ckpt, saved, None, protocol, a.commands, None)
        from papl.config import set_by_path
        set_by_path(ev.cfg, "runner.kickstart.com_correction_axes", [x.strip() for x in a.axes.split(",")])
        set_by_path(ev.cfg, "runner.kickstart.com_correction_sides", [x.strip() for x in a.sides.split(",")])
        from papl.runners.com_correction import ComCorrection
        correction = ComCorrection(ev.cfg)
    except (ValueError, ConfigError, CheckpointError, FileNotFoundError) as e:
        print(f"probe_com_correction.py: error: {e}", file=sys.stderr)
        return 2
    column = correction.cols.start + 1                                    # c_y
    low, high = correction.domain.test_low[column], correction.domain.test_high[column]
    n = len(ev.commands) * a.trials
    out = {}
    for g in gains:
        rec = run_trials(ev.cfg.to_dict(), ckpt, ev.commands, 0, a.trials, None, n, a.duration_s,
                         wrap_policy=corrected(correction, g, windows))
        out[g] = summary(rec, column, low, high)
        r = out[g]
        share = "-" if r["com_right_violated"] is None else f"{r['com_right_violated']:.2f}"
        print(f"gain {g:4.2f}: violated {r['violated']:3d} of {r['trials']}  C/D/P/M "
              + "/".join(str(r["windows"][w]) for w in WINDOW_NAMES)
              + f"  CoM right: {share} of {r['com_right_trials']}", flush=True)
    print(json.dumps({"checkpoint": os.path.abspath(ckpt), "commands": ev.commands.tolist(),
                      "trials_per_command": a.trials, "duration_s": a.duration_s, "windows": windows,
                      "axes": list(ev.cfg.runner.kickstart.com_correction_axes),
                      "sides": list(ev.cfg.runner.kickstart.com_correction_sides),
                      "gains": {str(g): r for g, r in out.items()}}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
