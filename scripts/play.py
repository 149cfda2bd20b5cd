#!/usr/bin/env python
"""Load a trained PAPL policy, export it as TorchScript (and ONNX on request), and ride with it.

  python scripts/play.py --task papl                       # newest run, last checkpoint
  python scripts/play.py --task papl --load_run <dir> --checkpoint 500 --steps 500 --export_onnx

The exported policy lands in <run>/exported/policy.pt: a TorchScript module taking the actor's
observation groups concatenated in the order printed below (runner.obs_groups.actor) and
returning the 12 joint-position offsets (actions).  It is checked against the runner's own
inference policy on real observations before the ride.
"""
import argparse
import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

import yaml  # noqa: E402

from papl.config import ConfigError, apply_overrides, set_by_path  # noqa: E402
from papl.tasks import get_task_config, task_names, train_cfg  # noqa: E402


def snapshot(env, path: str) -> str:
    """A 480 x 360 picture of environment 0 from behind and to the side (PyBullet TinyRenderer)."""
    import cv2
    import numpy as np
    import pybullet as pb
    w = env.world
    target = env.state["deck_pos"][0]
    view = pb.computeViewMatrixFromYawPitchRoll(target.tolist(), 1.4, 45.0, -25.0, 0.0, 2, physicsClientId=w.client)
    proj = pb.computeProjectionMatrixFOV(50.0, 480 / 360, 0.05, 20.0, physicsClientId=w.client)
    img = pb.getCameraImage(480, 360, view, proj, renderer=pb.ER_TINY_RENDERER, physicsClientId=w.client)
    rgb = np.reshape(np.asarray(img[2], dtype=np.uint8), (360, 480, 4))[..., :3]
    cv2.imwrite(path, cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    return path


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", default="papl", help=f"one of {task_names()}")
    p.add_argument("--load_run")
    p.add_argument("--checkpoint", type=int)
    p.add_argument("--num_envs", type=int, default=4)
    p.add_argument("--steps", type=int, default=250, help="policy steps to ride (0: export only)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--device", default="cpu", help="torch device of the policy")
    p.add_argument("--log_root", default=os.path.join(ROOT, "logs"))
    p.add_argument("--export_onnx", action="store_true")
    p.add_argument("--headless", action="store_true", help="accepted for legged_gym compatibility")
    p.add_argument("--frames", help="save PNG snapshots of environment 0 here (PyBullet's CPU renderer)")
    p.add_argument("--frame_every", type=int, default=50, help="policy steps between snapshots")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    a = p.parse_args(argv)
    if a.task not in task_names():
        p.error(f"unknown task {a.task!r}; valid tasks: {task_names()}")
    import numpy as np
    import torch
    from papl.envs.skate_env import CARVING, PUSHING, SkateEnv
    from papl.runners.papl_runner import CheckpointError, PaplRunner, find_checkpoint
    from papl.utils.device import check_device
    try:
        check_device(a.device)
        path = find_checkpoint(a.log_root, a.task, a.load_run, a.checkpoint)
        saved = {}
        run_cfg = os.path.join(os.path.dirname(path), "config.yaml")
        if os.path.isfile(run_cfg):                 # ride with the config the policy was trained with
            with open(run_cfg) as fh:
                saved = yaml.safe_load(fh) or {}
            saved.pop("task", None)
            saved.pop("world_size", None)
        cfg = get_task_config(a.task, saved)
        set_by_path(cfg, "env.num_envs", a.num_envs)
        set_by_path(cfg, "env.seed", a.seed)
        set_by_path(cfg, "env.device", a.device)
        apply_overrides(cfg, a.set)
    except (CheckpointError, ConfigError, ValueError) as e:
        sys.exit(f"error: {e}")
    env = SkateEnv(cfg)
    tc = train_cfg(cfg)
    runner = PaplRunner(env, tc, log_dir=None, device=a.device)
    try:
        runner.load(path)
    except CheckpointError as e:
        sys.exit(f"error: {e}")
    export_dir = os.path.join(os.path.dirname(path), "exported")
    runner.export_policy_to_jit(export_dir, "policy.pt")
    if a.export_onnx:
        runner.export_policy_to_onnx(export_dir, "policy.onnx")
    policy = runner.get_inference_policy()
    jit = torch.jit.load(os.path.join(export_dir, "policy.pt"))
    groups = tc["obs_groups"]["actor"]
    obs = env.get_observations()
    with torch.inference_mode():
        diff = (jit(torch.cat([obs[g] for g in groups], -1)) - policy(obs)).abs().max().item()
    if diff > 1e-5:
        sys.exit(f"error: exported policy differs from the checkpoint's by {diff}")
    ep_len, lengths, rets, ret = np.zeros(env.num_envs), [], [], np.zeros(env.num_envs)
    stats = {k: [] for k in ("feet_on_deck", "feet_on_ground", "trunk_or_thigh_contact", "body_height_above_deck",
                             "board_speed", "board_yaw_rate", "command_v", "command_w", "carving", "pushing")}
    frames = []
    if a.frames:
        os.makedirs(a.frames, exist_ok=True)
    with torch.inference_mode():
        for t in range(a.steps):
            obs, rew, done, _ = env.step(jit(torch.cat([obs[g] for g in groups], -1)))
            ep_len += 1; ret += rew.numpy()
            d = done.numpy()
            lengths += list(ep_len[d]); rets += list(ret[d]); ep_len[d] = 0; ret[d] = 0
            f, w = env.frames, env.world
            stats["feet_on_deck"].append(f["foot_on_deck"].sum(1).mean())
            stats["feet_on_ground"].append(f["foot_on_ground"].sum(1).mean())
            stats["trunk_or_thigh_contact"].append((w.body_collision | w.thigh_collision.any(1)).mean())
            stats["body_height_above_deck"].append((env.state["body_pos"][:, 2] - env.state["deck_pos"][:, 2]).mean())
            stats["board_speed"].append(f["board_vel_S"][:, 0].mean())
            stats["board_yaw_rate"].append(f["deck_angvel_S"][:, 2].mean())
            stats["command_v"].append(env.commands[:, 0].mean()); stats["command_w"].append(env.commands[:, 1].mean())
            stats["carving"].append((env.mode == CARVING).mean())
            stats["pushing"].append((env.mode == PUSHING).mean())
            if a.frames and t % a.frame_every == 0:
                frames.append(snapshot(env, os.path.join(a.frames, f"frame_{t:04d}.png")))
    print(json.dumps({"checkpoint": path, "exported": os.path.join(export_dir, "policy.pt"),
                      "input_groups": groups, "input_dim": int(sum(obs[g].shape[1] for g in groups)),
                      "export_max_abs_diff": diff, "steps": a.steps, "episodes_ended": len(lengths),
                      "mean_episode_length_s": float(np.mean(lengths)) * env.dt if lengths else None,
                      "mean_return_ended": float(np.mean(rets)) if rets else None,
                      "blowups": env.blowups_total,
                      "means": {k: round(float(np.mean(v)), 3) for k, v in stats.items()}, "frames": frames}))
    env.close()


if __name__ == "__main__":
    main()
