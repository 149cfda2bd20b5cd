#!/usr/bin/env python
"""Train PAPL (paper Sec. IV).  Until the learning stack lands (issue 4), this runs the
environment with a zero-action policy for --max_iterations x 24 steps and prints what happened:
episode lengths, termination causes, reward sums, speed.  The flags are the final ones."""
import argparse
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import numpy as np  # noqa: E402
import torch  # noqa: E402

from papl.config import ConfigError  # noqa: E402
from papl.tasks import get_task_config, task_names  # noqa: E402


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--task", default="papl", help=f"one of {task_names()}")
    p.add_argument("--num_envs", type=int)
    p.add_argument("--max_iterations", type=int, default=5)
    p.add_argument("--seed", type=int)
    p.add_argument("--device", default="cpu")
    p.add_argument("--headless", action="store_true", help="accepted for legged_gym compatibility (always headless)")
    p.add_argument("--resume", action="store_true")
    p.add_argument("--load_run")
    p.add_argument("--checkpoint", type=int)
    p.add_argument("--run_name", default="")
    p.add_argument("--log_root", default="logs")
    a = p.parse_args(argv)
    if a.task not in task_names():
        p.error(f"unknown task {a.task!r}; valid tasks: {task_names()}")
    return a


def main(argv=None):
    a = parse(argv)
    from papl.envs.skate_env import SkateEnv
    over = {"env": {"device": a.device}}
    if a.seed is not None:
        over["env"]["seed"] = a.seed
    try:
        cfg = get_task_config(a.task, over)
    except ConfigError as e:
        sys.exit(f"error: {e}")
    env = SkateEnv(cfg, num_envs=a.num_envs)
    steps = 24 * a.max_iterations
    lengths, t0 = [], time.perf_counter()
    causes = {}
    ep_len = np.zeros(env.num_envs)
    ret = np.zeros(env.num_envs)
    rets = []
    for _ in range(steps):
        _, rew, done, extras = env.step(torch.zeros(env.num_envs, 12))
        ep_len += 1
        ret += rew.numpy()
        for k, v in extras["log"].items():
            if k.startswith("Episode_Termination/"):
                causes[k.split("/")[1]] = causes.get(k.split("/")[1], 0) + v
        d = done.numpy()
        lengths += list(ep_len[d]); rets += list(ret[d])
        ep_len[d] = 0; ret[d] = 0
    wall = time.perf_counter() - t0
    print(json.dumps({"task": a.task, "policy": "zero action (learning arrives with issue 4)",
                      "num_envs": env.num_envs, "env_steps": steps * env.num_envs,
                      "episodes_ended": len(lengths),
                      "mean_episode_length_s": float(np.mean(lengths) * env.dt) if lengths else None,
                      "mean_return": float(np.mean(rets)) if rets else None,
                      "termination_causes": causes, "blowups": env.blowups_total,
                      "env_steps_per_s": round(steps * env.num_envs / wall, 1)}))
    env.close()


if __name__ == "__main__":
    main()
