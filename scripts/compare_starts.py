#!/usr/bin/env python
"""How recorded start states (scripts/record_starts.py) differ from the transition references at their
phase (env.transition_start's pose, papl/envs/references.py: Table III's poses, the mount's steps):
per quantity the recorded mean and std and the reference's mean, as one JSON line.  What a policy
taking over there meets that its reference-started training did not (issue 11, the hand-off).

  python scripts/compare_starts.py resources/starts/push_end_protocol_16150.npz
"""
import argparse
import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("snapshots", help="a .npz written by record_starts.py")
    p.add_argument("--task", default="papl")
    a = p.parse_args(argv)
    import numpy as np
    from papl.envs.robot import JOINT_NAMES
    from papl.envs.skate_env import SkateEnv
    from papl.envs.snapshots import load_snapshots
    from papl.tasks import get_task_config
    try:
        s = load_snapshots(a.snapshots)
    except (OSError, ValueError) as e:
        sys.exit(f"error: {e}")
    cfg = get_task_config(a.task)
    cfg.env.num_workers = 0
    env = SkateEnv(cfg, num_envs=1)
    try:
        body_ref, q_ref = env._transition_pose(np.asarray(s["phase"], float))    # in S, as recorded
    finally:
        env.close()

    def row(rec, ref):
        return {"recorded_mean": [round(float(x), 4) for x in np.atleast_1d(rec.mean(0))],
                "recorded_std": [round(float(x), 4) for x in np.atleast_1d(rec.std(0))],
                "reference_mean": [round(float(x), 4) for x in np.atleast_1d(ref.mean(0))]}
    out = {"snapshots": a.snapshots, "states": int(len(s["phase"])),
           "phase_over_pi_mean": round(float(np.mean(s["phase"]) / np.pi), 4),
           "body_pos_S": row(s["body_pos_S"], body_ref),
           "body_rpy_S": row(s["body_rpy_S"], np.zeros_like(s["body_rpy_S"])),
           "board_speed": {"recorded_mean": round(float(s["board_speed"].mean()), 4),
                           "recorded_std": round(float(s["board_speed"].std()), 4)},
           "joints": {n: row(s["q"][:, j], q_ref[:, j]) for j, n in enumerate(JOINT_NAMES)}}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
