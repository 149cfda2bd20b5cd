#!/usr/bin/env python
"""Where small costs of a step go (diagnostics behind docs/scaling.md); prints one JSON object.

reset_step_ms     in-process SkateEnv.step with random actions, median time of steps in which no
                  environment was reset and of steps in which one was (and the difference)
pipe_round_trip_us  median latency of one message each way between two processes (the worker
                  busy for 10 ms between them, as a simulator step)
main_merge_us, main_obs_us  timeit of the main process's per-step work with workers: merging
                  the workers' episode statistics, copying the observation block into a TensorDict

  python scripts/profile_step.py --num_envs 16 --steps 600
"""
import argparse
import json
import multiprocessing as mp
import os
import sys
import time
import timeit

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import numpy as np  # noqa: E402
import torch  # noqa: E402

from papl.tasks import get_task_config  # noqa: E402


def reset_cost(num_envs: int, steps: int, seed: int) -> dict:
    from papl.envs.skate_env import SkateEnv
    env = SkateEnv(get_task_config("papl", {"env": {"seed": seed}}), num_envs=num_envs)
    g = torch.Generator().manual_seed(seed)
    times, resets = [], []
    for _ in range(steps):
        a = torch.empty(num_envs, 12).uniform_(-0.5, 0.5, generator=g)
        t = time.perf_counter()
        _, _, done, _ = env.step(a)
        times.append(time.perf_counter() - t)
        resets.append(int(done.sum()))
    env.close()
    times, resets = np.array(times[50:]) * 1e3, np.array(resets[50:])
    med = lambda m: round(float(np.median(times[m])), 3) if m.any() else None   # None: no such step
    plain, one = med(resets == 0), med(resets == 1)
    return {"plain_step_ms": plain, "one_reset_step_ms": one,
            "reset_extra_ms": None if plain is None or one is None else round(one - plain, 3),
            "steps_with_a_reset": float((resets > 0).mean())}


def _echo(conn):
    while True:
        if conn.recv() is None:
            return
        t = time.perf_counter()
        while time.perf_counter() - t < 0.010:
            pass
        conn.send(("stepped", None, 0.01))


def pipe_round_trip(n: int = 300) -> float:
    ctx = mp.get_context("spawn")
    a, b = ctx.Pipe()
    p = ctx.Process(target=_echo, args=(b,), daemon=True)
    p.start()
    lat = []
    for _ in range(n):
        t = time.perf_counter()
        a.send(("step",))
        while not a.poll(0.05):
            pass
        a.recv()
        lat.append(time.perf_counter() - t - 0.010)
    a.send(None)
    p.join(5)
    return float(np.median(lat[20:]) * 1e6)


def main_side(num_envs: int) -> dict:
    from papl.envs.workers import WorkerVecEnv
    env = WorkerVecEnv(get_task_config("papl", {"env": {"num_envs": num_envs}}), 1)
    try:
        for _ in range(50):
            env.step(torch.empty(num_envs, 12).uniform_(-0.5, 0.5))
        n = 2000
        return {"main_merge_us": round(timeit.timeit(env._merge_logs, number=n) / n * 1e6, 1),
                "main_obs_us": round(timeit.timeit(env._obs, number=n) / n * 1e6, 1)}
    finally:
        env.close()


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--num_envs", type=int, default=16)
    p.add_argument("--steps", type=int, default=600)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--only_reset", action="store_true", help="only the reset-step figure (older commits)")
    a = p.parse_args(argv)
    if a.num_envs < 1 or a.steps < 100:
        p.error("--num_envs must be >= 1 and --steps >= 100")
    torch.set_num_threads(1)
    out = {"num_envs": a.num_envs, "steps": a.steps, "reset_step": reset_cost(a.num_envs, a.steps, a.seed)}
    if not a.only_reset:
        out["pipe_round_trip_us"] = round(pipe_round_trip(), 1)
        out.update(main_side(2 * a.num_envs))
    print(json.dumps(out))


if __name__ == "__main__":
    main()
