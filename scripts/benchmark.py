#!/usr/bin/env python
"""Speed of the environment: prints one JSON object.

env_steps_per_s           full SkateEnv.step (joint PD, Sec. III dynamics model, contacts,
                          observations, rewards, resets) with random actions, in env steps/s
physics_only_steps_per_s  the same scene (same bodies, same number of environments) stepping
                          with stepSimulation alone, divided by the substeps per action
ratio                     env_steps_per_s / physics_only_steps_per_s
Each rate is the median over --repeats timed blocks; the two are measured alternately in the
same run.  Use `taskset -c 0` to pin to one core.

--num_workers K: the same full step with the environments split across K simulator worker
processes (papl/envs/workers.py); --scaling runs K = 0, 1, 2 in one invocation, their timed
blocks alternating, and reports the scaling efficiency rate(2) / (2 * rate(1)) (median over the
rounds of the ratio within each round) and where a step with workers spends its time.
"""
import argparse
import json
import os
import platform
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import numpy as np  # noqa: E402
import pybullet as pb  # noqa: E402
import torch  # noqa: E402

from papl.envs.skate_env import SkateEnv  # noqa: E402
from papl.tasks import get_task_config  # noqa: E402


def profile_split(env, steps):
    """Where the time of the full step goes (one extra block, by wrapping the parts)."""
    w = env.world
    parts = {"physics (stepSimulation)": 0.0, "joint/board reads": 0.0, "contacts": 0.0}
    orig_step, orig_fast, orig_contacts = pb.stepSimulation, w._read_fast, w._read_contacts

    def timed(name, fn):
        def inner(*a, **k):
            t = time.perf_counter()
            r = fn(*a, **k)
            parts[name] += time.perf_counter() - t
            return r
        return inner
    import papl.envs.world as world_mod
    world_mod.pb.stepSimulation = timed("physics (stepSimulation)", orig_step)
    w._read_fast = timed("joint/board reads", orig_fast)
    w._read_contacts = timed("contacts", orig_contacts)
    try:
        t0 = time.perf_counter()
        for _ in range(steps):
            env.step(torch.empty(env.num_envs, 12).uniform_(-0.5, 0.5))
        total = time.perf_counter() - t0
    finally:
        world_mod.pb.stepSimulation = orig_step
        w._read_fast, w._read_contacts = orig_fast, orig_contacts
    rest = total - sum(parts.values())
    out = {k: v / total for k, v in parts.items()}
    out["dynamics model, PD, torques, obs, rewards, resets"] = rest / total
    return out


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", default="papl")
    p.add_argument("--num_envs", type=int, default=None,
                   help="environments (default 16; with --scaling 64, i.e. 32 per worker at K = 2: "
                        "docs/scaling.md shows why the per-worker count matters)")
    p.add_argument("--steps", type=int, default=200, help="env steps per timed block")
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--num_workers", type=int, default=0)
    p.add_argument("--scaling", action="store_true", help="measure K = 0, 1, 2 workers (or --ks)")
    p.add_argument("--masks", action="store_true",
                   help="belly-camera deck masks: fast path against PyBullet's renderer (rates and mean IoU)")
    p.add_argument("--poses", type=int, default=100, help="with --masks: random robot-board poses for the IoU")
    p.add_argument("--ks", default="0,1,2", help="with --scaling: the worker counts to compare, e.g. 0,1,2,4")
    a = p.parse_args(argv)
    if a.masks:
        from papl.sensors.belly_camera import fast_rate, mask_agreement
        agree = mask_agreement(a.poses, a.seed)
        n = a.num_envs or 32
        rate = float(np.median([fast_rate(n, repeats=20, seed=a.seed + r) for r in range(a.repeats)]))
        ref_rate = 1.0 / agree["ref_s_per_mask"]
        print(json.dumps({"masks_per_s_fast": round(rate, 1), "masks_per_s_reference": round(ref_rate, 1),
                          "fast_over_reference": round(rate / ref_rate, 1), "mean_iou": round(float(np.mean(agree["ious"])), 4),
                          "min_iou": round(float(np.min(agree["ious"])), 4), "poses": a.poses,
                          "poses_deck_out_of_view": agree["poses_deck_out_of_view"], "fast_batch_envs": n,
                          "repeats": a.repeats}))
        return
    if a.num_envs is None:
        a.num_envs = 64 if a.scaling else 16
    if a.num_envs < 1 or a.steps < 1 or a.repeats < 1:
        p.error("--num_envs, --steps and --repeats must be positive")
    torch.set_num_threads(1)
    if a.scaling or a.num_workers > 0:
        return worker_benchmark(a)
    cfg = get_task_config(a.task, {"env": {"seed": a.seed}})
    env = SkateEnv(cfg, num_envs=a.num_envs)
    sub = env.substeps
    g = torch.Generator().manual_seed(a.seed)
    for _ in range(20):                                   # warm up
        env.step(torch.empty(a.num_envs, 12).uniform_(-0.5, 0.5, generator=g))
    full, phys = [], []
    for _ in range(a.repeats):
        t = time.perf_counter()
        for _ in range(a.steps):
            env.step(torch.empty(a.num_envs, 12).uniform_(-0.5, 0.5, generator=g))
        full.append(a.num_envs * a.steps / (time.perf_counter() - t))
        # physics only: the same world, the same bodies where the full step left them
        c = env.world.client
        t = time.perf_counter()
        for _ in range(a.steps * sub):
            pb.stepSimulation(physicsClientId=c)
        phys.append(a.num_envs * a.steps / (time.perf_counter() - t))
        env.reset()
    split = profile_split(env, a.steps)
    med_full, med_phys = float(np.median(full)), float(np.median(phys))
    print(json.dumps({
        "task": a.task, "num_envs": a.num_envs, "steps": a.steps, "repeats": a.repeats, "substeps": sub,
        "env_steps_per_s": round(med_full, 1), "physics_only_steps_per_s": round(med_phys, 1),
        "ratio": round(med_full / med_phys, 3), "time_split": {k: round(v, 3) for k, v in split.items()},
        "blowups": env.blowups_total, "machine": f"{platform.processor() or platform.machine()}, "
                                                 f"{os.cpu_count()} cores, python {platform.python_version()}",
    }))
    env.close()


