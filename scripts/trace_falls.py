#!/usr/bin/env python
"""How a policy falls under the protocol: the side, the stance and the deck at each violation (issue 11).

evaluate.py counts the violations and their phase windows; x_int_violations.py says which Table I draws
they follow; this says what the robot was doing when it went.  It rides the protocol's trials (the same
settings and Table I draws as evaluate.py's, trial j of command i being environment i * trials + j of one
batch) and, for every trial that violates (after its first step), reads the last step before the violation
and the steps 0.5 s and 1 s before it:

- the side: the trunk's roll in the world frame at the last step (positive: the left side up, falling to
  the robot's right, where PUSHING's right feet stand on the deck; negative: to its left, the ground's side);
- the deck's roll relative to the board's frame S (positive: its right edge down);
- the feet on the deck and, of the left (FL, RL) and right (FR, RR) feet, those on the ground;
- the trunk's lateral offset from the board's centre in S (y_S, + left) and the right feet's mean y_S;
- the trunk's lateral CoM shift c_y of the draw (Table I "Shifted CoM", + left) and the phase window.

The table is one row per violation; below it the violations counted by side and window, by side and the
third of the testing column's c_y, and each side's means (the deck roll, the trunk offset, the feet).

  python scripts/trace_falls.py --checkpoint resources/policies/papl_merged_wip
  python scripts/trace_falls.py --checkpoint <ckpt> --commands "1.0,0.0" --trials 10 --domain train --out falls.npz

One process rides every trial in one batch (60 trials of 40 s: ~7 minutes on one core); a trial's course
can differ from evaluate.py's, whose workers batch the commands otherwise (docs/evaluation.md: a 40 s ride
is chaotic), so the counts are samples of the same protocol, not the same trials.  --out writes each
violation's fields (.npz), --trace_out every trial's steps (.npz).  The last line of stdout is a JSON summary.
"""
import argparse
import json
import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from papl.config import ConfigError  # noqa: E402
from papl.envs.domain_rand import X_INT_NAMES, range_thirds  # noqa: E402
from papl.envs.robot import LEFT_FEET, RIGHT_FEET  # noqa: E402
from papl.eval.report import add_trial_args, trial_evaluation  # noqa: E402
from papl.eval.tracking import VIOLATION_WINDOWS, run_trials, violation_window  # noqa: E402
from papl.runners.papl_runner import CheckpointError  # noqa: E402
from papl.utils.rotations import matrix_to_euler  # noqa: E402

LOOKBACK_S = (1.0, 0.5)                                                    # s before the last step, read too
TRACE_KEYS = ("phase", "trunk_roll", "deck_roll", "feet_on_deck", "left_ground", "right_ground", "trunk_y",
              "right_feet_y", "board_speed", "trunk_vy", "ended")
MEAN_KEYS = ("trunk_roll", "deck_roll", "trunk_y", "right_feet_y", "feet_on_deck", "left_ground")   # each side's means


def step_record(env) -> dict:
    """One step's fields of every environment (``run_trials``' hook reads them after each step)."""
    f, s = env.frames, env.state
    deck_in_S = np.einsum("nji,njk->nik", s["board_R"], s["deck_R"])        # the deck in the board's frame S
    ground = f["foot_on_ground"]
    return {"phase": env.phase.copy(),
            "trunk_roll": f["body_rpy_W"][:, 0].copy(),
            "deck_roll": matrix_to_euler(deck_in_S)[:, 0],
            "feet_on_deck": f["foot_on_deck"].sum(1),
            "left_ground": ground[:, LEFT_FEET].sum(1), "right_ground": ground[:, RIGHT_FEET].sum(1),
            "trunk_y": f["body_pos_S"][:, 1].copy(),
            "right_feet_y": f["foot_pos_S"][:, RIGHT_FEET, 1].mean(1),
            "board_speed": f["board_vel_S"][:, 0].copy(),             # the board's forward speed in S (m/s)
            "trunk_vy": f["body_vel_rel_S"][:, 1].copy(),             # the trunk's lateral speed over the board (+ left)
            "ended": env.terminated.copy()}


def fall_records(trace: dict, dt: float, com_y: np.ndarray, causes: np.ndarray) -> list[dict]:
    """Every trial's first violation from ``trace`` ({key: (steps, trials)}; ``ended`` the step's terminations,
    whose frames are already the reset's): its step, side and the fields at the last step before it and
    ``LOOKBACK_S`` before that."""
    ended = np.asarray(trace["ended"], bool)
    out = []
    for j in np.flatnonzero(ended.any(0)):
        s = int(np.argmax(ended[:, j]))
        last = s - 1                                      # the last step the trial lived through
        if last < 0:
            continue                                      # ended on its first step: nothing before it
        rec = {"trial": int(j), "step": s, "time_s": round((s + 1) * dt, 3), "cause": str(causes[j]),
               "window": str(violation_window(trace["phase"][last, j])[0]), "com_y": float(com_y[j])}
        rec["side"] = "right" if trace["trunk_roll"][last, j] > 0 else "left"
        for label, back in [("last", 0.0)] + [(f"{b:g}s", b) for b in LOOKBACK_S]:
            k = max(0, last - int(round(back / dt)))
            rec[label] = {key: float(trace[key][k, j]) for key in TRACE_KEYS if key not in ("ended", "phase")}
        out.append(rec)
    return out


