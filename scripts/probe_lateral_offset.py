#!/usr/bin/env python
"""Which lateral trunk posture keeps a rider with a shifted CoM up in the pushing stance (issue 11, session 42)?

Session 41 found the rider's falls follow the draw's lateral CoM shift c_y beyond Table I's training column
(|c_y| > 0.05 m), and that in the right-feet stance (PUSHING, the hop) its trunk hardly moves with c_y
(probe_x_int.py).  Session 41's probe_com_correction.py moved the trunk *against* c_y and fell more; this
probe asks the question without assuming the sign: every trial has its c_y set to one value of ``--com_y``
(the other Table I parameters drawn from the testing column, as the protocol draws them), and the policy's
mean action gets a fixed lateral trunk offset b of ``--offsets`` (m in S, + to the left) added in the phase
windows of ``--windows``, through the Jacobian of r4's PUSHING / CARVING joint references with respect to the
trunk's offset (``ComCorrection``'s: the legs' IK with the feet kept where they are).  b = 0 is the policy as
it is.  The same draws and perturbations for every b (the trials of one c_y share their seed).

``--hold_phase`` holds the clock (4.712: PUSHING, the stance of the falls) for the whole trial, as the pushing
stepping stone's evaluation does; without it the protocol's running clock, from phi_0 = pi.

Prints a table: per c_y, per b, the trials violated, the mean time to violation of those, and the
share of the time the left feet stood on the ground in PUSHING and the board's mean speed there; then one JSON line.

  python scripts/probe_lateral_offset.py --checkpoint resources/policies/papl_calf_wip --hold_phase 4.712 \\
      --duration_s 20 --com_y=-0.1,0,0.1 --offsets=-0.04,-0.02,0,0.02,0.04
"""
import argparse
import json
import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from papl.config import ConfigError  # noqa: E402
from papl.eval.report import Evaluation  # noqa: E402
from papl.envs.phase_windows import in_phase_range, parse_phase_range  # noqa: E402
from papl.utils.cli import numbers  # noqa: E402
from papl.eval.tracking import VIOLATION_WINDOWS, Protocol, run_trials, violation_window  # noqa: E402
from papl.runners.papl_runner import CheckpointError, resolve_policy  # noqa: E402

WINDOW_NAMES = tuple(w for w, _, _ in VIOLATION_WINDOWS)          # carving, dismount, pushing, mount


def com_y_overrides(c_y: float) -> list:
    """Config overrides that give every trial the lateral CoM shift ``c_y`` and draw the rest of x_int from
    Table I's testing column: the training mode at the testing column's full share, with com_shift's y column
    drawn from [c_y, c_y] (x, z: the testing column's +-0.1)."""
    return ["domain_rand.mode=train", "domain_rand.test_share=1.0",
            f"domain_rand.draw_ranges={{com_shift: [[-0.1, 0.1], [{c_y}, {c_y}], [-0.1, 0.1]]}}"]


def lateral_offset(jac_carving, jac_pushing, action_scale: float, offset_y: float, windows=None, phases=None):
    """A ``run_trials`` policy wrapper: the mean action plus the joint change (in action units) that moves the
    trunk ``offset_y`` m sideways (+: left) with the feet kept, PUSHING's in PUSHING, CARVING's in CARVING,
    between them in the transitions (``com_correction.joint_change``); in the windows of ``windows`` only, or,
    with ``phases`` = (lo, hi) in units of pi, in that stretch of the clock only (in_phase_range)."""
    import torch
    from papl.runners.com_correction import joint_change
    off = np.array([0.0, offset_y])

    def wrap(policy, env):
        def act(obs):
            a = policy(obs)
            if offset_y == 0.0:
                return a
            d = joint_change(jac_carving, jac_pushing, np.tile(off, (len(env.phase), 1)), env.phase, action_scale)
            if phases is not None:
                d = d * in_phase_range(env.phase, *phases)[:, None]
            elif windows is not None:
                d = d * np.isin(violation_window(env.phase), list(windows))[:, None]
            return a + torch.as_tensor(d, dtype=a.dtype, device=a.device)
        return act
    return wrap


