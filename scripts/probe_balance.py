#!/usr/bin/env python
"""How hard is balance?  Episode ends of a crouched Go1 on the board under open-loop actions.

  python scripts/probe_balance.py --scales 1,2,3 --stds 0,0.2,0.3,0.5 --seconds 10 --num_envs 16

For each bushing-stiffness scale (domain_rand.bushing_kp_scale) and action-noise std (actions
~ N(0, std^2), i.e. exploration of a policy whose mean is q0), rides --num_envs environments for
--seconds with the riding aids of the training runs (random phi_0, board start speed U(0, 1.5)
unless --no_aids) and counts the episode ends; also the mean over steps of the largest foot
force and of r11's excess over 80 N.  One JSON line per setting.

--pose pushing: every episode starts in Table III's PUSHING pose (env.pushing_start, phi_0 = 4.0) and
the actions' mean holds q^pushing instead of q0 (right feet on the deck, left feet on the ground).

  python scripts/probe_balance.py --scales 1,3 --stds 0,0.2 --pose pushing
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scales", default="1,3")
    p.add_argument("--stds", default="0,0.2,0.5")
    p.add_argument("--seconds", type=float, default=10.0)
    p.add_argument("--num_envs", type=int, default=16)
    p.add_argument("--seed", type=int, default=3)
    p.add_argument("--contact_force", choices=("mean", "last"), default="mean")
    p.add_argument("--no_aids", action="store_true", help="phi_0 = 0 and the board at rest (the paper's start)")
    p.add_argument("--pose", choices=("crouch", "pushing"), default="crouch",
                   help="crouch: rho_0's q0 on the deck; pushing: Table III's PUSHING pose, held")
    a = p.parse_args(argv)
    import numpy as np
    import torch
    from papl.config import load_config
    from papl.envs.skate_env import SkateEnv
    for scale in [float(x) for x in a.scales.split(",")]:
        for std in [float(x) for x in a.stds.split(",")]:
            env_over = {"seed": a.seed} if a.no_aids else {"seed": a.seed, "init_phase": [0.0, 6.2832],
                                                          "board_start_speed": [0.0, 1.5]}
            if a.pose == "pushing":
                env_over.update({"init_phase": [4.0, 4.0], "pushing_start": {"enabled": True}})
            cfg = load_config("papl", {"env": env_over, "sim": {"contact_force": a.contact_force},
                                       "domain_rand": {"bushing_kp_scale": scale}})
            env = SkateEnv(cfg, num_envs=a.num_envs)
            g = torch.Generator().manual_seed(0)
            mean = torch.zeros(12) if a.pose == "crouch" else torch.as_tensor(
                (env.refs.q_pushing - env.q0) / cfg.robot.action_scale, dtype=torch.float32)
            ends, fmax, excess = 0, [], []
            for _ in range(int(round(a.seconds / env.dt))):
                _, _, done, _ = env.step(mean + std * torch.randn(a.num_envs, 12, generator=g))
                ends += int(done.sum())
                F = np.linalg.norm(env.frames["foot_force_W"], axis=-1)
                fmax.append(F.max(1).mean()); excess.append(np.maximum(F - 80.0, 0.0).sum(1).mean())
            env.close()
            print(json.dumps({"pose": a.pose, "bushing_kp_scale": scale, "action_std": std, "contact_force": a.contact_force,
                              "aids": not a.no_aids, "num_envs": a.num_envs, "seconds": a.seconds,
                              "episode_ends": ends,
                              "env_seconds_per_end": round(a.num_envs * a.seconds / ends, 2) if ends else None,
                              "mean_max_foot_force_N": round(float(np.mean(fmax)), 1),
                              "mean_r11_excess_N": round(float(np.mean(excess)), 2)}), flush=True)


if __name__ == "__main__":
    main()
