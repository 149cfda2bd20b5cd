#!/usr/bin/env python
"""One actor from experts that each ride a part of the phase cycle (papl/runners/merge_runner.py).

Each --expert names the phase windows (Sec. IV-A) where a checkpoint acts: carving [0.2, 0.8) pi,
dismount [0.8, 1.2) pi, pushing [1.2, 1.8) pi, mount [1.8, 2.2) pi; every window needs exactly one.
The student is the task's network started from --init (default: the expert of the pushing window),
trained by DAgger on the composed teacher's mean actions.  The environment is --init's own training
config (its config.yaml) with --set applied; it runs in-process.

Writes logs/<task>/<date_time>_merge/ like train.py: config.yaml, git.txt (the experts), tensorboard
events and model_<it>.pt, ordinary PPO checkpoints (evaluate.py, play.py, train.py --resume_from).

  python scripts/merge_experts.py --expert pushing,dismount=resources/policies/papl_wip \\
      --expert carving,mount=resources/policies/papl_mount_wip --iterations 200 --num_envs 32
  ... --windows 0.8,1.2,1.6,2.2 --handoff fresh     # the mount's expert from 1.6 pi, seeing a_{t-1} = 0 then
  python scripts/merge_experts.py --expert carving,dismount,pushing,mount=A+B+C   # an ensemble into one network

An expert A+B+C is the ensemble of those checkpoints: the mean of their mean actions (session 30).

--ride_only: no learning; ride the composed teacher itself for --iterations rollouts and print its
figures (does the composition ride, before distilling it?).
"""
import argparse
import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from papl.config import ConfigError, apply_overrides, set_by_path  # noqa: E402
from papl.utils.run_dir import new_run_dir  # noqa: E402


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--expert", action="append", default=[], metavar="WINDOW[,WINDOW...]=CHECKPOINT",
                   help="phase windows (carving, dismount, pushing, mount) and the checkpoint that acts there: a run "
                        "folder, a model_N.pt or a shipped policy folder")
    p.add_argument("--windows", default="0.8,1.2,1.8,2.2", metavar="E0,E1,E2,E3",
                   help="the windows' ends in units of pi: carving's, dismount's, pushing's, mount's")
    p.add_argument("--handoff", choices=("shared", "fresh"), default="shared",
                   help="the a_{t-1} an expert sees on the step it takes over: the previous actor's action (shared) "
                        "or 0 (fresh, as at the start of its training episodes); the student always sees its own")
    p.add_argument("--init", help="the expert the student starts from (weights, critic, environment config, "
                                  "curriculum states); default: the pushing window's")
    p.add_argument("--student", help="start the student's weights (actor and critic) from this checkpoint instead of "
                                     "--init's, e.g. an earlier merge to go on with (a new run: its dataset and "
                                     "Adam state start empty; use --beta_iterations 0 so the student acts at once). "
                                     "The environment config stays --init's")
    p.add_argument("--iterations", type=int, default=200, help="DAgger iterations")
    p.add_argument("--num_envs", type=int, default=32)
    p.add_argument("--num_steps_per_env", type=int, default=24, help="rollout steps per environment per iteration")
    p.add_argument("--beta_iterations", type=int, default=20,
                   help="iterations over which the teacher's share of the actions falls from 1 to 0")
    p.add_argument("--action_noise", type=float, default=0.05, help="std of the noise on the student's actions "
                                                                     "(action units; DART)")
    p.add_argument("--num_updates", type=int, default=40, help="Adam steps per iteration")
    p.add_argument("--batch_size", type=int, default=1024)
    p.add_argument("--buffer_size", type=int, default=200_000, help="newest samples kept (the aggregated dataset)")
    p.add_argument("--learning_rate", type=float, default=3e-4)
    p.add_argument("--save_interval", type=int, default=25)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--ride_only", action="store_true", help="ride the composed teacher; no student, no log folder")
    p.add_argument("--log_root", default=os.path.join(ROOT, "logs"))
    p.add_argument("--run_name", default="merge", help="suffix of the log directory")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a config key")
    a = p.parse_args(argv)
    from papl.runners.merge_runner import all_members, expert_members, parse_assignment, parse_edges
    try:
        a.assignment = parse_assignment(a.expert)
        a.edges = parse_edges(a.windows)
    except ValueError as e:
        p.error(str(e))
    members = all_members(a.assignment.values())
    if a.init is None:
        a.init = expert_members(a.assignment["pushing"])[0]       # an ensemble's: its first member
    if a.init not in members:
        p.error(f"--init {a.init} is not one of the experts (or of an ensemble's members): {members}")
    if a.iterations < 1 or a.num_envs < 1:
        p.error("--iterations and --num_envs must be >= 1")
    return a


