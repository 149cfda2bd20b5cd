#!/usr/bin/env python
"""Record where a policy leaves the robot at a phase of the clock: start states for the next skill's
training (``env.snapshot_start``, papl/envs/snapshots.py; issue 11).

The policy rides its own training config (its config.yaml) with --set applied; every time an
environment's clock crosses --at (rad) in an episode that has not ended, its state is recorded: the
trunk relative to the board (position, roll-pitch-yaw, velocity in S), the joints, the board's speed,
the phase, and the dynamic state (the joint velocities, a_{t-1}, the deck's roll and the axles' yaw with
their rates; snapshots.DYNAMIC_SHAPES) and the domain parameters x_int the episode runs under
and the command it rides (snapshots.CONDITION_SHAPES; env.snapshot_start.restore_x_int and restore_command
start from them).  Stops at --count states or --max_steps policy steps.  The last line of stdout is a JSON
summary (the states' board speed, feet on the deck and on the ground at the crossing).

  python scripts/record_starts.py --checkpoint resources/policies/papl_wip --at 5.655 --count 256 \\
      --out resources/starts/push_end.npz --set 'env.init_phase=[4.0, 5.4]' --set env.pushing_start.probability=1.0

--protocol rides the evaluation protocol's conditions instead (papl/eval/tracking.py: Table I's test
ranges, T_phi = 10 s, the clock from phi_0 = pi with the board at rest, a body perturbation every 4 s,
the commands curriculum off so commands are drawn from the task's whole ranges); --set still applies
after it, e.g. ``--set env.episode_length_s=4.5`` to record only each episode's first hand-off:

  python scripts/record_starts.py --checkpoint resources/policies/papl_wip --protocol --at 5.655 \\
      --count 384 --num_envs 64 --out resources/starts/push_end_protocol.npz --set env.episode_length_s=4.5

--max_feet_on_deck N keeps only the crossings with at most N feet on the deck (session 24: ``2`` records the riders
a failed mount left standing beside the board, the left feet on the ground, to start a recovery from there).
"""
import argparse
import json
import math
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from papl.config import ConfigError, apply_overrides, set_by_path  # noqa: E402


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", required=True, help="run folder, model_N.pt, or shipped policy folder")
    p.add_argument("--at", type=float, required=True, help="record when the clock crosses this phase (rad)")
    p.add_argument("--count", type=int, default=256, help="states to record")
    p.add_argument("--out", required=True, help="the .npz to write")
    p.add_argument("--num_envs", type=int, default=16)
    p.add_argument("--max_steps", type=int, default=20000, help="policy steps at most")
    p.add_argument("--seed", type=int, default=7)
    p.add_argument("--max_feet_on_deck", type=int, default=4,
                   help="record only the crossings with at most this many feet on the deck (4: every crossing)")
    p.add_argument("--protocol", action="store_true",
                   help="ride the evaluation protocol's conditions (test domain, T_phi 10 s, phi_0 = pi, impulses)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override")
    a = p.parse_args(argv)
    if a.count < 1 or a.num_envs < 1 or a.max_steps < 1:
        p.error("--count, --num_envs and --max_steps must be >= 1")
    if not 0 <= a.max_feet_on_deck <= 4:
        p.error(f"--max_feet_on_deck must be 0-4, got {a.max_feet_on_deck}")
    a.at = a.at % (2 * math.pi)
    return a


