#!/usr/bin/env python
"""Run the skateboard laws of the paper's Sec. III as experiments; print one JSON object.

  --roll-deg X                 hold the deck at X deg of roll (psi_D > 0: right side down),
                               report the settled axle yaw (front_yaw_deg, rear_yaw_deg)
  --push-force F --seconds T   push the empty board forward along x with F newtons from rest
  --coast-speed V --seconds T  release the board at V m/s and let it coast
  --side-force F --seconds T   push sideways, report lateral drift
Flags combine (e.g. --roll-deg -10 --coast-speed 1 gives the turn of a rolling, tilted board).
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from papl.config import load_config  # noqa: E402
from papl.envs.board_checks import run  # noqa: E402


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--roll-deg", type=float)
    p.add_argument("--push-force", type=float)
    p.add_argument("--coast-speed", type=float)
    p.add_argument("--side-force", type=float)
    p.add_argument("--seconds", type=float, default=1.0)
    p.add_argument("--no-propulsion", action="store_true", help="free wheels: PyBullet's contact alone")
    p.add_argument("--task", default="base", help="config whose skateboard parameters to use")
    a = p.parse_args(argv)
    if a.seconds <= 0:
        p.error("--seconds must be positive")
    if all(v is None for v in (a.roll_deg, a.push_force, a.coast_speed, a.side_force)):
        p.error("choose at least one experiment: --roll-deg, --push-force, --coast-speed, --side-force")
    cfg = load_config(a.task)
    out = run(cfg, roll_deg=a.roll_deg, push_force=a.push_force, coast_speed=a.coast_speed,
              side_force=a.side_force, seconds=a.seconds, propulsion=not a.no_propulsion)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
