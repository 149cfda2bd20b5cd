#!/usr/bin/env python
"""Timelines of a few protocol trials: what the board and the feet do, step by step (issue 11).

evaluate.py gives a trial's means; this gives its course.  It rides --trials trials of one command under
the protocol (the same settings, the same Table I draws as evaluate.py's trials of that command when
that command is first in its --commands: trial j is environment j) and prints, every --every_s seconds,
each trial's deck speed v^S_D,x and its feet on the deck (of 4), 'xx' once it has violated.  Below the
table, for every mount of every trial (``TrialAccumulator.mount_events``: a PUSHING segment's end, the last
before the next CARVING start, reached without a violation): the deck speed at its last PUSHING step, at
the first CARVING step after it and the feet on the deck there, which tells a mount that keeps the push's
speed from a robot that stays beside the board and stops it (session 17).

  python scripts/trace_ride.py --checkpoint resources/policies/papl_merged_wip --command 1.0,0.0
  python scripts/trace_ride.py --checkpoint <ckpt> --command 0.5,0.3 --trials 4 --duration_s 20 --out trace.npz

--feet START,END (seconds) adds, for each trial, every --feet_every_s seconds of that span, each foot's state
(FR FL RR RL: D on the deck, g on the ground, . in the air), which calves touch the board (C; session 25), the trunk's
lateral place body_y and the left feet's
x, y, z in S, the deck's roll and the feet's normal forces on the deck, and above it the trial's lateral CoM shift,
friction and payload (session 24: where a failed mount leaves the left feet; the deck's left edge is at y = 0.135).

--out writes the per-step arrays (t, phase, deck_speed, feet_on_deck, left_feet_ground, violated: (steps, trials));
the ride stops early once every trial has violated.
The last line of stdout is a JSON summary (the mounts and their means).
"""
import argparse
import json
import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from papl.assets.build_urdf import LEGS  # noqa: E402
from papl.config import ConfigError  # noqa: E402
from papl.envs.domain_rand import X_INT_NAMES  # noqa: E402
from papl.envs.phase_windows import VIOLATION_WINDOWS, violation_window  # noqa: E402
from papl.envs.robot import LEFT_FEET  # noqa: E402
from papl.eval.report import Evaluation  # noqa: E402
from papl.eval.tracking import Protocol, run_trials  # noqa: E402
from papl.runners.papl_runner import CheckpointError, resolve_policy  # noqa: E402


def window_speeds(phase: np.ndarray, speed: np.ndarray, violated: np.ndarray) -> dict:
    """The deck speed v^S_D,x at the first and the last step of every complete pass through each phase
    window (VIOLATION_WINDOWS; arrays (steps, trials)) and its lowest in the pass, of the trials not yet
    violated at its last step, averaged over the passes: e.g. how much of the board's speed a dismount
    keeps (session 23)."""
    names = violation_window(phase).reshape(phase.shape)
    out = {}
    for name, _, _ in VIOLATION_WINDOWS:
        starts, ends, lows = [], [], []
        for i in range(phase.shape[1]):
            inside = names[:, i] == name
            edges = np.flatnonzero(np.diff(inside.astype(int)))      # k: inside changes between k and k + 1
            for a, b in zip(edges[:-1], edges[1:]):
                if not inside[a] and inside[a + 1] and not violated[b, i]:   # a complete pass a + 1 .. b
                    starts.append(speed[a + 1, i]); ends.append(speed[b, i]); lows.append(speed[a + 1:b + 1, i].min())
        mean = (lambda xs: float(np.mean(xs)) if xs else None)  # noqa: E731
        out[name] = {"passes": len(starts), "start": mean(starts), "lowest": mean(lows), "end": mean(ends)}
    return out