def worker_benchmark(a):
    """Every K's environments built once and kept alive; the timed blocks of the K's alternate
    (round r times K = 0, 1, 2 in turn), so machine noise falls on all of them alike.  The
    efficiency is the median over rounds of rate(2) / (2 rate(1)) within each round."""
    from papl.envs.workers import make_env
    try:
        ks = sorted({int(k) for k in a.ks.split(",")}) if a.scaling else [a.num_workers]
    except ValueError:
        sys.exit(f"error: --ks must be a comma-separated list of worker counts, got {a.ks!r}")
    if min(ks) < 0:
        sys.exit("error: worker counts must be >= 0")
    cfg = get_task_config(a.task, {"env": {"seed": a.seed, "num_envs": a.num_envs}})
    envs = {}
    try:
        for k in ks:
            envs[k] = make_env(cfg, k)
        gens = {k: torch.Generator().manual_seed(a.seed) for k in ks}
        act = lambda k: torch.empty(a.num_envs, 12).uniform_(-0.5, 0.5, generator=gens[k])
        for k in ks:
            for _ in range(20):                                   # warm up
                envs[k].step(act(k))
        rates = {k: [] for k in ks}
        worker_s = {k: [] for k in ks if k > 0}
        wall_s = {k: [] for k in ks if k > 0}
        for _ in range(a.repeats):
            for k in ks:
                t = time.perf_counter()
                for _ in range(a.steps):
                    ts = time.perf_counter()
                    envs[k].step(act(k))
                    if k > 0:
                        wall_s[k].append(time.perf_counter() - ts)
                        worker_s[k].append(envs[k].worker_step_s.copy())
                rates[k].append(a.num_envs * a.steps / (time.perf_counter() - t))
    finally:
        for e in envs.values():
            e.close()
    out = {"task": a.task, "num_envs": a.num_envs, "steps": a.steps, "repeats": a.repeats,
           "env_steps_per_s": {str(k): round(float(np.median(v)), 1) for k, v in rates.items()},
           "machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores"}
    if 1 in rates and 2 in rates:
        per_round = [r2 / (2 * r1) for r1, r2 in zip(rates[1], rates[2])]
        out["scaling_efficiency_1_to_2"] = round(float(np.median(per_round)), 3)
        out["scaling_efficiency_per_round"] = [round(float(e), 3) for e in per_round]
    # where a step with workers goes: the slowest worker's own step, the spread between the
    # workers (the step waits for the slowest), and the main process's share (pipes, copies)
    out["worker_step"] = {}
    for k in worker_s:
        ws, wall = np.array(worker_s[k]), np.array(wall_s[k])
        out["worker_step"][str(k)] = {
            "wall_ms": round(1e3 * float(np.median(wall)), 3),
            "slowest_worker_ms": round(1e3 * float(np.median(ws.max(1))), 3),
            "mean_worker_ms": round(1e3 * float(np.median(ws.mean(1))), 3),
            "main_process_ms": round(1e3 * float(np.median(wall - ws.max(1))), 3)}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
