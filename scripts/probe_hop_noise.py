#!/usr/bin/env python
"""Is the hop's outcome set by the state it starts from, or by the policy's noise (issue 11, session 46)?

The rider's falls at the hop (1.6-2.0 pi) gather where the trunk's CoM is shifted left (c_y > 0.05 m), and PPO has
not lowered them in sessions 36, 45 and 46 from snapshot starts there.  If the outcome from a pre-hop state hangs
on the action noise, some of the noisy rides of a state that falls with the mean action stay up: there is something
for the policy to learn from its own rollouts (PPO's advantages; self-imitation would keep the rides that stay up).
If every copy of a state falls, or none does, the outcome was set before the state (or by the draw x_int), and
more rollouts from it teach nothing.

Every state of ``--starts`` (a file of scripts/record_starts.py with x_int; the first ``--states`` rows) is started
``--copies`` times at once (``SkateEnv.select_snapshots``), each copy under the x_int the state was recorded in
(env.snapshot_start.restore_x_int), the clock running at T_phi 10 s (the protocol's) from the recorded phase, no
impulses, the command the state was ridden under (env.snapshot_start.restore_command; a file written before session
46 holds none: then row i takes the protocol's command i mod 6), held.  Copy 0 acts with the policy's
mean action, the others sample its distribution (the std of the checkpoint's run, clamped by its std_range, as in
training): the copies of a state differ by the sampled noise alone (the simulation is otherwise the same ride in
every copy, to ~1e-6 rad after 60 steps; tests/test_snapshots.py).  A copy's ride ends at its first episode end
(a fall) or after ``--steps``.

Prints one row per c_y bin (``--edges``; states outside them are left out): the states, the share falling with the mean action, the share of noisy
rides falling, and how the states split: every noisy copy falls / some / none; then one JSON line with every
state's outcomes.

  python scripts/probe_hop_noise.py --checkpoint resources/policies/papl_lean_wip \\
      --starts resources/starts/prehop_protocol_xint_lean_wip.npz --states 96 --copies 8
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

def parse(argv=None):
    from papl.utils.cli import numbers
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", required=True, help="run folder, model_N.pt or shipped policy folder")
    p.add_argument("--starts", required=True, help="a .npz of scripts/record_starts.py holding x_int")
    p.add_argument("--states", type=int, default=96, help="the file's first this many states")
    p.add_argument("--copies", type=int, default=8, help="rides of each state at once: the mean action's and the "
                                                         "rest sampled (>= 2)")
    p.add_argument("--steps", type=int, default=190, help="policy steps a ride lasts at most (190: from 1.45 pi to "
                                                          "the mount window's end, 2.2 pi, at T_phi 10 s)")
    p.add_argument("--edges", default="-0.1,-0.05,0,0.05,0.1",
                   help="the c_y bins' edges, m, comma-separated, increasing (x_int's com_shift[1])")
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args(argv)
    if a.states < 1 or a.copies < 2 or a.steps < 1:
        p.error("--states and --steps must be >= 1 and --copies >= 2")
    try:
        a.edges = numbers(a.edges, "--edges")
    except ValueError as e:
        p.error(str(e))
    if len(a.edges) < 2 or any(b <= c for c, b in zip(a.edges, a.edges[1:])):
        p.error(f"--edges must be two or more increasing numbers, got {a.edges}")
    if not os.path.isfile(a.starts):
        p.error(f"--starts {a.starts}: no such file")
    return a


def probe_overrides(starts: str, copies: int, seed: int, restore_command: bool = False) -> dict:
    """The probe's config over a checkpoint's own (dotted keys): ``copies`` environments in-process, every start a
    recorded state of ``starts`` under its x_int, T_phi 10 s, no impulses, no curricula, no command resampling."""
    return {"env.seed": seed, "env.num_envs": copies, "env.num_workers": 0, "env.phase_rate": 1.0,
            "phase.period_range": [10.0, 10.0], "domain_rand.push_interval_s": 1e9,
            "domain_rand.bushing_curriculum.enabled": False, "domain_rand.test_curriculum.enabled": False,
            "domain_rand.failure_replay.enabled": False, "commands.curriculum.enabled": False,
            "commands.resampling_time_s": 1e9,
            "env.pushing_start.enabled": False, "env.transition_start.enabled": False,
            "env.snapshot_start.enabled": True, "env.snapshot_start.file": starts,
            "env.snapshot_start.probability": 1.0, "env.snapshot_start.blend": [1.0, 1.0],
            "env.snapshot_start.without": [], "env.snapshot_start.restore_x_int": True,
            "env.snapshot_start.restore_command": restore_command}


def state_outcomes(env, act_mean, act_noisy, row: int, command, steps: int):
    """Every copy of ``row`` started at once, under ``command`` (None: the one the start restored); returns (fell
    (copies,) bool, phase / pi at each fall, nan if none)."""
    import numpy as np
    import torch
    n = env.num_envs
    env.select_snapshots([row])
    env.reset()
    if command is not None:
        env.commands[:] = command
    obs = env.refresh_observations()                                  # the state and the command just set
    fell = np.zeros(n, bool)
    at = np.full(n, np.nan)
    for _ in range(steps):
        with torch.inference_mode():
            a = act_noisy(obs)
            a[0] = act_mean(obs)[0]                                   # copy 0: the mean action
        phase = env.phase.copy()
        obs, _, done, _ = env.step(a)
        end = done.numpy() & ~env.time_outs & ~fell
        at[end] = phase[end] / math.pi
        fell |= end
        if fell.all():
            break
    return fell, at


def main(argv=None):
    a = parse(argv)
    import numpy as np
    import torch
    from papl.config import ConfigError, set_by_path
    from papl.envs.domain_rand import X_INT_NAMES
    from papl.envs.skate_env import SkateEnv
    from papl.eval.report import ISSUE_COMMANDS
    from papl.eval.tracking import parse_commands
    from papl.runners.papl_runner import CheckpointError, loaded_runner, policy_config

    torch.set_num_threads(1)
    try:
        with np.load(a.starts) as z:
            recorded = "command" in z.files                            # written since session 46
    except Exception as e:  # not an npz, truncated
        sys.exit(f"error: --starts {a.starts} cannot be read: {e}")
    over = probe_overrides(a.starts, a.copies, a.seed, restore_command=recorded)
    try:
        ckpt, _, cfg = policy_config(a.checkpoint, over)
        set_by_path(cfg, "env.episode_length_s", a.steps * cfg.sim.dt * cfg.sim.substeps + 1.0)   # no time-out
        env = SkateEnv(cfg)
    except (CheckpointError, ConfigError, KeyError, ValueError) as e:
        sys.exit(f"error: {e}")
    try:
        try:
            runner = loaded_runner(env, cfg, ckpt)
        except CheckpointError as e:
            sys.exit(f"error: {e}")
        actor = runner.alg.get_policy()
        torch.manual_seed(a.seed)                                      # the noisy copies' samples
        m = len(env.file_snapshots["phase"])
        if a.states > m:
            sys.exit(f"error: --states {a.states}: {a.starts} holds {m} states")
        c_y = env.file_snapshots["x_int"][: a.states, X_INT_NAMES.index("com_shift[1]")]   # raw, m
        six = parse_commands(ISSUE_COMMANDS)                           # where the file holds no command
        mean_fell, noisy_fell, fall_phase = [], [], []
        for i in range(a.states):
            fell, at = state_outcomes(env, lambda o: actor(o), lambda o: actor(o, stochastic_output=True),
                                      i, None if recorded else six[i % len(six)], a.steps)
            mean_fell.append(bool(fell[0])); noisy_fell.append(int(fell[1:].sum()))
            fall_phase.append([None if np.isnan(v) else round(float(v), 3) for v in at])
    finally:
        env.close()
    mean_fell, noisy_fell = np.array(mean_fell), np.array(noisy_fell)
    k = a.copies - 1
    print(f"{a.checkpoint}: {a.states} states of {a.starts}, {a.copies} rides each (the mean action's and {k} sampled), "
          f"{a.steps} steps")
    print("         c_y   states  mean falls  noisy falls  states: all noisy fall / some / none   mean falls, some noisy stay")
    bins = []
    for lo, hi in zip(a.edges, a.edges[1:]):
        sel = (c_y >= lo) & ((c_y < hi) | ((hi == a.edges[-1]) & (c_y <= hi)))
        s = int(sel.sum())
        nf = noisy_fell[sel]
        b = {"low": lo, "high": hi, "states": s,
             "mean_fall_rate": round(float(mean_fell[sel].mean()), 3) if s else None,
             "noisy_fall_rate": round(float(nf.sum() / (s * k)), 3) if s else None,
             "all_fall": int((nf == k).sum()), "some_fall": int(((nf > 0) & (nf < k)).sum()), "none_fall": int((nf == 0).sum()),
             "mean_falls_some_noisy_up": int((mean_fell[sel] & (nf < k)).sum())}
        bins.append(b)
        if s:
            print(f"[{lo:+.3f}, {hi:+.3f})  {s:6d}  {b['mean_fall_rate']:10.3f}  {b['noisy_fall_rate']:11.3f}  "
                  f"{b['all_fall']:14d} / {b['some_fall']:4d} / {b['none_fall']:4d}   {b['mean_falls_some_noisy_up']:16d}")
    print(json.dumps({"checkpoint": a.checkpoint, "starts": a.starts, "states": a.states, "copies": a.copies,
                      "steps": a.steps, "seed": a.seed, "bins": bins, "c_y": [round(float(v), 4) for v in c_y],
                      "mean_fell": mean_fell.tolist(), "noisy_fell": noisy_fell.tolist(), "fall_phase_over_pi": fall_phase}))


if __name__ == "__main__":
    main()
