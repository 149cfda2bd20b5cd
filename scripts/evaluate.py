#!/usr/bin/env python
"""Command-tracking evaluation of a policy: the paper's Sec. V-B protocol (Fig. 6).

  python scripts/evaluate.py --checkpoint resources/policies/papl --grid coarse --num_workers 2
  python scripts/evaluate.py --checkpoint logs/papl/<run> --commands "0.5,0.3;1.0,-0.3"
  python scripts/evaluate.py --checkpoint logs/papl/<run>/model_500.pt --hold_phase 1.571 --board_speed 1.0 \\
      --duration_s 20 --commands "1.0,0.3;1.0,-0.3"                      # carving alone

--checkpoint: a run folder (its newest model_N.pt), a model_N.pt, or a shipped policy folder
(model.pt + config.yaml).  --expert WINDOWS=CHECKPOINT (repeated, every phase window once) rides the
composition of experts by phase window instead, in --checkpoint's config (scripts/merge_experts.py:
does it ride, before it is distilled into one network?); an expert A+B+C is an ensemble, the mean of
those checkpoints' mean actions (--expert "carving,dismount,pushing,mount=A+B+C": the ensemble alone).  The defaults are the paper's: 10 trials
per command with x_int from Table I's testing column, T_phi = 10 s, 40 s, a random body
perturbation every 4 s, commands held fixed, the clock starting at phi_0 = pi with the board at
rest (each trial pushes off, then carves), the paper's bushing whatever training used
(papl/eval/tracking.py).  Writes
summary.json, commands.csv, heatmap.png and command_area.png to --out (default
<checkpoint folder>/eval/<timestamp>/); the last line of stdout is the summary as one JSON
object; progress goes to stderr.
"""
import argparse
import datetime
import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from papl.config import ConfigError  # noqa: E402
from papl.eval.report import Evaluation, add_protocol_args, protocol_from_args  # noqa: E402
from papl.eval.tracking import jsonable  # noqa: E402
from papl.runners.papl_runner import CheckpointError, resolve_policy  # noqa: E402
from papl.tasks import task_names  # noqa: E402
from papl.utils.device import check_device  # noqa: E402


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", required=True, help="run folder, model_N.pt, or shipped policy folder")
    p.add_argument("--task", help=f"one of {task_names()} (default: the task stored with the checkpoint)")
    p.add_argument("--out", help="output folder (default: <checkpoint folder>/eval/<timestamp>/)")
    p.add_argument("--expert", action="append", default=[], metavar="WINDOW[,WINDOW...]=CHECKPOINT",
                   help="ride a composition of experts by phase window instead (carving, dismount, pushing, mount; "
                        "each window one expert; papl/runners/merge_runner.py) in --checkpoint's config; an expert "
                        "A+B+C is the ensemble of those checkpoints (the mean of their mean actions)")
    p.add_argument("--windows", metavar="E0,E1,E2,E3",
                   help="with --expert: the windows' ends in units of pi, carving's, dismount's, pushing's, mount's "
                        "(default 0.8,1.2,1.8,2.2)")
    p.add_argument("--handoff", choices=("shared", "fresh"),
                   help="with --expert: the a_{t-1} an expert sees on the step it takes over: the previous expert's "
                        "action (shared, the default) or 0 (fresh, as at the start of its training episodes)")
    p.add_argument("--save_trials", action="store_true",
                   help="also write <out>/trials.npz: every trial's figures, violation and Table I draw "
                        "(scripts/x_int_violations.py: which parameters the violations follow)")
    add_protocol_args(p)
    a = p.parse_args(argv)
    if a.task is not None and a.task not in task_names():
        p.error(f"unknown task {a.task!r}; valid tasks: {task_names()}")
    return a


def main(argv=None):
    a = parse(argv)
    try:
        check_device(a.device)
        ckpt, saved = resolve_policy(a.checkpoint)
        experts = None
        if a.expert:
            from papl.runners.merge_runner import ENSEMBLE_SEPARATOR, expert_members, parse_assignment
            experts = {w: ENSEMBLE_SEPARATOR.join(resolve_policy(m)[0] for m in expert_members(spec))
                       for w, spec in parse_assignment(a.expert).items()}
        ev = Evaluation(ckpt, saved, a.task, protocol_from_args(a), a.commands, a.grid, experts, a.windows, a.handoff)
    except (CheckpointError, ConfigError, ValueError) as e:
        sys.exit(f"error: {e}")
    out = a.out or os.path.join(os.path.dirname(os.path.abspath(ckpt)), "eval",
                                datetime.datetime.now().strftime("%Y-%m-%d_%H-%M-%S"))
    summary, _ = ev.run(out, num_workers=a.num_workers, device=a.device, save_trials=a.save_trials)
    print(json.dumps(jsonable(summary)))


if __name__ == "__main__":
    main()