def expert_config(a):
    """--init's training config with --set, the other experts' observation scales checked against it."""
    from papl.runners.merge_runner import check_expert_scales
    from papl.runners.papl_runner import resolve_policy
    from papl.tasks import get_task_config, split_run_config
    task, saved = split_run_config(resolve_policy(a.init)[1])
    task = task or "papl"
    checked = list(a.assignment.values()) + ([a.student] if a.student else [])
    check_expert_scales(checked, task, get_task_config(task, saved).normalization.to_dict(), f"--init {a.init}")
    cfg = get_task_config(task, saved)
    set_by_path(cfg, "env.num_envs", a.num_envs)
    set_by_path(cfg, "env.num_workers", 0)
    set_by_path(cfg, "env.seed", a.seed)
    set_by_path(cfg, "runner.num_steps_per_env", a.num_steps_per_env)   # the run's config records its rollouts
    apply_overrides(cfg, a.set)
    return task, cfg


def main(argv=None):
    a = parse(argv)
    import torch
    from papl.envs.skate_env import SkateEnv
    from papl.runners.merge_runner import MergeRunner, PhaseExperts
    from papl.runners.papl_runner import CheckpointError
    try:
        task, cfg = expert_config(a)
    except (CheckpointError, ConfigError, ValueError) as e:
        sys.exit(f"error: {e}")
    torch.set_num_threads(1)
    torch.manual_seed(a.seed)
    env = SkateEnv(cfg)
    try:
        if a.ride_only:
            return ride(a, env, PhaseExperts(env, cfg, a.assignment, edges=a.edges, handoff=a.handoff))
        runner = MergeRunner(env, cfg, a.assignment, a.init, num_steps_per_env=a.num_steps_per_env,
                             beta_iterations=a.beta_iterations, action_noise=a.action_noise,
                             buffer_size=a.buffer_size, num_updates=a.num_updates, batch_size=a.batch_size,
                             learning_rate=a.learning_rate, save_interval=a.save_interval, seed=a.seed,
                             edges=a.edges, handoff=a.handoff, student=a.student)
    except (CheckpointError, ValueError) as e:
        env.close()
        sys.exit(f"error: {e}")
    note = "merge_experts.py: " + " ".join(f"{w}={os.path.abspath(p)}" for w, p in a.assignment.items()) \
        + f" init={os.path.abspath(a.init)} windows={a.windows} handoff={a.handoff}" \
        + (f" student={os.path.abspath(a.student)}" if a.student else "") + "\n"
    log_dir = new_run_dir(a.log_root, task, a.run_name, cfg, 1, note)
    runner.log_dir = log_dir
    runner.learn(a.iterations)
    env.close()
    print(json.dumps({"log_dir": log_dir, "iterations": a.iterations, "last": runner.last_scalars}))


def ride(a, env, teacher):
    """The composed teacher's rollouts: mean episode length and the environment's skill figures."""
    import numpy as np
    from papl.runners.episodes import EpisodeTally
    tally = EpisodeTally(env.num_envs)
    obs = env.get_observations()
    for _ in range(a.iterations * a.num_steps_per_env):
        obs, rew, done, extras = env.step(teacher(obs, *teacher.step_inputs(env.phase)))
        tally.record(rew, done, extras)
    env.close()
    out = {"steps": a.iterations * a.num_steps_per_env, "episodes_ended": len(tally.ended),
           "mean_episode_length": tally.episodes()[1] if tally.ended else None}
    out |= {k: v for k, v in tally.log_means().items() if k.startswith("Episode_Skill/")}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