def print_feet(feet: dict, x_int: np.ndarray, phase: np.ndarray, speed: np.ndarray, violated: np.ndarray,
               t: np.ndarray, span: tuple, every_s: float) -> None:
    """--feet's table: per trial, its draw's lateral CoM shift, friction and payload, then one row per
    ``every_s`` of ``span``: the feet's contacts, the trunk's y and the left feet's places in S, the deck's roll
    and the feet's forces on the deck (N)."""
    pick = {n: X_INT_NAMES.index(n) for n in ("com_shift[1]", "friction", "payload_mass")}
    every = max(1, int(round(every_s / t[0])))         # t[k] = (k + 1) dt
    rows = [k for k in range(len(t)) if span[0] <= t[k] <= span[1]][::every]
    for i in range(x_int.shape[0]):
        print(f"feet: trial {i}: " + ", ".join(f"{n} {x_int[i, j]:+.3f}" for n, j in pick.items()))
        for k in rows:
            if violated[k, i]:
                print(f"  t {t[k]:5.2f}  violated")
                break
            code = "".join("D" if feet["on_deck"][k, i, j] else ("g" if feet["on_ground"][k, i, j] else ".")
                           for j in range(4))
            p = feet["foot_pos_S"][k, i]
            left = "  ".join(f"{leg} {p[j, 0]:+.2f},{p[j, 1]:+.2f},{p[j, 2]:+.2f}"
                             for j, leg in enumerate(LEGS) if LEFT_FEET[j])
            force = " ".join(f"{x:3.0f}" for x in feet["deck_force"][k, i])
            calf = "".join("C" if feet["calf_board"][k, i, j] else "." for j in range(4))
            print(f"  t {t[k]:5.2f} phase {phase[k, i] / np.pi:4.2f} pi  v {speed[k, i]:+.2f}  feet {code}  calf {calf}  "
                  f"body_y {feet['body_y'][k, i]:+.3f}  {left}  roll {feet['deck_roll'][k, i]:+.3f}  F {force}")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", required=True, help="a model_N.pt, a run folder or a shipped policy folder")
    p.add_argument("--command", default="1.0,0.0", help="c_v,c_omega")
    p.add_argument("--trials", type=int, default=6)
    p.add_argument("--duration_s", type=float, default=40.0)
    p.add_argument("--every_s", type=float, default=0.5, help="seconds between the table's columns")
    p.add_argument("--domain", default="test", choices=("test", "train", "nominal"))
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default=None, help="write the per-step arrays here (.npz)")
    p.add_argument("--feet", default=None, metavar="START,END", help="the feet's states over this span (s)")
    p.add_argument("--feet_every_s", type=float, default=0.2, help="seconds between --feet's rows")
    a = p.parse_args(argv)
    try:
        if a.every_s <= 0 or a.feet_every_s <= 0:
            raise ValueError("--every_s and --feet_every_s must be > 0")
        feet_span = None
        if a.feet is not None:
            try:
                feet_span = tuple(float(x) for x in a.feet.split(","))
            except ValueError:
                feet_span = ()
            if len(feet_span) != 2 or not 0 <= feet_span[0] < feet_span[1]:
                raise ValueError(f"--feet takes START,END in seconds with 0 <= START < END, got {a.feet!r}")
        ckpt, saved = resolve_policy(a.checkpoint)
        protocol = Protocol(trials=a.trials, duration_s=a.duration_s, domain=a.domain, seed=a.seed)
        ev = Evaluation(ckpt, saved, None, protocol, a.command, None)
        if len(ev.commands) != 1:
            raise ValueError(f"--command takes one command 'c_v,c_omega', got {a.command!r}")
    except (ValueError, ConfigError, CheckpointError, FileNotFoundError) as e:
        print(f"trace_ride.py: error: {e}", file=sys.stderr)
        return 2
    log = {k: [] for k in ("phase", "mode", "deck_speed", "feet_on_deck", "left_feet_ground", "ended")}
    feet_log = {k: [] for k in ("on_deck", "on_ground", "foot_pos_S", "body_y", "deck_roll", "deck_force", "calf_board")}
    draws = []

    def hook(env, t):
        f = env.frames
        if feet_span is not None:
            if not draws:
                draws.append(np.array(env.x_int, float))
            feet_log["on_deck"].append(f["foot_on_deck"].copy()); feet_log["on_ground"].append(f["foot_on_ground"].copy())
            feet_log["foot_pos_S"].append(f["foot_pos_S"].copy()); feet_log["body_y"].append(f["body_pos_S"][:, 1].copy())
            feet_log["deck_roll"].append(env.world.board_q[:, 0].copy())
            feet_log["deck_force"].append(np.linalg.norm(env.foot_deck_force_W, axis=-1))
            feet_log["calf_board"].append(env.world.calf_board.copy())
        log["phase"].append(env.phase.copy()); log["mode"].append(env.mode.copy())
        log["deck_speed"].append(f["deck_vel_S"][:, 0].copy())
        log["feet_on_deck"].append(f["foot_on_deck"].sum(1))
        log["left_feet_ground"].append(f["foot_on_ground"][:, LEFT_FEET].sum(1))
        log["ended"].append(env.terminated.copy())

    dt = ev.cfg.sim.dt * ev.cfg.sim.substeps
    ms: list = []                                         # the accumulator's mount events
    run_trials(ev.cfg.to_dict(), ckpt, ev.commands, 0, a.trials, None, a.trials, a.duration_s, hook=hook,
               mount_events=ms)
    arr = {k: np.stack(v) for k, v in log.items()}
    violated = np.cumsum(arr.pop("ended"), 0) > 0
    t = dt * np.arange(1, len(violated) + 1)
    every = max(1, int(round(a.every_s / dt)))
    cols = range(every - 1, len(t), every)
    print("t (s)    " + " ".join(f"{t[k]:5.1f}" for k in cols))
    def row(label, values, i, fmt):
        return label + " ".join("   xx" if violated[k, i] else format(values[k, i], fmt) for k in cols)

    for i in range(a.trials):
        print(row(f"v {i:<6d} ", arr["deck_speed"], i, "+5.2f"))
        print(row(f"feet {i:<3d} ", arr["feet_on_deck"], i, "5d"))
    if feet_span is not None:
        print_feet({k: np.stack(v) for k, v in feet_log.items()}, draws[0], arr["phase"], arr["deck_speed"],
                   violated, t, feet_span, a.feet_every_s)
    for m in ms:
        print(f"mount: trial {m['trial']} at {t[m['push_end_step']]:.2f} s: v {m['speed_push_end']:+.2f} -> "
              f"{m['speed_carving_start']:+.2f} m/s at {t[m['carving_start_step']]:.2f} s, "
              f"{m['feet_on_deck']} feet on the deck")
    if a.out:
        np.savez_compressed(a.out, t=t, violated=violated, **arr)
    on = [m for m in ms if m["feet_on_deck"] == 4]
    windows = window_speeds(arr["phase"], arr["deck_speed"], violated)
    for name, w in windows.items():
        print(f"{name:9s} deck speed at its first step / lowest / last step: {w['start']:+.3f} / {w['lowest']:+.3f} / {w['end']:+.3f} m/s "
              f"({w['passes']} passes)" if w["passes"] else f"{name:9s} no complete pass")
    mean = lambda xs: float(np.mean(xs)) if xs else None  # noqa: E731
    print(json.dumps({"checkpoint": os.path.abspath(ckpt), "command": ev.commands[0].tolist(), "trials": a.trials,
                      "violated": int(violated[-1].sum()), "mounts": len(ms), "mounted": len(on),
                      "speed_push_end": mean([m["speed_push_end"] for m in ms]),
                      "speed_carving_start_mounted": mean([m["speed_carving_start"] for m in on]),
                      "speed_carving_start_not_mounted": mean([m["speed_carving_start"] for m in ms if m not in on]),
                      "window_speeds": windows, "mount_list": ms}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
