#!/usr/bin/env python
"""How long the learner waits on the simulator: real PPO iterations, prints one JSON object.

Runs PaplRunner.learn (the training path of scripts/train.py, without logs or checkpoints) for
--iterations iterations with K simulator workers, once with runner.overlap_collection=false
(rsl-rl's collect-then-update) and once with it true (rollout i+1 collected while PPO updates on
rollout i), alternately for --repeats rounds, and reports per mode the medians over all timed
iterations (the first of each run, which always collects alone, is left out):

wait_s                 time the learner spent waiting for the simulator in an iteration
learn_s                time of PPO's update
iteration_s            wall-clock time of an iteration
rollout_s              time the rollout itself took (in the background thread when overlapped)
wait_fraction          wait_s / iteration_s (median of the per-iteration ratios)
env_steps_per_s        num_envs * num_steps_per_env / iteration_s
speedup                overlapped env_steps_per_s / sequential env_steps_per_s (same run)

  python scripts/benchmark_train.py --num_envs 32 --num_workers 1 --iterations 8 --repeats 3
"""
import argparse
import contextlib
import io
import json
import os
import platform
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import torch  # noqa: E402

from papl.config import apply_overrides, set_by_path  # noqa: E402
from papl.envs.workers import make_env  # noqa: E402
from papl.runners.papl_runner import PaplRunner  # noqa: E402
from papl.tasks import get_task_config, task_names, train_cfg  # noqa: E402


def run_once(cfg, overlap: bool, iterations: int) -> list:
    tc = train_cfg(cfg)
    tc["overlap_collection"] = overlap
    env = make_env(cfg)
    try:
        with contextlib.redirect_stdout(io.StringIO()):        # rsl-rl prints the models
            runner = PaplRunner(env, tc, log_dir=None, device="cpu")
        runner.learn(iterations)
        return runner.iteration_timings[1:]
    finally:
        env.close()


def summary(rows: list, steps: int) -> dict:
    med = lambda k: statistics.median(r[k] for r in rows)
    return {"wait_s": med("wait"), "learn_s": med("learn"), "iteration_s": med("iteration"),
            "rollout_s": med("rollout"),
            "wait_fraction": statistics.median(r["wait"] / r["iteration"] for r in rows),
            "env_steps_per_s": steps / med("iteration"), "timed_iterations": len(rows)}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", default="papl", choices=task_names())
    p.add_argument("--num_envs", type=int, default=32)
    p.add_argument("--num_workers", type=int, default=1, help="simulator workers (>= 1: overlap needs workers)")
    p.add_argument("--iterations", type=int, default=8, help="PPO iterations per run (the first is not timed)")
    p.add_argument("--repeats", type=int, default=3, help="runs per mode, alternating")
    p.add_argument("--torch_threads", type=int, default=1, help="torch intra-op threads of the learner")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override")
    a = p.parse_args(argv)
    if a.num_workers < 1:
        p.error("--num_workers must be >= 1 (collection overlaps only with simulator workers)")
    if a.iterations < 2:
        p.error("--iterations must be >= 2 (the first iteration is not timed)")
    torch.set_num_threads(a.torch_threads)
    cfg = get_task_config(a.task)
    set_by_path(cfg, "env.num_envs", a.num_envs)
    set_by_path(cfg, "env.num_workers", a.num_workers)
    apply_overrides(cfg, a.set)
    torch.manual_seed(cfg.env.seed)
    rows = {False: [], True: []}
    for _ in range(a.repeats):
        for overlap in (False, True):
            rows[overlap] += run_once(cfg, overlap, a.iterations)
    steps = a.num_envs * cfg.runner.num_steps_per_env
    seq, ovl = summary(rows[False], steps), summary(rows[True], steps)
    print(json.dumps({
        "task": a.task, "num_envs": a.num_envs, "num_workers": a.num_workers,
        "num_steps_per_env": cfg.runner.num_steps_per_env, "iterations": a.iterations, "repeats": a.repeats,
        "torch_threads": a.torch_threads, "cpu_count": os.cpu_count(), "machine": platform.processor() or platform.machine(),
        "sequential": seq, "overlapped": ovl,
        "speedup": ovl["env_steps_per_s"] / seq["env_steps_per_s"]}, indent=1))


if __name__ == "__main__":
    main()