def summary(rec: dict) -> dict:
    v = np.asarray(rec["violated"], bool)
    windows = violation_window(rec["violation_phase"][v])
    t = np.asarray(rec["violation_time_s"], float)[v]

    def mean(name):
        x = np.asarray(rec[name], float)
        return float(np.nanmean(x)) if np.isfinite(x).any() else None
    return {"trials": int(len(v)), "violated": int(v.sum()),
            "windows": {w: int((windows == w).sum()) for w in WINDOW_NAMES},
            "mean_violation_time_s": float(t.mean()) if len(t) else None,
            "left_feet_ground_pushing": mean("left_feet_ground_pushing"),
            "mean_speed_pushing": mean("mean_speed_pushing")}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", required=True, help="a model_N.pt, a run folder or a shipped policy folder")
    p.add_argument("--commands", default="0.5,0.0;1.0,0.0", help='"c_v,c_omega;..."')
    p.add_argument("--trials", type=int, default=10, help="trials per command and c_y")
    p.add_argument("--duration_s", type=float, default=20.0)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--hold_phase", type=float, help="hold the clock at this phase (4.712: PUSHING)")
    p.add_argument("--com_y", default="-0.1,0,0.1", help="comma-separated lateral CoM shifts c_y, m (+: left)")
    p.add_argument("--offsets", default="-0.04,-0.02,0,0.02,0.04",
                   help="comma-separated lateral trunk offsets b added through the references' Jacobian, m (+: left)")
    p.add_argument("--windows", default="pushing,mount",
                   help="comma-separated phase windows the offset acts in (carving, dismount, pushing, mount; "
                        "'all': every window)")
    p.add_argument("--phases", default=None,
                   help="LO,HI in units of pi: the offset acts where the clock is in [LO, HI) pi instead of --windows "
                        "(session 44: 1.6,1.9, the hop; LO > HI wraps through 0)")
    a = p.parse_args(argv)
    try:
        com_ys, offsets = numbers(a.com_y, "--com_y"), numbers(a.offsets, "--offsets")
        if a.trials < 1:
            raise ValueError("--trials must be >= 1")
        if a.windows == "all":
            windows = None
        else:
            windows = [w.strip() for w in a.windows.split(",")]
            if not windows or any(w not in WINDOW_NAMES for w in windows):
                raise ValueError(f"--windows takes 'all' or names among {list(WINDOW_NAMES)}, got {a.windows!r}")
        phases = None
        if a.phases is not None:
            phases = list(parse_phase_range(a.phases, "--phases"))
            windows = None
        ckpt, saved = resolve_policy(a.checkpoint)
        evs = {}
        for c_y in com_ys:
            protocol = Protocol(trials=a.trials, duration_s=a.duration_s, seed=a.seed, hold_phase=a.hold_phase,
                                overrides=com_y_overrides(c_y))
            evs[c_y] = Evaluation(ckpt, saved, None, protocol, a.commands, None)
    except (ValueError, ConfigError, CheckpointError, FileNotFoundError) as e:
        print(f"probe_lateral_offset.py: error: {e}", file=sys.stderr)
        return 2
    from papl.runners.com_correction import ComCorrection
    ev0 = next(iter(evs.values()))
    correction = ComCorrection(ev0.cfg)
    jac_c, jac_p = correction.jac_carving[:, :2], correction.jac_pushing[:, :2]      # (12, 2): d q / d (x, y)
    out = {}
    for c_y, ev in evs.items():
        n = len(ev.commands) * a.trials
        for b in offsets:
            rec = run_trials(ev.cfg.to_dict(), ckpt, ev.commands, 0, a.trials, a.hold_phase, n, a.duration_s,
                             wrap_policy=lateral_offset(jac_c, jac_p, correction.action_scale, b, windows, phases))
            drawn = rec["x_int"][:, correction.cols.start + 1]
            if not np.allclose(drawn, c_y):
                raise RuntimeError(f"the trials' c_y is not {c_y}: {drawn[:3]}")
            r = out.setdefault(str(c_y), {})[str(b)] = summary(rec)
            t = "-" if r["mean_violation_time_s"] is None else f"{r['mean_violation_time_s']:.1f}"
            lfg, spd = (("-" if r[k] is None else f"{r[k]:.2f}") for k in ("left_feet_ground_pushing", "mean_speed_pushing"))
            print(f"c_y {c_y:+.3f}  b {b:+.3f}: violated {r['violated']:3d} of {r['trials']}  C/D/P/M "
                  + "/".join(str(r["windows"][w]) for w in WINDOW_NAMES)
                  + f"  mean time to violation {t} s  left feet on the ground {lfg}  push speed {spd} m/s", flush=True)
    print(json.dumps({"checkpoint": os.path.abspath(ckpt), "commands": ev0.commands.tolist(),
                      "trials_per_command": a.trials, "duration_s": a.duration_s, "hold_phase": a.hold_phase,
                      "windows": windows, "phases": phases, "seed": a.seed, "results": out}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
