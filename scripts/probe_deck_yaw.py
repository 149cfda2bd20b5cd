"""How much the deck turns by itself: the crouched Go1 held in q0 (zero actions) on a board started
rolling, the clock held in CARVING, no impulses; the deck's yaw rate per environment.

Environments differ only by rho_0's reset noise (robot.init_noise) in the nominal domain, so the
spread says how finely the body's place on the deck sets the turn (docs/RESULTS.md, session 5):

  python scripts/probe_deck_yaw.py --bushing_scale 1.0
  python scripts/probe_deck_yaw.py --bushing_scale 3.0

Prints one JSON line: ends, the mean deck yaw rate after the first 0.4 s per environment, and the
deck roll.
"""
from __future__ import annotations

import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--num_envs", type=int, default=16)
    p.add_argument("--steps", type=int, default=100, help="policy steps (0.02 s each)")
    p.add_argument("--board_speed", type=float, default=1.0, help="m/s at the start")
    p.add_argument("--bushing_scale", type=float, default=1.0, help="domain_rand.bushing_kp_scale")
    p.add_argument("--domain", default="nominal", choices=["nominal", "train", "test"])
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args(argv)
    if a.steps <= 20:
        p.error("--steps must be > 20 (the first 20 are skipped)")
    import numpy as np
    import torch
    from papl.envs.scripted import held_clock_env
    env = held_clock_env(1.571, a.num_envs, a.seed, a.domain,
                         env={"board_start_speed": [a.board_speed, a.board_speed]},
                         domain_rand={"bushing_kp_scale": a.bushing_scale})
    every = np.arange(a.num_envs)
    zero = torch.zeros(a.num_envs, env.num_actions)
    yaw, roll, ends = [], [], 0
    for _ in range(a.steps):
        _, _, done, _ = env.step(zero)
        env.hold_phase(every, 1.571)                                   # resets restart the clock: hold it again
        ends += int(done.sum())
        yaw.append(env.frames["deck_angvel_S"][:, 2].copy())
        roll.append(env.world.board_q[:, 0].copy())
    env.close()
    yaw, roll = np.array(yaw)[20:], np.array(roll)[20:]
    per_env = yaw.mean(0)
    print(json.dumps({"bushing_scale": a.bushing_scale, "domain": a.domain, "board_speed": a.board_speed,
                      "ends": ends, "yaw_rate_per_env": [round(float(v), 3) for v in per_env],
                      "yaw_rate_min": float(per_env.min()), "yaw_rate_max": float(per_env.max()),
                      "yaw_rate_mean": float(per_env.mean()), "deck_roll_mean": float(roll.mean())}))


if __name__ == "__main__":
    main()
