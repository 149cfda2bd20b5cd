#!/usr/bin/env python
"""Does distillation work?  The student against its teacher on held-out rollouts (paper Sec. IV-B, Fig. 7).

  python scripts/benchmark_distill.py --checkpoint logs/papl_distill/<run> --num_envs 8 --steps 500 --seed 100

1. Estimator errors along the student's own rollouts (every step, every environment; ground truth
   from the simulator and the teacher's encoders): x_ext_hat -- foot-contact and foot-on-deck
   accuracy (threshold 0.5), deck position error (m), deck orientation error (deg); z_per_hat and
   z_int_hat -- relative L2 error ||z - z_hat|| / ||z||.
2. Return and episode length of the student and of the teacher on the same seeds (the same
   environments and x_int draws; clean masks), and their ratios.
3. fig7.png: x_ext_hat against the truth over one ride of environment 0 (contacts, on-deck, deck
   position and orientation in B), the style of the paper's Fig. 7.

The last line of stdout is one JSON object; --out (default <run>/benchmark/) also gets it as
benchmark.json.
"""
import argparse
import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)


from papl.config import ConfigError  # noqa: E402


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", required=True, help="a distillation run folder or its model_N.pt")
    p.add_argument("--num_envs", type=int, default=8)
    p.add_argument("--steps", type=int, default=500, help="policy steps per rollout (10 s)")
    p.add_argument("--seed", type=int, default=100, help="held out: not a training seed")
    p.add_argument("--out")
    a = p.parse_args(argv)
    if a.num_envs < 1 or a.steps < 1:
        p.error("--num_envs and --steps must be >= 1")
    return a


def rollout(cfg, stored, path, steps: int, use_student: bool):
    """One rollout of all environments; returns episode returns/lengths and per-step estimates."""
    import numpy as np
    import torch
    from papl.envs.skate_env import SkateEnv
    from papl.runners.dagger_runner import DaggerRunner
    env = SkateEnv(cfg)
    dr = DaggerRunner(env, cfg, None, teacher_state=stored["teacher_actor_state_dict"])
    dr.load(path, with_optimizer=False)
    n = env.num_envs
    ret, length, alive = np.zeros(n), np.zeros(n), np.ones(n, bool)
    rec = {k: [] for k in ("x_ext", "x_ext_hat", "z_per", "z_per_hat", "z_int", "z_int_hat", "alive")}
    obs = env.get_observations()
    with torch.no_grad():
        for _ in range(steps):
            oh, mh = torch.from_numpy(dr.obs_hist), torch.from_numpy(dr.mask_hist)
            est = dr.student.estimate(oh, mh)
            labels = dr.teacher_labels(obs)
            for k in ("x_ext", "z_per", "z_int"):
                if k in est:
                    rec[k].append(labels[k]); rec[k + "_hat"].append(est[k].numpy())
            rec["alive"].append(alive.copy())
            a = dr.student.act_from(oh[:, -1], est) if use_student else dr.teacher_act(obs)
            obs, rew, done, _ = env.step(a)
            d = done.numpy()
            ret += rew.numpy() * alive; length += alive
            alive &= ~d                                   # the first episode of every environment
            dr.observe(obs["o"].numpy(), d)
            if not alive.any():
                break
    env.close()
    return ret, length, {k: np.array(v) for k, v in rec.items() if v}


def training_curves(run_dir: str, png: str):
    """The distillation run's Eq. (3) losses and the student's and teacher's returns, from its events."""
    from papl.utils.tb_events import NoEventsError, load_scalars
    try:
        s = load_scalars(run_dir)
    except NoEventsError:
        return None
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.4))
    for k in ("Loss/z_per", "Loss/x_ext", "Loss/z_int"):
        if k in s:
            ax[0].semilogy([e[0] for e in s[k]], [e[1] for e in s[k]], label=k[5:])
    ax[0].set_title("Eq. (3) terms", fontsize=9); ax[0].legend(fontsize=7); ax[0].set_xlabel("iteration")
    for j, what in enumerate(("mean_return", "mean_episode_length")):
        for who in ("Student", "Teacher"):
            k = f"{who}/{what}"
            if k in s:
                ax[j + 1].plot([e[0] for e in s[k]], [e[1] for e in s[k]], ".", ms=3, label=who.lower())
        ax[j + 1].set_title(what.replace("_", " ") + " (episodes ended in the iteration)", fontsize=9)
        ax[j + 1].legend(fontsize=7); ax[j + 1].set_xlabel("iteration")
    if "DAgger/beta" in s:
        b = ax[1].twinx(); b.plot([e[0] for e in s["DAgger/beta"]], [e[1] for e in s["DAgger/beta"]], "k--", lw=0.8)
        b.set_ylabel("beta", fontsize=8)
    fig.tight_layout(); fig.savefig(png, dpi=110); plt.close(fig)
    return png


