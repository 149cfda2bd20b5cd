"""What a policy does in the episodes it trains on: a checkpoint ridden in its own run's training
config (config.yaml beside it: the stage's phi_0, starts, episode length, curriculum-free commands
drawn from the task's full ranges), with its mean action or with its exploration noise, and what
the per-step reward looks like there (issue 11, docs/RESULTS.md session 7).

  python scripts/probe_stage.py --checkpoint logs/papl/<run>/model_N.pt               # the mean action
  python scripts/probe_stage.py --checkpoint logs/papl/<run>/model_N.pt --stochastic  # as in training
  python scripts/probe_stage.py --checkpoint resources/policies/papl_wip/model.pt --config logs/papl/<run>/config.yaml

Per mode (PUSHING, TRANSITION, CARVING), over all steps of all environments in that mode:
board_speed (m/s, forward in S), command_v, left_feet_ground (of 2), feet_on_deck (of 4),
left_foot_vx_ground (m/s: forward velocity, relative to the board, of a left foot on the ground;
-board_speed for a foot planted while the board rolls), foot_force_mean / foot_force_p90 (N, the
four feet's r11 force), foot_force_excess (N summed over the feet above rewards.contact_force_limit,
per step), reward (the per-step total before only_positive_rewards' clip) and reward_clipped (the
share of steps the clip would set to 0).  Prints one JSON object; ends counts episode ends.
"""
from __future__ import annotations

import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", required=True, help="a model_N.pt with its run's config.yaml beside it")
    p.add_argument("--num_envs", type=int, default=32)
    p.add_argument("--steps", type=int, default=250, help="policy steps (0.02 s each)")
    p.add_argument("--stochastic", action="store_true", help="act with the exploration noise, as in training")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--config", help="ride this config.yaml instead of the one beside the checkpoint (another "
                                     "stage; its networks must match the checkpoint's)")
    a = p.parse_args(argv)
    if a.num_envs < 1 or a.steps < 1:
        p.error("--num_envs and --steps must be >= 1")
    if not os.path.isfile(a.checkpoint):
        p.error(f"no checkpoint file {a.checkpoint}")
    a.config = a.config or os.path.join(os.path.dirname(a.checkpoint), "config.yaml")
    if not os.path.isfile(a.config):
        p.error(f"no config.yaml beside {a.checkpoint}: probe_stage rides a run's own training config (or --config)")
    return a


def main(argv=None):
    a = parse(argv)
    import numpy as np
    import torch
    import yaml
    from papl.config import ConfigError, set_by_path
    from papl.envs.robot import LEFT_FEET
    from papl.envs.skate_env import CARVING, PUSHING, TRANSITION, SkateEnv
    from papl.runners.papl_runner import CheckpointError, loaded_runner
    from papl.tasks import run_task_config

    torch.set_num_threads(1)
    with open(a.config) as fh:
        saved = yaml.safe_load(fh) or {}
    try:
        cfg = run_task_config(saved)[1]
        for key, value in [("env.num_envs", a.num_envs), ("env.num_workers", 0), ("env.seed", a.seed),
                           ("commands.curriculum.enabled", False),        # the task's full command ranges
                           ("rewards.only_positive_rewards", False)]:     # the raw total; the clip is counted
            set_by_path(cfg, key, value)
    except (ConfigError, KeyError, ValueError) as e:
        sys.exit(f"error: {e}")
    env = SkateEnv(cfg)
    try:
        try:
            runner = loaded_runner(env, cfg, a.checkpoint)
        except CheckpointError as e:
            sys.exit(f"error: {e}")
        actor = runner.alg.get_policy()
        torch.manual_seed(a.seed)                      # rsl-rl's distribution samples from torch's generator
        keys = ("board_speed", "command_v", "left_feet_ground", "feet_on_deck", "force", "excess", "reward")
        rows = {k: [] for k in keys + ("mode", "vx_ground")}
        obs, ends = env.get_observations(), 0
        for _ in range(a.steps):
            with torch.inference_mode():
                act = actor(obs, stochastic_output=a.stochastic)
            obs, rew, done, _ = env.step(act)
            ends += int(done.sum())
            f = env.frames
            force = np.linalg.norm(f["foot_force_W"], axis=-1)                        # (n, 4)
            excess = env.safety_events()["foot_force_excess"].sum(1)                  # r11's own definition
            ground = f["foot_on_ground"][:, LEFT_FEET]
            vx = f["foot_vel_S"][:, LEFT_FEET, 0] - f["board_vel_S"][:, None, 0]
            for k, v in (("board_speed", f["board_vel_S"][:, 0]), ("command_v", env.commands[:, 0]),
                         ("left_feet_ground", ground.sum(1)), ("feet_on_deck", f["foot_on_deck"].sum(1)),
                         ("force", force), ("excess", excess),
                         ("reward", np.asarray(rew, float)), ("mode", env.mode),
                         ("vx_ground", np.where(ground, vx, np.nan))):
                rows[k].append(np.array(v, copy=True))
    finally:
        env.close()
    R = {k: np.array(v) for k, v in rows.items()}
    mode = R["mode"]
    out = {"checkpoint": os.path.abspath(a.checkpoint), "config": os.path.abspath(a.config),
           "stochastic": a.stochastic, "num_envs": a.num_envs, "steps": a.steps, "ends": ends, "modes": {}}
    for m, name in ((PUSHING, "PUSHING"), (TRANSITION, "TRANSITION"), (CARVING, "CARVING")):
        sel = mode == m
        if not sel.any():
            continue
        vx = R["vx_ground"][sel]
        out["modes"][name] = {
            "steps": int(sel.sum()),
            **{k: round(float(R[k][sel].mean()), 4) for k in ("board_speed", "command_v", "left_feet_ground",
                                                               "feet_on_deck", "reward")},
            "left_foot_vx_ground": round(float(np.nanmean(vx)), 4) if np.isfinite(vx).any() else None,
            "foot_force_mean": round(float(R["force"][sel].mean()), 2),
            "foot_force_p90": round(float(np.percentile(R["force"][sel], 90)), 2),
            "foot_force_excess": round(float(R["excess"][sel].mean()), 3),
            "reward_clipped": round(float((R["reward"][sel] < 0).mean()), 4),
        }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
