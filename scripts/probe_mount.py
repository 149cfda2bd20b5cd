"""Can a Go1 step from the PUSHING pose onto the deck here?  A scripted mount (no learning,
papl/envs/scripted.py: ScriptedMounter): from the PUSHING pose (the board at rest, or rolling at
--board_speed), the clock running from phi_0 (default 1.7 pi, T_phi 10 s) through the mount window
[1.8 pi, 0.2 pi] into CARVING, the joints following the transition aid's references (left feet lifted
over the deck's edge, FL then RL); no impulses.  Issue 11, docs/RESULTS.md sessions 9 and 10.

  python scripts/probe_mount.py                                  # the trunk over the deck (session 8's pose)
  python scripts/probe_mount.py --lift 0.12                      # a higher step
  python scripts/probe_mount.py --board_speed 0.5                # the board rolling, as after a push
  python scripts/probe_mount.py --bushing_scale 5                # a deck 5x as stiff to tip (the kinematics alone)
  python scripts/probe_mount.py --body_y 0.06 --right_in 0 --left_out 0.03   # Table III's trunk at 0.06 m
  python scripts/probe_mount.py --checkpoint resources/policies/papl_wip      # a policy mounts (its mean action)
  python scripts/probe_mount.py --checkpoint <ckpt> --progress 0.5 --board_speed 0.6 --steps 150   # from mid-mount
  python scripts/probe_mount.py --checkpoint <ckpt> --snapshots resources/starts/push_end_16150.npz --steps 150

With --checkpoint a trained policy acts instead of the script, in its own training config (config.yaml
beside it) set to the probe's start; --lift and --press are then unused.  With --progress the start is
the transition references at that progress u of the mount window (env.transition_start: u = 0.5 has FL
on the deck and RL on the ground, about to step), not the PUSHING pose.  With --snapshots the start is
a state recorded where another policy left the robot (env.snapshot_start, scripts/record_starts.py; its
phase and board speed as recorded; --phase0 and --board_speed unused).

Prints one JSON line: ends (episodes that ended before the last step; an ended one restarts) and their
causes, where in phi each environment first ended (phi / pi: the mount steps FL on [1.8, 2.0), RL on
[0, 0.2)), and over the environments that never ended: the feet on the deck (of 4), each foot's share
of the last 0.5 s on the deck (FR, FL, RR, RL), the left feet on the ground (of 2) in the last 0.5 s,
the largest trunk roll, and the board's travel.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--num_envs", type=int, default=8)
    p.add_argument("--steps", type=int, default=200, help="policy steps (0.02 s each); 200 from 1.7 pi end at 0.5 pi")
    p.add_argument("--phase0", type=float, default=5.341, help="rad, phi at the start (PUSHING: 3.770-5.655)")
    p.add_argument("--lift", type=float, help="m, a stepping left foot's lift (default rewards.transition_refs.lift)")
    p.add_argument("--body_y", type=float, default=0.0, help="m, the PUSHING trunk left of the board centre")
    p.add_argument("--right_in", type=float, default=0.06, help="m, right feet inside their thigh offset")
    p.add_argument("--left_out", type=float, default=0.09, help="m, left feet outside their thigh offset")
    p.add_argument("--board_speed", type=float, default=0.0, help="m/s, the board rolling at the start (after a push)")
    p.add_argument("--phase_period", type=float, default=10.0, help="s, T_phi (the protocol's 10 s)")
    p.add_argument("--press", type=float, default=0.01, help="m, a standing foot's target below its support")
    p.add_argument("--bushing_scale", type=float, default=1.0, help="the bushing K_P times this (domain_rand.bushing_kp_scale)")
    p.add_argument("--domain", default="nominal", choices=["nominal", "train", "test"])
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--checkpoint", help="a policy acts (run folder, model_N.pt or shipped folder) instead of the script")
    p.add_argument("--command", default="0.5,0.0", help="c_v,c_omega held for the policy (default 0.5,0)")
    p.add_argument("--progress", type=float, help="start mid-mount instead, on the transition references at this "
                                                  "progress u in [0, 1] of the mount window (env.transition_start; "
                                                  "0.5: FL on the deck, RL about to step); --phase0 is then unused")
    p.add_argument("--snapshots", help="start in states recorded by scripts/record_starts.py instead (a .npz; "
                                       "env.snapshot_start); needs --checkpoint")
    p.add_argument("--blend", type=float, default=1.0, help="with --snapshots: alpha of env.snapshot_start.blend "
                                                            "(0: the references at the recorded phase, 1: as recorded)")
    p.add_argument("--without", default="", metavar="KEY[,KEY...]",
                   help="with --snapshots: start without these parts of the recorded dynamic state (of qd, "
                        "last_action, board_q, board_qd; snapshots.DYNAMIC_SHAPES): at 0 instead, as before session 12")
    a = p.parse_args(argv)
    if a.num_envs < 1 or a.steps < 25:
        p.error("--num_envs must be >= 1 and --steps >= 25")
    try:
        a.c_v, a.c_w = (float(x) for x in a.command.split(","))
    except ValueError:
        p.error(f"--command must be c_v,c_omega (two numbers), got {a.command!r}")
    if a.snapshots is not None:
        if a.checkpoint is None or a.progress is not None:
            p.error("--snapshots needs --checkpoint and excludes --progress")
        if not 0.0 <= a.blend <= 1.0:
            p.error(f"--blend {a.blend} is not in [0, 1]")
        a.phase0 = 5.655                                               # unused: the states carry their phase
    elif a.without:
        p.error("--without needs --snapshots")
    elif a.progress is not None:
        if not 0.0 <= a.progress <= 1.0:
            p.error(f"--progress {a.progress} is not in [0, 1]")
        a.phase0 = round(math.fmod(1.8 * math.pi + 0.4 * math.pi * a.progress, 2 * math.pi), 6)
    elif not 1.2 * math.pi <= a.phase0 < 1.8 * math.pi:
        p.error(f"--phase0 {a.phase0} is not in PUSHING [1.2 pi, 1.8 pi): the probe starts in the PUSHING pose")
    import numpy as np
    from papl.envs.robot import LEFT_FEET
    from papl.envs.scripted import ScriptedMounter, held_clock_env
    pose = {"body_y": a.body_y, "right_foot_in": a.right_in, "left_foot_out": a.left_out}
    if a.board_speed < 0:
        p.error("--board_speed must be >= 0")
    speed = [a.board_speed, a.board_speed]
    if a.snapshots is not None:                                        # recorded states
        starts = {"pushing_start": {"enabled": False}, "transition_start": {"enabled": False},
                  "snapshot_start": {"enabled": True, "file": a.snapshots, "probability": 1.0,
                                     "blend": [a.blend, a.blend],
                                     "without": [k.strip() for k in a.without.split(",") if k.strip()]}}
    elif a.progress is None:                                           # the PUSHING pose
        starts = {"pushing_start": {"enabled": True, "probability": 1.0, "phase": [3.77, 5.655], "board_speed": speed},
                  "transition_start": {"enabled": False}, "snapshot_start": {"enabled": False}}
    else:                                                              # mid-mount, on the transition references
        starts = {"pushing_start": {"enabled": False},
                  "transition_start": {"enabled": True, "probability": 1.0, "windows": ["mount"],
                                       "progress": [a.progress, a.progress], "board_speed": speed},
                  "snapshot_start": {"enabled": False}}
    start = {"env": starts, "domain_rand": {"bushing_kp_scale": a.bushing_scale}, "rewards": {"pushing": pose}}
    try:
        if a.checkpoint:
            env, act = policy_env(a, start)
        else:
            env = held_clock_env(a.phase0, a.num_envs, a.seed, a.domain, period=a.phase_period, **start)
            ctl = ScriptedMounter(env, a.lift, a.press)
            ctl.act()                                                  # a reach beyond the joint limits: usage error
            act = ctl.act
        env.set_phase_rate(np.arange(a.num_envs), 1.0)                # held_clock_env holds it: run it
    except ValueError as e:
        p.error(str(e))
    alive, ends = np.ones(a.num_envs, bool), 0
    deck, ground, roll = [], [], []
    start_x = env.state["board_pos"][:, 0].copy()
    causes = {}
    first_end = np.full(a.num_envs, np.nan)                            # phi / pi at each env's first end
    for _ in range(a.steps):
        phase = env.phase.copy()
        _, _, done, _ = env.step(act())
        first_end = np.where(done.numpy() & np.isnan(first_end), phase / np.pi, first_end)
        alive &= ~done.numpy()
        ends += int(done.sum())
        for cause, hit in env.term_causes.items():                    # why they ended (skate_env's causes)
            causes[cause] = causes.get(cause, 0) + int((hit & done.numpy()).sum())
        f = env.frames
        deck.append(f["foot_on_deck"].copy())
        ground.append((f["foot_contact"] & ~f["foot_on_deck"])[:, LEFT_FEET].sum(1))
        roll.append(np.abs(f["body_rpy_W"][:, 0]))
    travel = env.state["board_pos"][:, 0] - start_x
    env.close()
    last = slice(a.steps - 25, a.steps)
    deck = np.array(deck, float)                                       # (steps, N, 4)
    lift = None if a.checkpoint else ctl.lift
    out = {"checkpoint": a.checkpoint, "progress": a.progress, "snapshots": a.snapshots, "without": a.without or None, "blend": a.blend if a.snapshots else None, "phase0": a.phase0, "phase_period": a.phase_period, "steps": a.steps, "board_speed": a.board_speed, "lift": lift, "press": a.press, "bushing_scale": a.bushing_scale, "domain": a.domain} | pose | {
        "ends": ends, "end_causes": {k: v for k, v in causes.items() if v}, "survivors": int(alive.sum()), "first_end_phase_over_pi": [None if np.isnan(v) else round(float(v), 3) for v in first_end],
        "feet_on_deck_end": float(deck[last][:, alive].sum(-1).mean()) if alive.any() else None,
        "foot_on_deck_end": [round(float(v), 3) for v in deck[last][:, alive].mean((0, 1))] if alive.any() else None,
        "left_feet_ground_end": float(np.mean(np.array(ground)[last][:, alive])) if alive.any() else None,
        "max_abs_roll": float(np.array(roll)[:, alive].max()) if alive.any() else None,
        "board_travel": [round(float(v), 3) for v in travel[alive]]}
    print(json.dumps(out))


def policy_env(a, start: dict):
    """The checkpoint's own training config set to the probe's start (the clock at --phase0, PUSHING's
    pose, no impulses, no curriculum, the command held), and its mean action."""
    import torch
    from papl.config import ConfigError, set_by_path
    from papl.envs.skate_env import SkateEnv
    from papl.runners.papl_runner import CheckpointError, loaded_runner, policy_config
    try:
        over = {"env.seed": a.seed, "env.num_envs": a.num_envs, "env.num_workers": 0, "env.phase_rate": 1.0,
                "env.init_phase": [a.phase0, a.phase0], "env.board_start_speed": [0.0, 0.0],
                "domain_rand.mode": a.domain, "domain_rand.push_interval_s": 1e9,
                "domain_rand.bushing_curriculum.enabled": False,
                "domain_rand.test_curriculum.enabled": False, "domain_rand.test_share": 0.0,
                "commands.curriculum.enabled": False,
                "commands.lin_vel_x": [a.c_v, a.c_v], "commands.ang_vel_yaw": [a.c_w, a.c_w]}
        over |= {f"env.{sec}.{k}": v for sec, keys in start["env"].items() for k, v in keys.items()}
        over |= {f"domain_rand.{k}": v for k, v in start["domain_rand"].items()}
        over["phase.period_range"] = [a.phase_period, a.phase_period]
        over |= {f"rewards.pushing.{k}": v for k, v in start["rewards"]["pushing"].items()}
        ckpt, _, cfg = policy_config(a.checkpoint, over)
        set_by_path(cfg, "env.episode_length_s",                  # no time-out (a stage's episodes are short)
                    a.steps * cfg.sim.dt * cfg.sim.substeps + 1.0)
    except (CheckpointError, ConfigError, KeyError, ValueError) as e:
        raise ValueError(f"--checkpoint {a.checkpoint}: {e}") from None
    env = SkateEnv(cfg)
    try:
        runner = loaded_runner(env, cfg, ckpt)
    except CheckpointError as e:
        env.close()
        raise ValueError(str(e)) from None
    actor = runner.alg.get_policy()
    torch.manual_seed(a.seed)

    def act():
        with torch.inference_mode():
            return actor(env.get_observations())
    return env, act


if __name__ == "__main__":
    main()