def summarize_falls(falls: list[dict], com_y_all: np.ndarray, low: float, high: float) -> dict:
    """Counts by side x window and side x c_y third (with the trials in each third), and each side's means;
    ``com_y_all`` holds every trial's c_y, indexed by the falls' ``trial``."""
    third_names = ("right", "middle", "left")
    t_all = range_thirds(com_y_all, low, high)             # lower third: the CoM to the right
    by_window = {side: {name: 0 for name, _, _ in VIOLATION_WINDOWS} for side in ("right", "left")}
    by_third = {side: dict.fromkeys(third_names, 0) for side in ("right", "left")}
    for r in falls:
        by_window[r["side"]][r["window"]] = by_window[r["side"]].get(r["window"], 0) + 1
        by_third[r["side"]][third_names[int(t_all[r["trial"]])]] += 1
    means = {}
    for side in ("right", "left"):
        rs = [r for r in falls if r["side"] == side]
        means[side] = {f"{key}@{at}": (float(np.mean([r[at][key] for r in rs])) if rs else None)
                       for at in ("1s", "last") for key in MEAN_KEYS}
    return {"violations": len(falls), "trials_by_third": {n: int((t_all == i).sum()) for i, n in enumerate(third_names)},
            "by_side_window": by_window, "by_side_third": by_third, "means": means}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_trial_args(p, trials=10, domain="test")
    p.add_argument("--out", default=None, help="write every violation's fields here (.npz)")
    p.add_argument("--trace_out", default=None,
                   help="write every trial's per-step fields here (.npz: TRACE_KEYS, each (steps, trials), the x_int "
                        "draws and the commands), to compare the fallen trials with the others at the same phase")
    a = p.parse_args(argv)
    try:
        ckpt, ev = trial_evaluation(a)
    except (ValueError, ConfigError, CheckpointError, FileNotFoundError) as e:
        print(f"trace_falls.py: error: {e}", file=sys.stderr)
        return 2
    rows = {k: [] for k in TRACE_KEYS}

    def hook(env, t):
        for k, v in step_record(env).items():
            rows[k].append(v)

    n = len(ev.commands) * a.trials
    rec = run_trials(ev.cfg.to_dict(), ckpt, ev.commands, 0, a.trials, None, n, a.duration_s, hook=hook)
    trace = {k: np.stack(v) for k, v in rows.items()}
    dt = ev.cfg.sim.dt * ev.cfg.sim.substeps
    icy = X_INT_NAMES.index("com_shift[1]")
    com_y = rec["x_int"][:, icy]
    falls = fall_records(trace, dt, com_y, rec["violation_cause"])
    column = {"test": "test", "train": "train"}.get(a.domain)
    low, high = (ev.cfg.domain_rand.params.com_shift[column] if column else (-0.1, 0.1))   # nominal: the test thirds
    print(f"{'cmd':>11s} {'trial':>5s} {'t (s)':>6s} {'window':>8s} {'cause':>10s} {'c_y':>6s} {'side':>5s}  "
          f"{'roll 1s/last':>12s} {'deck 1s/last':>12s} {'on deck':>7s} {'L/R gnd':>7s} {'trunk y':>7s} {'R feet y':>8s}")
    for r in falls:
        c = ev.commands[r["trial"] // a.trials]
        b, e = r["1s"], r["last"]
        print(f"{c[0]:5.2f},{c[1]:+5.2f} {r['trial'] % a.trials:5d} {r['time_s']:6.2f} {r['window']:>8s} {r['cause']:>10s} "
              f"{r['com_y']:+6.3f} {r['side']:>5s}  {b['trunk_roll']:+5.2f}/{e['trunk_roll']:+5.2f} "
              f"{b['deck_roll']:+5.2f}/{e['deck_roll']:+5.2f}  {b['feet_on_deck']:.0f}/{e['feet_on_deck']:.0f}  "
              f"{e['left_ground']:.0f}/{e['right_ground']:.0f}   {e['trunk_y']:+6.3f} {e['right_feet_y']:+8.3f}")
    summary = summarize_falls(falls, com_y, low, high)
    print("by side and window:", json.dumps(summary["by_side_window"]))
    print(f"by side and c_y third (trials per third {summary['trials_by_third']}):",
          json.dumps(summary["by_side_third"]))
    for side, m in summary["means"].items():
        print(f"{side}: " + ", ".join(f"{k} {v:+.3f}" for k, v in m.items() if v is not None))
    if a.out:
        np.savez_compressed(a.out, falls=np.array(json.dumps(falls)), com_y=com_y, commands=ev.commands)
    if a.trace_out:
        np.savez_compressed(a.trace_out, dt=dt, x_int=rec["x_int"], x_int_names=np.array(X_INT_NAMES),
                            commands=ev.commands, trials_per_command=a.trials, **trace)
    summary.update({"checkpoint": os.path.abspath(ckpt), "trials": int(n), "domain": a.domain, "seed": a.seed,
                    "com_y_range": [low, high]})
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
