#!/usr/bin/env python
"""The paper's ablation (Fig. 6): PAPL against No-FiLM, No-Extero, No-Priv and MoE, by the same protocol.

  python scripts/ablate.py --runs papl=logs/papl/<run> papl_no_film=logs/papl_no_film/<run> ... --grid coarse
  python scripts/ablate.py --train --iterations 300 --seed 1 --num_envs 32 --grid coarse --trials 3

Each run is evaluated with scripts/evaluate.py's protocol (the same flags and defaults: the paper's
Sec. V-B); --train first trains every task of --tasks with scripts/train.py (same seed and budget).
Writes to --out (default logs/ablation/<timestamp>/): one folder per run (summary.json,
commands.csv, heatmap.png), table.md and table.json (area_0.3, violations, mean error, budget per
run), and command_area.png (the runs' command-area curves overlaid).  The last line of stdout is
the table as one JSON object.
"""
import argparse
import datetime
import glob
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from papl.config import ConfigError  # noqa: E402
from papl.eval.report import Evaluation, add_protocol_args, protocol_from_args  # noqa: E402
from papl.eval.tracking import jsonable, protocol_dict  # noqa: E402
from papl.runners.papl_runner import CheckpointError, resolve_policy  # noqa: E402
from papl.tasks import task_names  # noqa: E402
from papl.utils.device import check_device  # noqa: E402

ABLATIONS = ("papl", "papl_no_film", "papl_no_extero", "papl_no_priv", "papl_moe")


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", nargs="+", default=[], metavar="TASK=PATH",
                   help="runs to compare: task name = run folder, model_N.pt or shipped policy folder")
    p.add_argument("--train", action="store_true", help="train every task of --tasks first (scripts/train.py)")
    p.add_argument("--tasks", default=",".join(ABLATIONS), help="with --train: comma-separated tasks")
    p.add_argument("--iterations", type=int, default=300, help="with --train: PPO iterations per task")
    p.add_argument("--num_envs", type=int, default=32, help="with --train: environments")
    p.add_argument("--train_set", action="append", default=[], metavar="KEY=VALUE",
                   help="with --train: config overrides given to every training run")
    p.add_argument("--log_root", default=os.path.join(ROOT, "logs"))
    p.add_argument("--out")
    add_protocol_args(p)
    a = p.parse_args(argv)
    if not a.runs and not a.train:
        p.error("give --runs TASK=PATH ... or --train")
    runs = []
    for item in a.runs:
        if "=" not in item:
            p.error(f"--runs wants TASK=PATH, got {item!r}")
        task, path = item.split("=", 1)
        if task not in task_names():
            p.error(f"--runs: unknown task {task!r}; valid tasks: {task_names()}")
        runs.append((task, path))
    a.run_list = runs
    if a.train:
        a.task_list = [t.strip() for t in a.tasks.split(",") if t.strip()]
        bad = [t for t in a.task_list if t not in task_names()]
        if bad:
            p.error(f"--tasks: unknown {bad}; valid tasks: {task_names()}")
        if a.iterations < 1:
            p.error("--iterations must be >= 1")
    return a


def train_task(a, task: str) -> tuple[str, dict]:
    """scripts/train.py for one task; returns its run folder and the budget it used."""
    name = f"ablate_s{a.seed}"
    cmd = [sys.executable, os.path.join(ROOT, "scripts", "train.py"), "--task", task, "--num_envs", str(a.num_envs),
           "--max_iterations", str(a.iterations), "--seed", str(a.seed), "--run_name", name, "--log_root", a.log_root]
    for s in a.train_set:
        cmd += ["--set", s]
    print(f"training {task}: {' '.join(cmd[1:])}", file=sys.stderr, flush=True)
    r = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit(f"error: training {task} failed:\n{r.stderr[-2000:]}")
    run = sorted(glob.glob(os.path.join(a.log_root, task, f"*_{name}")))[-1]
    return run, {"iterations": a.iterations, "num_envs": a.num_envs, "seed": a.seed,
                 "command": " ".join(["python"] + cmd[1:])}


def table_md(rows: list) -> str:
    lines = ["| run | area_0.3 | violations / trials | mean error | budget |", "| --- | --- | --- | --- | --- |"]
    for r in rows:
        err = "n/a" if r["mean_error"] is None else f"{r['mean_error']:.3f}"
        budget = r.get("budget") or {}
        b = f"{budget['iterations']} it x {budget['num_envs']} envs" if budget else "given"
        lines.append(f"| {r['task']} | {r['area_0.3']:.3f} | {r['violations']} / {r['trials']} | {err} | {b} |")
    return "\n".join(lines) + "\n"


def main(argv=None):
    a = parse(argv)
    try:
        check_device(a.device)
        protocol = protocol_from_args(a)
    except ValueError as e:
        sys.exit(f"error: {e}")
    runs = [(task, path, None) for task, path in a.run_list]
    if a.train:
        for task in a.task_list:
            path, budget = train_task(a, task)
            runs.append((task, path, budget))
    evals = []
    for task, path, budget in runs:                 # every run checked before any evaluation starts
        try:
            ckpt, saved = resolve_policy(path)
            evals.append((task, budget, Evaluation(ckpt, saved, task, protocol, a.commands, a.grid)))
        except (CheckpointError, ConfigError, ValueError) as e:
            sys.exit(f"error: {task}: {e}")
    out = a.out or os.path.join(a.log_root, "ablation", datetime.datetime.now().strftime("%Y-%m-%d_%H-%M-%S"))
    os.makedirs(out, exist_ok=True)
    rows, curves = [], {}
    for task, budget, ev in evals:
        summary, records = ev.run(os.path.join(out, task), num_workers=a.num_workers, device=a.device, label=task)
        curves[task] = records
        rows.append(jsonable({"task": task, "checkpoint": summary["checkpoint"], "area_0.3": summary["area_0.3"],
                              "violations": summary["violations"], "trials": summary["trials"],
                              "mean_error": summary["mean_error"], "mean_cycles": summary["mean_cycles"],
                              "budget": budget, "wall_time_s": summary["wall_time_s"]}))
    from papl.eval import plots
    plots.command_area_plot(curves, os.path.join(out, "command_area.png"), "ablation: command area")
    table = {"rows": rows, "protocol": jsonable(protocol_dict(protocol)), "grid": a.grid, "commands": a.commands}
    with open(os.path.join(out, "table.json"), "w") as fh:
        json.dump(table, fh, indent=1)
    with open(os.path.join(out, "table.md"), "w") as fh:
        fh.write(table_md(rows))
    print(table_md(rows), file=sys.stderr)
    print(json.dumps(table))


if __name__ == "__main__":
    main()