def main(argv=None):
    a = parse(argv)
    import numpy as np
    from papl.runners.dagger_runner import load_student_checkpoint
    from papl.runners.papl_runner import CheckpointError, policy_config
    try:
        path, _, cfg = policy_config(a.checkpoint, {"env.num_envs": a.num_envs, "env.seed": a.seed,
                                                    "camera.augment.p_noise": 0.0, "camera.augment.p_blank": 0.0},
                                     default_task="papl_distill")
        stored = load_student_checkpoint(path)
    except (CheckpointError, ConfigError, ValueError) as e:
        sys.exit(f"error: {e}")
    s_ret, s_len, rec = rollout(cfg, stored, path, a.steps, use_student=True)
    t_ret, t_len, _ = rollout(cfg, stored, path, a.steps, use_student=False)
    out = {"checkpoint": path, "iteration": int(stored["iter"]), "num_envs": a.num_envs, "steps": a.steps,
           "seed": a.seed}
    live = rec["alive"]
    if "x_ext" in rec:
        x, xh = rec["x_ext"][live], rec["x_ext_hat"][live]
        out["x_ext"] = {"contact_accuracy": float(((xh[:, 0:4] > 0.5) == (x[:, 0:4] > 0.5)).mean()),
                        "on_deck_accuracy": float(((xh[:, 4:8] > 0.5) == (x[:, 4:8] > 0.5)).mean()),
                        "deck_position_error_m": float(np.linalg.norm(xh[:, 8:11] - x[:, 8:11], axis=1).mean()),
                        "deck_orientation_error_deg": float(np.degrees(np.abs(xh[:, 11:14] - x[:, 11:14])).mean())}
    for k in ("z_per", "z_int"):
        if k in rec:
            z, zh = rec[k][live], rec[k + "_hat"][live]
            out[k] = {"relative_l2": float(np.linalg.norm(zh - z, axis=1).sum() / max(np.linalg.norm(z, axis=1).sum(),
                                                                                   1e-9))}
    out["student"] = {"mean_return": float(s_ret.mean()), "mean_episode_length": float(s_len.mean())}
    out["teacher"] = {"mean_return": float(t_ret.mean()), "mean_episode_length": float(t_len.mean())}
    out["return_fraction"] = float(s_ret.mean() / t_ret.mean()) if t_ret.mean() != 0 else None
    out["episode_length_fraction"] = float(s_len.mean() / t_len.mean())
    dest = a.out or os.path.join(os.path.dirname(os.path.abspath(path)), "benchmark")
    os.makedirs(dest, exist_ok=True)
    if "x_ext" in rec:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        T = int(live[:, 0].sum())
        t = np.arange(T) * float(cfg.sim.dt * cfg.sim.substeps)
        x, xh = rec["x_ext"][:T, 0], rec["x_ext_hat"][:T, 0]
        fig, ax = plt.subplots(4, 1, figsize=(8, 8), sharex=True)
        names = ["FR", "FL", "RR", "RL"]
        for i in range(4):
            ax[0].plot(t, x[:, i] + 1.2 * i, "k", lw=0.8); ax[0].plot(t, np.clip(xh[:, i], 0, 1) + 1.2 * i, lw=0.8)
            ax[1].plot(t, x[:, 4 + i] + 1.2 * i, "k", lw=0.8); ax[1].plot(t, np.clip(xh[:, 4 + i], 0, 1) + 1.2 * i, lw=0.8)
        ax[0].set_ylabel("contact\n" + " ".join(names), fontsize=8); ax[1].set_ylabel("on deck", fontsize=8)
        for j, lab in enumerate("xyz"):
            ax[2].plot(t, x[:, 8 + j], "k", lw=0.8); ax[2].plot(t, xh[:, 8 + j], lw=0.8, label=f"p_{lab}")
            ax[3].plot(t, np.degrees(x[:, 11 + j]), "k", lw=0.8)
            ax[3].plot(t, np.degrees(xh[:, 11 + j]), lw=0.8, label=("roll", "pitch", "yaw")[j])
        ax[2].set_ylabel("deck position in B (m)", fontsize=8); ax[2].legend(fontsize=7, ncol=3)
        ax[3].set_ylabel("deck orientation (deg)", fontsize=8); ax[3].legend(fontsize=7, ncol=3)
        ax[3].set_xlabel("t (s); black: truth, colour: estimate")
        fig.suptitle(f"x_ext estimator over one ride (iteration {stored['iter']})", fontsize=9)
        fig.tight_layout(); fig.savefig(os.path.join(dest, "fig7.png"), dpi=110); plt.close(fig)
        out["figure"] = os.path.join(dest, "fig7.png")
    out["curves"] = training_curves(os.path.dirname(os.path.abspath(path)), os.path.join(dest, "curves.png"))
    with open(os.path.join(dest, "benchmark.json"), "w") as fh:
        json.dump(out, fh, indent=1)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
