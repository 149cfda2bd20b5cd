#!/usr/bin/env python
"""Train a PAPL policy with PPO (paper Sec. IV): SkateEnv + PaplRunner (rsl-rl-lib OnPolicyRunner).

Writes logs/<task>/<date_time>_<run_name>/: config.yaml (the resolved task config), git.txt
(the commit it ran from), tensorboard events and model_<it>.pt checkpoints.

  python scripts/train.py --task papl --num_envs 16 --max_iterations 200 --seed 1
  python scripts/train.py --task papl --resume                 # newest run, last checkpoint
  python scripts/train.py --task papl --set runner.num_steps_per_env=12 --set env.episode_length_s=10
"""
import argparse
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

import yaml  # noqa: E402

from papl.config import ConfigError, apply_overrides, set_by_path  # noqa: E402
from papl.tasks import get_task_config, split_run_config, task_names, train_cfg  # noqa: E402
from papl.utils.run_dir import new_run_dir  # noqa: E402


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", default="papl", help=f"one of {task_names()}")
    p.add_argument("--num_envs", type=int, help="environments (default: env.num_envs of the task)")
    p.add_argument("--max_iterations", type=int, help="PPO iterations (default: runner.max_iterations)")
    p.add_argument("--seed", type=int, help="seed of the environment and of torch (default: env.seed)")
    p.add_argument("--device", default="cpu", help="torch device of the learner")
    p.add_argument("--num_workers", default="auto",
                   help="simulator worker processes: 'auto' (one per core less one for the learner, at least 1, "
                        "at most one per environment), or a number (0: in-process)")
    p.add_argument("--headless", action="store_true", help="accepted for legged_gym compatibility (always headless)")
    p.add_argument("--resume", action="store_true", help="continue from a checkpoint (optimizer and curriculum too)")
    p.add_argument("--load_run", help="run directory name under logs/<task>/ to resume (default: newest)")
    p.add_argument("--checkpoint", type=int, help="iteration to resume from (default: the last)")
    p.add_argument("--resume_from", help="continue from this checkpoint: a run folder, a model_N.pt or a shipped "
                                         "policy folder (resources/policies/<name>); the config comes from --task "
                                         "and the flags, as with --resume")
    p.add_argument("--run_name", default="", help="suffix of the log directory")
    p.add_argument("--log_root", default=os.path.join(ROOT, "logs"), help="root of the log directories")
    p.add_argument("--teacher", help="distillation tasks (papl_distill): the trained teacher, a run folder, a "
                                     "model_N.pt or a shipped policy folder")
    p.add_argument("--dump_params", help=argparse.SUPPRESS)     # tests: write the final actor per rank ({rank})
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a config key (YAML value), e.g. --set runner.num_steps_per_env=12")
    a = p.parse_args(argv)
    if a.task not in task_names():
        p.error(f"unknown task {a.task!r}; valid tasks: {task_names()}")
    if (a.load_run or a.checkpoint is not None) and not a.resume:
        p.error("--load_run and --checkpoint need --resume")
    if a.resume_from and a.resume:
        p.error("--resume_from and --resume exclude each other")
    from papl.tasks import DISTILL_TASKS
    if a.task in DISTILL_TASKS and not a.teacher and not a.resume:
        p.error(f"--task {a.task} needs --teacher PATH (or --resume)")
    if a.teacher and a.task not in DISTILL_TASKS:
        p.error(f"--teacher is for the distillation tasks {list(DISTILL_TASKS)}, not {a.task}")
    for n in ("num_envs", "max_iterations"):
        if getattr(a, n) is not None and getattr(a, n) < 1:
            p.error(f"--{n} must be >= 1")
    return a


def resolve_workers(flag: str, num_envs: int, ranks_on_machine: int) -> int:
    if flag != "auto":
        try:
            k = int(flag)
        except ValueError:
            sys.exit(f"error: --num_workers must be 'auto' or a number, got {flag!r}")
        if k < 0:
            sys.exit("error: --num_workers must be >= 0")
        return k
    from papl.envs.workers import default_num_workers
    return default_num_workers(num_envs, ranks_on_machine)


