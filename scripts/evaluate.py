#!/usr/bin/env python
"""Command-tracking evaluation of a policy: the paper's Sec. V-B protocol (Fig. 6).

  python scripts/evaluate.py --checkpoint resources/policies/papl --grid coarse
  python scripts/evaluate.py --checkpoint logs/papl/<run> --commands "0.5,0.3;1.0,-0.3" --num_workers 2
  python scripts/evaluate.py --checkpoint logs/papl/<run>/model_500.pt --hold_phase 1.571 --board_speed 1.0 \\
      --duration_s 20 --commands "1.0,0.3;1.0,-0.3"                      # carving alone

--checkpoint: a run folder (its newest model_N.pt), a model_N.pt, or a shipped policy folder
(model.pt + config.yaml).  The defaults are the paper's: 10 trials per command with x_int from
Table I's testing column, T_phi = 10 s, 40 s, a random body perturbation every 4 s, commands held
fixed, the clock starting at phi_0 = pi with the board at rest (each trial pushes off, then
carves).  Writes summary.json, commands.csv, heatmap.png and command_area.png to --out (default
<run>/eval/<timestamp>/); the last line of stdout is the summary as one JSON object; progress
goes to stderr.
"""
import argparse
import csv
import datetime
import json
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from papl.config import ConfigError  # noqa: E402
from papl.tasks import task_names  # noqa: E402

CSV_FIELDS = ("c_v", "c_omega", "trials", "violations", "error", "error_v", "error_w", "distance_m",
              "mean_speed_pushing", "mean_yaw_rate_carving", "feet_on_deck_carving", "right_feet_on_deck_pushing",
              "left_feet_ground_pushing", "cycles", "cycles_ridden", "pushing_s", "carving_s",
              "mean_violation_time_s")


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", required=True, help="run folder, model_N.pt, or shipped policy folder")
    p.add_argument("--task", help=f"one of {task_names()} (default: the task stored with the checkpoint)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--commands", help='"c_v,c_omega;c_v,c_omega;..."')
    g.add_argument("--grid", help="full (0.05 steps, 651 commands), coarse (0.25 x 0.1, 77) or a step size")
    p.add_argument("--trials", type=int, default=10)
    p.add_argument("--duration_s", type=float, default=40.0)
    p.add_argument("--phase_period", type=float, default=10.0, help="T_phi, s")
    p.add_argument("--perturb_every_s", type=float, default=4.0, help="s between body perturbations (0: none)")
    p.add_argument("--domain", choices=("test", "train", "nominal"), default="test")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--num_workers", type=int, default=0, help="processes riding batches of commands (0: this one)")
    p.add_argument("--phase0", type=float, default=3.14159265, help="phase at t = 0, rad")
    p.add_argument("--hold_phase", type=float, help="hold the clock at this phase for the whole trial")
    p.add_argument("--board_speed", type=float, default=0.0, help="m/s, board speed at t = 0")
    p.add_argument("--device", default="cpu")
    p.add_argument("--out", help="output folder (default: <checkpoint folder>/eval/<timestamp>/)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override, applied last")
    a = p.parse_args(argv)
    if a.task is not None and a.task not in task_names():
        p.error(f"unknown task {a.task!r}; valid tasks: {task_names()}")
    if a.num_workers < 0:
        p.error("--num_workers must be >= 0")
    return a


def git_commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()
    except OSError:
        return "unknown"


def main(argv=None):
    a = parse(argv)
    import numpy as np
    from papl.eval import plots
    from papl.eval.tracking import (Protocol, check_commands, command_records, evaluate, grid_commands, jsonable,
                                    parse_commands, protocol_config, protocol_dict, summarize)
    from papl.runners.papl_runner import CheckpointError, resolve_policy
    from papl.utils.device import check_device
    try:
        check_device(a.device)
        ckpt, saved = resolve_policy(a.checkpoint)
        protocol = Protocol(trials=a.trials, duration_s=a.duration_s, phase_period=a.phase_period,
                            perturb_every_s=a.perturb_every_s, domain=a.domain, seed=a.seed, phase0=a.phase0,
                            hold_phase=a.hold_phase, board_speed=a.board_speed, overrides=a.set)
        task, cfg = protocol_config(saved, a.task, protocol)
        v_values = w_values = None
        if a.commands:
            commands = parse_commands(a.commands)
        else:
            commands, v_values, w_values = grid_commands(a.grid or "coarse", cfg)
        commands = check_commands(commands, cfg)
    except (CheckpointError, ConfigError, ValueError) as e:
        sys.exit(f"error: {e}")
    # the network must match before hundreds of trials start: one small load, here
    try:
        _check_loadable(cfg, ckpt)
    except CheckpointError as e:
        sys.exit(f"error: {e}")
    out = a.out or os.path.join(os.path.dirname(os.path.abspath(ckpt)), "eval",
                                datetime.datetime.now().strftime("%Y-%m-%d_%H-%M-%S"))
    os.makedirs(out, exist_ok=True)
    steps_per_trial = int(round(protocol.duration_s / (cfg.sim.dt * cfg.sim.substeps)))
    from tqdm import tqdm
    bar = tqdm(total=len(commands), unit="cmd", desc="evaluate", file=sys.stderr)
    t0 = time.monotonic()
    trials = evaluate(cfg, ckpt, commands, protocol, num_workers=a.num_workers, device=a.device,
                      progress=bar.update)
    bar.close()
    wall = time.monotonic() - t0
    records = command_records(commands, trials, protocol.trials)
    total_steps = len(commands) * protocol.trials * steps_per_trial
    summary = {
        **summarize(records),
        "checkpoint": os.path.abspath(ckpt), "task": task, "git_commit": git_commit(),
        "protocol": protocol_dict(protocol), "grid": a.grid if not a.commands else None,
        "num_workers": a.num_workers, "wall_time_s": round(wall, 1), "env_steps": total_steps,
        "env_steps_per_s": round(total_steps / max(wall, 1e-9), 1), "out": os.path.abspath(out),
    }
    with open(os.path.join(out, "summary.json"), "w") as fh:
        json.dump(jsonable({**summary, "commands": records}), fh, indent=1)
    with open(os.path.join(out, "commands.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(CSV_FIELDS + ("violation_causes",))
        for r in records:
            w.writerow([("" if (isinstance(r[k], float) and not np.isfinite(r[k])) else r[k]) for k in CSV_FIELDS]
                       + [";".join(f"{c}:{n}" for c, n in r["violation_causes"].items())])
    name = os.path.basename(os.path.dirname(os.path.abspath(ckpt)))
    plots.heatmap(records, os.path.join(out, "heatmap.png"), f"{task} ({name}): error, red = violation",
                  v_values, w_values)
    plots.command_area_plot({task: records}, os.path.join(out, "command_area.png"), f"{task} ({name})")
    print(json.dumps(jsonable(summary)))


def _check_loadable(cfg, ckpt: str) -> None:
    """Build a one-environment SkateEnv and load the checkpoint into the task's networks."""
    import copy
    from papl.config import _wrap, set_by_path
    from papl.envs.skate_env import SkateEnv
    from papl.runners.papl_runner import PaplRunner
    from papl.tasks import train_cfg
    c = _wrap(copy.deepcopy(cfg.to_dict()))
    set_by_path(c, "env.num_envs", 1)
    env = SkateEnv(c)
    try:
        PaplRunner(env, train_cfg(c), log_dir=None, device="cpu").load(ckpt)
    finally:
        env.close()


if __name__ == "__main__":
    main()
