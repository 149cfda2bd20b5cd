#!/usr/bin/env python
"""Does the pushing expert push slower when its labels are taken at a lower c_v (issue 11, session 50)?

runner.kickstart.command_offsets (SLOWLABEL in scripts/kick_recipe.sh) labels the late push as if commanded
c_v + dv: an aid only where the expert's action depends on c_v there.  From the same recorded pre-push states
(``--starts``, a file of scripts/record_starts.py with x_int and the command ridden; every episode one drawn row
under its x_int and its command, the clock at T_phi 10 s, no impulses), three rides of ``--steps`` policy steps:

- ``rider``: the checkpoint's mean action; along it, the expert's mean action at the command ridden and at c_v + dv
  (``kickstart.offset_commands``, the same column move as the aid), and how far apart the three are (rms over the
  joints and the states, action units);
- ``expert``: the expert's mean action at the command;
- ``expert_dv``: the expert's mean action seeing c_v + dv (the state's own command unchanged).

Prints, for each ride, the board's mean forward speed over the last ``--tail`` steps, the episodes that fell,
and the label distances; then one JSON line.

  python scripts/probe_label_command.py --checkpoint resources/policies/papl_lean_wip \\
      --expert resources/policies/papl_calf_wip --starts resources/starts/prehop_protocol_cmd_lean_wip.npz \\
      --num_envs 64 --steps 8 --dv -0.2
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", required=True, help="the rider: run folder, model_N.pt or shipped policy folder")
    p.add_argument("--expert", required=True, help="the expert whose labels are moved (a checkpoint, as above)")
    p.add_argument("--starts", required=True, help="a .npz of scripts/record_starts.py holding x_int and command")
    p.add_argument("--num_envs", type=int, default=64, help="episodes ridden at once (one drawn start each)")
    p.add_argument("--steps", type=int, default=8, help="policy steps of each ride (8: 1.45 to 1.6 pi at T_phi 10 s)")
    p.add_argument("--tail", type=int, default=3, help="the last this many steps give the board's speed")
    p.add_argument("--dv", type=float, default=-0.2, help="the labels' c_v offset, m/s")
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args(argv)
    if a.num_envs < 1 or a.steps < 1 or not 1 <= a.tail <= a.steps:
        p.error("--num_envs and --steps must be >= 1 and --tail in [1, --steps]")
    if not math.isfinite(a.dv):
        p.error(f"--dv must be a finite number, got {a.dv}")
    if not os.path.isfile(a.starts):
        p.error(f"--starts {a.starts}: no such file")
    return a


def ride(env, act, steps: int, tail: int):
    """One ride of every environment from a fresh reset, ``act(obs)`` giving (the action, a record or None) each
    step; returns (mean board speed over the last ``tail`` steps (num_envs,), fell (num_envs,) bool, the records)."""
    import numpy as np
    import torch
    env.reset()
    obs = env.refresh_observations()
    fell = np.zeros(env.num_envs, bool)
    speeds, seen = [], []
    for _ in range(steps):
        with torch.inference_mode():
            a, record = act(obs)
        if record is not None:
            seen.append(record)
        obs, _, done, _ = env.step(a)
        fell |= done.numpy() & ~env.time_outs
        speeds.append(env.frames["board_vel_S"][:, 0].copy())
    return np.mean(speeds[-tail:], axis=0), fell, seen


def main(argv=None):
    a = parse(argv)
    import numpy as np
    import torch
    from probe_hop_noise import probe_overrides
    from papl.config import ConfigError, set_by_path
    from papl.envs.skate_env import SkateEnv, c_v_scale
    from papl.runners.kickstart import offset_commands
    from papl.runners.merge_runner import load_expert
    from papl.runners.papl_runner import CheckpointError, loaded_runner, policy_config

    torch.set_num_threads(1)
    try:
        with np.load(a.starts) as z:
            if "command" not in z.files or "x_int" not in z.files:
                sys.exit(f"error: --starts {a.starts} holds no command or no x_int (record_starts.py since session 46)")
    except (OSError, ValueError) as e:
        sys.exit(f"error: --starts {a.starts} cannot be read: {e}")
    over = probe_overrides(a.starts, a.num_envs, a.seed, restore_command=True)
    try:
        ckpt, _, cfg = policy_config(a.checkpoint, over)
        set_by_path(cfg, "env.episode_length_s", a.steps * cfg.sim.dt * cfg.sim.substeps + 1.0)   # no time-out
    except (CheckpointError, ConfigError, KeyError, ValueError) as e:
        sys.exit(f"error: {e}")
    scale = c_v_scale(cfg)
    offsets = [(0.0, 2.0, a.dv)]                                       # every phase of the ride
    out = {}
    for name in ("rider", "expert", "expert_dv"):                     # a fresh environment each: the same draws
        env = SkateEnv(cfg)
        try:
            try:
                rider = loaded_runner(env, cfg, ckpt).alg.get_policy()
                expert = load_expert(env, cfg, a.expert)
            except (CheckpointError, ValueError) as e:
                sys.exit(f"error: {e}")
            rider.eval()
            moved = lambda o: offset_commands(o, offsets, np.zeros(env.num_envs), scale)  # noqa: E731

            def act(o, name=name, rider=rider, expert=expert, moved=moved):
                if name == "rider":                                    # the rider acts; the labels along its ride
                    r = rider(o)
                    return r, (r, expert(o), expert(moved(o)))
                return (expert(o) if name == "expert" else expert(moved(o))), None

            speed, fell, seen = ride(env, act, a.steps, a.tail)
            out[name] = {"speed": round(float(speed.mean()), 4), "fell": int(fell.sum()),
                         "c_v": round(float(env.commands[:, 0].mean()), 4)}
            if seen:
                r, e, ed = (torch.stack([s[i] for s in seen]) for i in range(3))
                rms = lambda x, y: round(float(((x - y) ** 2).mean().sqrt()), 4)  # noqa: E731
                out[name] |= {"rms_expert_dv_vs_expert": rms(ed, e), "rms_rider_vs_expert": rms(r, e),
                              "rms_rider_vs_expert_dv": rms(r, ed)}
        finally:
            env.close()
    print(f"{a.checkpoint} (rider), {a.expert} (expert), dv {a.dv:+.2f} m/s: {a.num_envs} starts of {a.starts}, "
          f"{a.steps} steps, board speed over the last {a.tail}")
    for name, r in out.items():
        extra = "".join(f"  {k} {v}" for k, v in r.items() if k.startswith("rms"))
        print(f"{name:10s} speed {r['speed']:.3f} m/s (c_v {r['c_v']:.3f})  fell {r['fell']}{extra}")
    print(json.dumps({"checkpoint": a.checkpoint, "expert": a.expert, "starts": a.starts, "num_envs": a.num_envs,
                      "steps": a.steps, "tail": a.tail, "dv": a.dv, "seed": a.seed, "rides": out}))


if __name__ == "__main__":
    main()