def build(a, base=None):
    cfg = base if base is not None else get_task_config(a.task)
    set_by_path(cfg, "env.device", a.device)
    if a.seed is not None:
        set_by_path(cfg, "env.seed", a.seed)
    if a.num_envs is not None:
        set_by_path(cfg, "env.num_envs", a.num_envs)
    apply_overrides(cfg, a.set)
    return cfg


def check_observation_scales(resume_path: str, stored: dict, cfg, overrides) -> None:
    """A resumed network reads its inputs at the scales it was trained with: a ``normalization`` key
    that differs from the checkpoint's config.yaml (``stored``) is refused unless this run sets it with
    --set (a change on purpose), never changed silently by a task file or a default."""
    from papl.runners.papl_runner import CheckpointError
    old = stored.get("normalization")
    if not isinstance(old, dict):
        return                               # no config beside the checkpoint: nothing to compare
    new = cfg.normalization.to_dict()
    asked = {item.split("=", 1)[0].strip() for item in overrides}
    diff = [f"normalization.{k}: checkpoint {old.get(k)!r}, this run {v!r}" for k, v in new.items()
            if old.get(k, v) != v and f"normalization.{k}" not in asked]
    if diff:
        raise CheckpointError(f"{resume_path} was trained with other observation scales ({'; '.join(diff)}); "
                              f"pass them with --set to resume with the checkpoint's (or to change them on purpose)")


def main(argv=None):
    a = parse(argv)
    from papl.utils.device import check_device
    from papl.tasks import DISTILL_TASKS
    if a.task in DISTILL_TASKS:
        return main_distill(a)
    try:
        check_device(a.device)
        cfg = build(a)
        if cfg.runner.kickstart.experts:
            from papl.runners.kickstart import check_kickstart_cfg
            check_kickstart_cfg(cfg.runner.kickstart)
    except (ConfigError, ValueError) as e:
        sys.exit(f"error: {e}")
    import torch
    from papl.envs.workers import learner_threads, make_env
    from papl.runners.papl_runner import CheckpointError, PaplRunner, find_checkpoint
    # torchrun: every rank simulates its own environments, with its own seed; rank 0 logs
    rank, world = int(os.getenv("RANK", "0")), int(os.getenv("WORLD_SIZE", "1"))
    if world > 1:
        set_by_path(cfg, "env.seed", cfg.env.seed + 1000 * rank)
    local = int(os.getenv("LOCAL_WORLD_SIZE", str(world)))    # torchrun ranks on this machine
    num_workers = resolve_workers(a.num_workers, cfg.env.num_envs, local)
    torch.set_num_threads(learner_threads(num_workers, local, bool(cfg.runner.overlap_collection)))
    torch.manual_seed(cfg.env.seed)
    resume_path = None
    try:
        from papl.runners.papl_runner import resolve_policy
        if a.resume:
            resume_path, stored = resolve_policy(find_checkpoint(a.log_root, a.task, a.load_run, a.checkpoint))
        elif a.resume_from:
            resume_path, stored = resolve_policy(a.resume_from)
            if stored.get("task") not in (None, a.task):
                sys.exit(f"error: {a.resume_from} was trained as task {stored.get('task')!r}, not {a.task!r}")
        if resume_path:
            check_observation_scales(resume_path, stored, cfg, a.set)
        if cfg.runner.kickstart.experts:        # the teacher's files and scales, before a run folder exists
            from papl.runners.merge_runner import check_expert_scales, parse_assignment
            check_expert_scales(parse_assignment(list(cfg.runner.kickstart.experts)).values(), a.task,
                                cfg.normalization.to_dict(), "this run")
    except CheckpointError as e:
        sys.exit(f"error: {e}" if not cfg.runner.kickstart.experts else f"error: runner.kickstart.experts: {e}")
    log_dir = new_run_dir(a.log_root, a.task, a.run_name, cfg, world) if rank == 0 else None
    env = make_env(cfg, num_workers)
    if cfg.runner.kickstart.experts:            # PPO with a BC term toward the composed teacher
        from papl.runners.kickstart import KickstartRunner, build_teacher
        try:
            teacher = build_teacher(env, cfg, a.task, a.device)
        except (CheckpointError, ValueError) as e:
            env.close()
            sys.exit(f"error: runner.kickstart.experts: {e}")
        from papl.runners.com_correction import ComCorrection
        correction = ComCorrection(cfg) if cfg.runner.kickstart.com_correction else None
        runner = KickstartRunner(env, train_cfg(cfg), log_dir=log_dir, device=a.device, teacher=teacher,
                                 correction=correction)
    else:
        runner = PaplRunner(env, train_cfg(cfg), log_dir=log_dir, device=a.device)
    if resume_path:
        try:
            runner.load(resume_path)
        except CheckpointError as e:
            sys.exit(f"error: {e}")
        print(f"resumed from {resume_path} at iteration {runner.current_learning_iteration}")
    iters = a.max_iterations or cfg.runner.max_iterations
    runner.learn(num_learning_iterations=iters, init_at_random_ep_len=resume_path is None)
    if a.dump_params:                       # tests: every rank's final parameters
        torch.save({k: v.cpu() for k, v in runner.alg.get_policy().state_dict().items()},
                   a.dump_params.replace("{rank}", str(rank)))
    env.close()
    if rank == 0:
        print(f"log directory: {log_dir}")


