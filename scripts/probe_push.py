"""Can a Go1 in Table III's PUSHING pose push the board here?  A scripted stroke (no learning,
papl/envs/scripted.py: ScriptedPusher) from the pushing pose with the board at rest, the clock held
in PUSHING, no impulses; the board's forward speed and the episodes that end.

  python scripts/probe_push.py                                  # the default stroke
  python scripts/probe_push.py --frequency 2.0 --amplitude 0.1  # faster, longer
  python scripts/probe_push.py --amplitude 0                    # no stroke: the pose alone

Prints one JSON line: ends, the board speed (mean over the last half, per environment), the share
of the steps with each left foot on the ground, and how far the board went (m, in the environments
that never ended).  One slow sweep with the feet kept down:

  python scripts/probe_push.py --steps 90 --frequency 0.5 --duty 0.99 --lift 0 --press 0 --offset 0 \
      --center -0.06 --amplitude 0.06

The pose's trunk over the deck (session 8; the feet where they were) and a three-feet stand:

  python scripts/probe_push.py --body_y 0 --right_in 0.06 --left_out 0.09
  python scripts/probe_push.py --hold_lifted RL --steps 100 [--body_y 0 --right_in 0.06 --left_out 0.09]
"""
from __future__ import annotations

import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--num_envs", type=int, default=8)
    p.add_argument("--steps", type=int, default=250, help="policy steps (0.02 s each)")
    p.add_argument("--frequency", type=float, default=1.5, help="strokes per second")
    p.add_argument("--amplitude", type=float, default=0.08, help="m, half the sweep of a left foot")
    p.add_argument("--duty", type=float, default=0.6, help="share of a stroke in stance")
    p.add_argument("--lift", type=float, default=0.06, help="m, swing height")
    p.add_argument("--press", type=float, default=0.01, help="m, stance target below the ground")
    p.add_argument("--center", type=float, default=0.0, help="m, middle of the sweep ahead of the hip")
    p.add_argument("--offset", type=float, default=0.5, help="stroke phase between FL and RL")
    p.add_argument("--body_y", type=float, help="m, the PUSHING trunk left of the board centre (rewards.pushing.body_y)")
    p.add_argument("--right_in", type=float, help="m, right feet inside their thigh offset (rewards.pushing.right_foot_in)")
    p.add_argument("--left_out", type=float, help="m, left feet outside their thigh offset (rewards.pushing.left_foot_out)")
    p.add_argument("--hold_lifted", choices=["FL", "RL"],
                   help="no stroke: hold the pose with this left foot --lift up (can it stand on three feet?)")
    p.add_argument("--domain", default="nominal", choices=["nominal", "train", "test"])
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--joint_kp", type=float, help="N m/rad: every leg joint (default: Table I)")
    a = p.parse_args(argv)
    from papl.envs.scripted import ScriptedPusher, held_clock_env
    kp = {"params": {"joint_kp": {"train": [a.joint_kp] * 2, "test": [a.joint_kp] * 2}}} if a.joint_kp else {}
    pose = {k: v for k, v in (("body_y", a.body_y), ("right_foot_in", a.right_in), ("left_foot_out", a.left_out))
            if v is not None}                                          # the start pose and the pusher's feet
    try:
        env = held_clock_env(4.712, a.num_envs, a.seed, a.domain, env={"pushing_start": {"enabled": True, "probability": 1.0}},
                             domain_rand=kp, rewards={"pushing": pose} if pose else None)
        if a.hold_lifted:
            return hold_lifted(env, a)
        ctl = ScriptedPusher(env, a.frequency, a.amplitude, a.duty, a.lift, a.press, a.offset, center=a.center)
        return stroke(env, ctl, a)
    except ValueError as e:                                            # a pose or a stroke the legs cannot reach
        p.error(str(e))


def stroke(env, ctl, a):
    """Ride the scripted stroke ``a.steps`` policy steps; print the JSON line."""
    import numpy as np
    from papl.envs.robot import LEFT_FEET
    every = np.arange(a.num_envs)
    speed, ground, ends = [], [], 0
    start_x, alive = env.state["board_pos"][:, 0].copy(), np.ones(a.num_envs, bool)
    for _ in range(a.steps):
        _, _, done, _ = env.step(ctl.act())
        alive &= ~done.numpy()
        env.hold_phase(every, 4.712)                                   # resets restart the clock: hold it again
        ends += int(done.sum())
        speed.append(env.frames["deck_vel_S"][:, 0].copy())
        ground.append((env.frames["foot_contact"] & ~env.frames["foot_on_deck"])[:, LEFT_FEET].mean(1))
    travel = env.state["board_pos"][:, 0] - start_x
    env.close()
    speed = np.array(speed)[a.steps // 2:]
    per_env = speed.mean(0)
    flags = {k: getattr(a, k) for k in ("frequency", "amplitude", "center", "duty", "lift", "press", "offset", "domain")}
    print(json.dumps(flags | pose_of(env)
                     | {"ends": ends, "board_speed_per_env": [round(float(v), 3) for v in per_env],
                        "board_speed_mean": float(per_env.mean()), "board_speed_max": float(speed.max()),
                        "left_feet_ground": float(np.mean(ground)),
                        "board_travel_no_end": [round(float(v), 3) for v in travel[alive]]}))


def pose_of(env) -> dict:
    rp = env.cfg.rewards.pushing
    return {"body_y": rp.body_y, "right_in": rp.right_foot_in, "left_out": rp.left_foot_out}


def hold_lifted(env, a):
    """Hold q^pushing's feet with one left foot ``a.lift`` up: the trunk's largest roll and where it ends."""
    import numpy as np
    import torch
    from papl.envs.references import pushing_feet
    from papl.envs.robot import posture
    rp, every = env.cfg.rewards.pushing, np.arange(a.num_envs)
    feet = pushing_feet(rp.body_height, rp.left_foot_out, rp.right_foot_in, a.hold_lifted, a.lift)
    act = np.tile((posture(feet) - env.q0) / env.cfg.robot.action_scale, (a.num_envs, 1))
    roll, ends = [], 0
    for _ in range(a.steps):
        _, _, done, _ = env.step(torch.as_tensor(act, dtype=torch.float32))
        env.hold_phase(every, 4.712)
        ends += int(done.sum())
        roll.append(env.frames["body_rpy_W"][:, 0].copy())
    y = env.frames["body_pos_S"][:, 1]
    env.close()
    print(json.dumps({"hold_lifted": a.hold_lifted, "lift": a.lift, "steps": a.steps, "domain": a.domain} | pose_of(env)
                     | {"ends": ends, "max_abs_roll": float(np.abs(roll).max()),
                        "body_y_end": [round(float(v), 3) for v in y]}))


if __name__ == "__main__":
    main()
