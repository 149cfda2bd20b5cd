#!/usr/bin/env python
"""Multi-modality of skateboarding motions (paper Sec. V-A, Fig. 5).

  python scripts/analyze_modes.py --checkpoint resources/policies/papl
  python scripts/analyze_modes.py --checkpoint logs/papl/<run> --duration_s 80 --num_envs 4 --max_points 4000

Rides the policy for --duration_s (80 s) at T_phi = 10 s, the command resampled every 10 s within the
task's ranges (c_v in [0, 1.5], c_omega in [-0.5, 0.5]), and records per policy step the action a,
the proprioceptive observation o_prop (body angular velocity, roll and pitch, joint positions and
velocities: o without the command, the phase embedding and the previous action), the critic's value
V and the mode M(phi).  A ride that falls restarts (the environment's reset) and is counted.  Writes to --out (default <run>/modes/<timestamp>/): tsne.png (t-SNE of the
actions and of o_prop coloured by mode, scikit-learn's TSNE, and the value histogram per mode) and
modes.npz (the raw arrays and the embeddings).  The last line of stdout is a JSON summary.
"""
import argparse
import datetime
import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from papl.config import ConfigError  # noqa: E402
from papl.tasks import task_names  # noqa: E402

MODE_NAMES = {0: "CARVING", 1: "PUSHING", 2: "TRANSITION"}
MODE_COLOURS = {0: "tab:blue", 1: "tab:red", 2: "tab:green"}       # the paper's Fig. 5 colours
O_PROP = list(range(0, 5)) + list(range(9, 33))                     # o columns of o_prop (docs/observations.md)


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", required=True, help="run folder, model_N.pt, or shipped policy folder")
    p.add_argument("--task", help=f"one of {task_names()} (default: the task stored with the checkpoint)")
    p.add_argument("--duration_s", type=float, default=80.0)
    p.add_argument("--phase_period", type=float, default=10.0)
    p.add_argument("--resample_s", type=float, default=10.0, help="s between command resamples")
    p.add_argument("--num_envs", type=int, default=1, help="rides side by side (each 80 s)")
    p.add_argument("--max_points", type=int, default=3000, help="points given to t-SNE (uniform subsample)")
    p.add_argument("--perplexity", type=float, default=30.0)
    p.add_argument("--domain", choices=("test", "train", "nominal"), default="nominal")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    a = p.parse_args(argv)
    if a.task is not None and a.task not in task_names():
        p.error(f"unknown task {a.task!r}; valid tasks: {task_names()}")
    for k in ("duration_s", "phase_period", "resample_s"):
        if not getattr(a, k) > 0:
            p.error(f"--{k} must be > 0")
    if a.num_envs < 1 or a.max_points < 10:
        p.error("--num_envs must be >= 1 and --max_points >= 10")
    return a


def main(argv=None):
    a = parse(argv)
    import numpy as np
    import torch
    from papl.config import set_by_path
    from papl.envs.skate_env import SkateEnv
    from papl.eval.tracking import Protocol, protocol_config
    from papl.runners.papl_runner import CheckpointError, loaded_runner, resolve_policy
    try:
        ckpt, saved = resolve_policy(a.checkpoint)
        protocol = Protocol(trials=1, duration_s=a.duration_s, phase_period=a.phase_period, perturb_every_s=0.0,
                            domain=a.domain, seed=a.seed, phase0=0.0, overrides=a.set)
        task, cfg = protocol_config(saved, a.task, protocol)
        set_by_path(cfg, "commands.resampling_time_s", float(a.resample_s))   # resampled, not held (Sec. V-A)
        set_by_path(cfg, "env.num_envs", a.num_envs)
        env = SkateEnv(cfg)
        runner = loaded_runner(env, cfg, ckpt)
    except (CheckpointError, ConfigError, ValueError) as e:
        sys.exit(f"error: {e}")
    torch.manual_seed(a.seed)
    policy = runner.get_inference_policy()
    critic = runner.alg.critic
    steps = int(round(a.duration_s / env.dt))
    acts, props, values, modes, falls = [], [], [], [], 0
    obs = env.get_observations()
    with torch.inference_mode():
        for _ in range(steps):
            act = policy(obs)
            v = critic(obs).squeeze(-1)
            acts.append(act.numpy()); props.append(obs["o"].numpy()[:, O_PROP])
            values.append(v.numpy()); modes.append(env.mode.copy())
            obs, _, done, _ = env.step(act)
            falls += int(env.terminated.sum())          # a fallen ride restarts (counted in the summary)
    env.close()
    A, P, V, M = (np.concatenate(x) for x in (acts, props, values, modes))
    rng = np.random.default_rng(a.seed)
    pick = np.sort(rng.choice(len(A), size=min(a.max_points, len(A)), replace=False))
    from sklearn.manifold import TSNE
    perplexity = min(a.perplexity, max(2.0, (len(pick) - 1) / 3))
    emb_a = TSNE(perplexity=perplexity, init="pca", random_state=a.seed).fit_transform(A[pick])
    emb_p = TSNE(perplexity=perplexity, init="pca", random_state=a.seed).fit_transform(P[pick])
    out = a.out or os.path.join(os.path.dirname(os.path.abspath(ckpt)), "modes",
                                datetime.datetime.now().strftime("%Y-%m-%d_%H-%M-%S"))
    os.makedirs(out, exist_ok=True)
    np.savez_compressed(os.path.join(out, "modes.npz"), actions=A, o_prop=P, values=V, modes=M, picked=pick,
                        tsne_actions=emb_a, tsne_o_prop=emb_p)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    for ax, emb, title in ((axes[0], emb_a, "actions a (t-SNE)"), (axes[1], emb_p, "o_prop (t-SNE)")):
        for k, name in MODE_NAMES.items():
            sel = M[pick] == k
            ax.scatter(emb[sel, 0], emb[sel, 1], s=3, c=MODE_COLOURS[k], label=name)
        ax.set_title(title, fontsize=9); ax.set_xticks([]); ax.set_yticks([])
    axes[0].legend(fontsize=7, markerscale=3)
    bins = np.linspace(float(V.min()), float(V.max()) + 1e-6, 40)
    for k, name in MODE_NAMES.items():
        if not (M == k).any():
            continue
        axes[2].hist(V[M == k], bins=bins, alpha=0.5, color=MODE_COLOURS[k], label=name, density=True)
    axes[2].set_title("critic value V per mode", fontsize=9); axes[2].legend(fontsize=7)
    fig.suptitle(f"{task}: {os.path.relpath(ckpt, ROOT) if ckpt.startswith(ROOT) else ckpt}", fontsize=9)
    fig.tight_layout(); fig.savefig(os.path.join(out, "tsne.png"), dpi=110); plt.close(fig)
    counts = {MODE_NAMES[k]: int((M == k).sum()) for k in MODE_NAMES}
    print(json.dumps({"checkpoint": ckpt, "task": task, "steps_recorded": int(len(A)), "points_embedded": int(len(pick)),
                      "falls": falls, "mode_counts": counts,
                      "value_mean_per_mode": {MODE_NAMES[k]: float(V[M == k].mean()) if (M == k).any() else None
                                              for k in MODE_NAMES},
                      "out": os.path.abspath(out)}))


if __name__ == "__main__":
    main()