def main_distill(a):
    """Second stage (Sec. IV-B): DaggerRunner on an in-process SkateEnv (the belly camera needs the world)."""
    import torch
    from papl.envs.skate_env import SkateEnv
    from papl.runners.dagger_runner import DaggerRunner, load_student_checkpoint
    from papl.runners.papl_runner import CheckpointError, find_checkpoint, resolve_policy
    from papl.tasks import distill_config
    from papl.utils.device import check_device
    if int(os.getenv("WORLD_SIZE", "1")) > 1:
        sys.exit("error: distillation runs on one process (no torchrun)")
    try:
        check_device(a.device)
        resume_path, stored = None, None
        if a.resume:
            resume_path = find_checkpoint(a.log_root, a.task, a.load_run, a.checkpoint)
            stored = load_student_checkpoint(resume_path)
            run_cfg = os.path.join(os.path.dirname(resume_path), "config.yaml")
            with open(run_cfg) as fh:
                saved = yaml.safe_load(fh) or {}
            cfg = build(a, get_task_config(a.task, split_run_config(saved)[1]))
            teacher = None
        else:
            teacher, saved = resolve_policy(a.teacher)
            cfg = build(a, distill_config(a.task, saved))
    except (CheckpointError, ConfigError, ValueError, OSError) as e:
        sys.exit(f"error: {e}")
    if a.num_workers not in ("auto", "0"):
        print("note: distillation simulates in-process (the belly camera needs the PyBullet world); "
              "--num_workers ignored", file=sys.stderr)
    set_by_path(cfg, "env.num_workers", 0)
    torch.manual_seed(cfg.env.seed)
    env = SkateEnv(cfg)
    try:
        runner = DaggerRunner(env, cfg, teacher, log_dir=None, device=a.device,
                              teacher_state=stored["teacher_actor_state_dict"] if stored else None)
        if resume_path:
            runner.load(resume_path)
    except (CheckpointError, ValueError) as e:
        env.close()
        sys.exit(f"error: {e}")
    note = f"teacher {os.path.abspath(teacher)}\n" if teacher else f"resumed {resume_path}\n"
    log_dir = new_run_dir(a.log_root, a.task, a.run_name, cfg, 1, note)
    runner.log_dir = log_dir
    if resume_path:
        print(f"resumed from {resume_path} at iteration {runner.current_iteration}")
    runner.learn(a.max_iterations or int(cfg.distill.max_iterations))
    env.close()
    print(f"log directory: {log_dir}")


if __name__ == "__main__":
    main()