def main(argv=None):
    a = parse(argv)
    import numpy as np
    import torch
    from papl.envs.robot import LEFT_FEET
    from papl.envs.skate_env import SkateEnv
    from papl.envs.snapshots import OPTIONAL_SHAPES, SNAPSHOT_SHAPES, save_snapshots
    from papl.runners.papl_runner import CheckpointError, loaded_runner, policy_config, resolve_policy
    torch.set_num_threads(1)
    try:
        if a.protocol:                 # the evaluation's config (in-process, its seed), then these envs
            from papl.eval.tracking import Protocol, protocol_config
            ckpt, saved = resolve_policy(a.checkpoint)
            _, cfg = protocol_config(saved, None, Protocol(seed=a.seed))
            set_by_path(cfg, "env.num_envs", a.num_envs)
        else:
            ckpt, _, cfg = policy_config(a.checkpoint, {"env.num_envs": a.num_envs, "env.num_workers": 0,
                                                        "env.seed": a.seed})
        apply_overrides(cfg, a.set)
        if cfg.env.snapshot_start.enabled:
            raise ValueError("the recording policy's own episodes start from snapshots: pass "
                             "--set env.snapshot_start.enabled=false")
        env = SkateEnv(cfg)
    except (CheckpointError, ConfigError, ValueError) as e:
        sys.exit(f"error: {e}")
    try:
        policy = loaded_runner(env, cfg, ckpt).get_inference_policy()
    except CheckpointError as e:
        env.close()
        sys.exit(f"error: {e}")
    torch.manual_seed(a.seed)
    rows = {k: [] for k in (*SNAPSHOT_SHAPES, *OPTIONAL_SHAPES)}
    extra = {"feet_on_deck": [], "left_feet_ground": []}
    obs, steps, ends, crossings = env.get_observations(), 0, 0, 0
    two_pi = 2 * math.pi
    while len(rows["phase"]) < a.count and steps < a.max_steps:
        before = env.phase.copy()
        with torch.inference_mode():
            obs, _, done, _ = env.step(policy(obs))
        steps += 1
        done = done.cpu().numpy().astype(bool)
        ends += int(done.sum())
        after = env.phase
        crossed = (np.mod(a.at - before, two_pi) < np.mod(after - before, two_pi)) & ~done   # before < at <= after
        crossings += int(crossed.sum())
        f = env.frames
        crossed &= f["foot_on_deck"].sum(1) <= a.max_feet_on_deck
        if crossed.any():
            for k, v in (("body_pos_S", f["body_pos_S"]), ("body_rpy_S", f["body_rpy_S"]),
                         ("body_vel_S", f["body_vel_S"]), ("q", env.world.q), ("board_speed", f["board_vel_S"][:, 0]),
                         ("phase", after), ("qd", env.world.qd), ("last_action", env.actions),
                         ("board_q", env.world.board_q[:, 0:3]), ("board_qd", env.world.board_qd[:, 0:3]),
                         ("x_int", env.x_int), ("command", env.commands)):
                rows[k].extend(np.array(v, float)[crossed])
            extra["feet_on_deck"].extend(f["foot_on_deck"][crossed].sum(1))
            extra["left_feet_ground"].extend(f["foot_on_ground"][crossed][:, LEFT_FEET].sum(1))
    env.close()
    if not rows["phase"]:
        sys.exit(f"error: no environment's clock crossed {a.at:.3f} rad alive with at most {a.max_feet_on_deck} feet "
                 f"on the deck in {steps} steps ({crossings} crossings)")
    states = {k: np.array(v[:a.count]) for k, v in rows.items()}
    meta = {"checkpoint": os.path.abspath(ckpt), "at": a.at, "seed": a.seed, "protocol": a.protocol,
            "overrides": a.set, "steps": steps, "max_feet_on_deck": a.max_feet_on_deck, "crossings": crossings}
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    save_snapshots(a.out, states, meta)
    n = len(states["phase"])
    print(json.dumps({"out": a.out, "states": n, "steps": steps, "episodes_ended": ends, "crossings": crossings,
                      "board_speed_mean": float(states["board_speed"].mean()),
                      "board_speed_range": [float(states["board_speed"].min()), float(states["board_speed"].max())],
                      "deck_roll_mean": float(states["board_q"][:, 0].mean()),
                      "last_action_abs_mean": float(np.abs(states["last_action"]).mean()),
                      "feet_on_deck_mean": float(np.mean(extra["feet_on_deck"][:n])),
                      "left_feet_ground_mean": float(np.mean(extra["left_feet_ground"][:n])),
                      "body_pos_S_mean": [round(float(x), 4) for x in states["body_pos_S"].mean(0)]}))


if __name__ == "__main__":
    main()
