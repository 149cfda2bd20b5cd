"""``PaplRunner``: rsl-rl-lib's ``OnPolicyRunner`` with what PAPL adds.

* Checkpoints are written atomically (a temporary file, then ``os.replace``): a run killed
  mid-write keeps its last good checkpoint.  They carry the command curriculum's grid, so
  ``--resume`` continues with the same optimizer and curriculum state.
* Loading a checkpoint that does not match the network is a clear error naming the
  mismatched parameters, not a stack trace from inside torch.
* Per-term reward sums, termination causes and curriculum coverage reach tensorboard through
  the environment's ``extras["log"]`` (rsl-rl's logger writes keys with "/" verbatim).
* Data-parallel training through ``torch.distributed`` (launched with ``torchrun``) on CPUs
  (gloo) as well as GPUs (nccl): rsl-rl's own set-up insists on ``cuda:LOCAL_RANK`` and NCCL.
  Each rank runs its own environments; PPO (rsl-rl) broadcasts the parameters at the start and
  averages the gradients; only rank 0 writes logs and checkpoints.
* Rollout collection overlapped with the PPO update (``runner.overlap_collection``, on with
  simulator workers): while the learner updates on rollout i, a ``RolloutCollector`` thread steps
  the workers for rollout i+1 with a frozen copy of the policy from before that update.  PPO then
  learns from data one update old (a policy lag of one iteration, as in asynchronous PPO); its
  ratio and clip are taken against the policy that acted, whose log-probabilities are stored.
  ``Perf/learner_wait_fraction`` is the share of each iteration the learner spent waiting for the
  simulator; ``Perf/collection_time`` is that wait, so rsl-rl's ``Perf/total_fps`` stays the
  real throughput, and ``Perf/rollout_time`` is how long the rollout itself took.
"""
from __future__ import annotations

import glob
import os
import re
import time

import numpy as np
import torch

from rsl_rl.runners import OnPolicyRunner

from papl.envs.curriculum import SURVIVAL_SCHEDULES
from papl.runners.collector import RolloutCollector


class CheckpointError(ValueError):
    """A checkpoint file is missing, unreadable, or does not match the network."""


class PaplRunner(OnPolicyRunner):
    def __init__(self, env, train_cfg: dict, log_dir: str | None = None, device: str = "cpu"):
        super().__init__(env, train_cfg, log_dir=log_dir, device=device)
        if self.is_distributed:
            total = torch.tensor([env.num_envs], dtype=torch.long, device=self._collective_device)
            torch.distributed.all_reduce(total)
            self.total_num_envs = int(total.item())
        else:
            self.total_num_envs = env.num_envs
        if hasattr(env, "log_constants"):
            env.log_constants["Sim/total_num_envs"] = float(self.total_num_envs)
            env.log_constants["Sim/world_size"] = float(self.gpu_world_size)

    # ------------------------------------------------------------------ learning loop
    def overlap_enabled(self) -> bool:
        """Overlap needs the simulator in other processes (``WorkerVecEnv``): in-process PyBullet
        runs on the learner's own core and thread."""
        return bool(self.cfg.get("overlap_collection", False)) and getattr(self.env, "runs_in_workers", False)

    def learn(self, num_learning_iterations: int, init_at_random_ep_len: bool = False) -> None:
        """rsl-rl's collect / compute returns / update / log / save loop, with the collection done by a
        ``RolloutCollector``: sequentially (policy lag 0), or overlapped with the update (lag 1)."""
        if init_at_random_ep_len:
            self.env.episode_length_buf = torch.randint_like(
                self.env.episode_length_buf, high=int(self.env.max_episode_length))
        obs = self.env.get_observations().to(self.device)
        self.alg.train_mode()
        if self.is_distributed:
            self.alg.broadcast_parameters()
        self.logger.init_logging_writer()
        overlap = self.overlap_enabled()
        collector = RolloutCollector(self.alg, self.env, self.cfg["num_steps_per_env"], self.logger,
                                     self.cfg.get("check_for_nan", True), threaded=overlap)
        seed = torch.initial_seed()                # the action-noise streams derive from torch's seed
        start_it = self.current_learning_iteration
        total_it = start_it + num_learning_iterations
        warmup = int(self.cfg.get("critic_warmup_iterations", 0))
        if warmup < 0:
            raise ValueError(f"runner.critic_warmup_iterations must be >= 0, got {warmup}")
        self.iteration_timings = []
        ready = False                              # a rollout for this iteration is already collected
        try:
            for it in range(start_it, total_it):
                t0 = time.monotonic()
                lag = 1.0 if ready else 0.0        # this update's data: collected before the last update?
                if not ready:
                    collector.sync(self.alg)
                    collector.generator.manual_seed(_stream_seed(seed, it))
                    obs = collector.collect(obs)
                collector.swap_storage(self.alg)
                overlap_now = overlap and it + 1 < total_it
                if overlap_now:                    # rollout it+1 with the parameters before update it
                    collector.sync(self.alg)
                    collector.generator.manual_seed(_stream_seed(seed, it + 1))
                    collector.start(obs)
                t1 = time.monotonic()
                loss_dict = self.update_with_warmup(it, critic_only=it - start_it < warmup)
                t2 = time.monotonic()
                if overlap_now:
                    obs = collector.wait()
                ready = overlap_now
                t3 = time.monotonic()
                wait, learn = (t1 - t0) + (t3 - t2), t2 - t1
                self.iteration_timings.append({"wait": wait, "learn": learn, "iteration": t3 - t0,
                                               "rollout": collector.last_duration})
                self.current_learning_iteration = it
                self.logger.log(it=it, start_it=start_it, total_it=total_it, collect_time=wait, learn_time=learn,
                                loss_dict=loss_dict, learning_rate=self.alg.learning_rate,
                                action_std=self.alg.get_policy().output_std,
                                rnd_weight=self.alg.rnd.weight if self.alg.rnd else None)
                if self.logger.writer is not None:
                    w = self.logger.writer
                    w.add_scalar("Perf/learner_wait_fraction", wait / max(t3 - t0, 1e-9), it)
                    w.add_scalar("Perf/rollout_time", collector.last_duration, it)
                    w.add_scalar("Perf/policy_lag", lag, it)
                    if it % self.cfg["save_interval"] == 0:
                        self.save(os.path.join(self.logger.log_dir, f"model_{it}.pt"))
        except BaseException:
            collector.stop()
            raise
        if self.logger.writer is not None:
            self.save(os.path.join(self.logger.log_dir, f"model_{self.current_learning_iteration}.pt"))
            self.logger.stop_logging_writer()

    def update_with_warmup(self, it: int, critic_only: bool) -> dict:
        """``update_policy``; with ``critic_only`` (the run's first ``critic_warmup_iterations`` iterations) the
        actor's parameters are put back after it: the critic alone learns (Adam's moments of the actor still
        follow its gradients, so its first free steps start from this run's data)."""
        if not critic_only:
            return self.update_policy(it)
        actor = self.alg._raw_actor
        kept = {k: v.detach().clone() for k, v in actor.state_dict().items()}
        loss_dict = self.update_policy(it)
        actor.load_state_dict(kept)
        loss_dict["critic_warmup"] = 1.0
        return loss_dict

    def update_policy(self, it: int) -> dict:
        """The learning step of iteration ``it`` on the rollout in ``self.alg.storage``: PPO's update
        (a subclass adds to it: ``kickstart.KickstartRunner``).  Returns the losses to log."""
        return self.alg.update()

    def _configure_multi_gpu(self) -> None:
        """rsl-rl's multi-GPU set-up, opened to CPUs: gloo for CPU devices, nccl for CUDA."""
        self.gpu_world_size = int(os.getenv("WORLD_SIZE", "1"))
        self.is_distributed = self.gpu_world_size > 1
        self._collective_device = "cpu"
        if not self.is_distributed:
            self.gpu_local_rank = self.gpu_global_rank = 0
            self.cfg["multi_gpu"] = None
            return
        self.gpu_local_rank = int(os.getenv("LOCAL_RANK", "0"))
        self.gpu_global_rank = int(os.getenv("RANK", "0"))
        if not 0 <= self.gpu_global_rank < self.gpu_world_size:
            raise ValueError(f"RANK {self.gpu_global_rank} is outside WORLD_SIZE {self.gpu_world_size}")
        self.cfg["multi_gpu"] = {"global_rank": self.gpu_global_rank, "local_rank": self.gpu_local_rank,
                                 "world_size": self.gpu_world_size}
        cuda = str(self.device).startswith("cuda")
        if cuda and self.device != f"cuda:{self.gpu_local_rank}":
            raise ValueError(f"device {self.device!r} does not match cuda:{self.gpu_local_rank} of LOCAL_RANK")
        if not torch.distributed.is_initialized():
            torch.distributed.init_process_group(backend="nccl" if cuda else "gloo",
                                                 rank=self.gpu_global_rank, world_size=self.gpu_world_size)
        if cuda:
            torch.cuda.set_device(self.gpu_local_rank)
            self._collective_device = self.device

    def save(self, path: str, infos: dict | None = None) -> None:
        saved = self.alg.save()
        saved["iter"] = self.current_learning_iteration
        infos = dict(infos or {})
        cur = getattr(self.env, "curriculum", None)
        if cur is not None:
            infos["curriculum"] = cur.state_dict()
        for kind in SURVIVAL_SCHEDULES:
            schedule = getattr(self.env, kind.env_attr, None)
            if schedule is not None:
                infos[kind.env_attr] = schedule.state_dict()
        saved["infos"] = infos
        tmp = f"{path}.tmp"
        torch.save(saved, tmp)
        os.replace(tmp, path)                  # atomic on POSIX: the old file or the new one, never half
        self.logger.save_model(path, self.current_learning_iteration)

    def load(self, path: str, load_cfg: dict | None = None, strict: bool = True, map_location: str | None = None):
        loaded = read_checkpoint(path, map_location or self.device)
        for key, model in (("actor_state_dict", self.alg._raw_actor), ("critic_state_dict", self.alg._raw_critic)):
            check_state_dict(model.state_dict(), loaded[key], f"{path} ({key[:-11]})")
        if "optimizer_state_dict" not in loaded:        # a shipped policy without it (ship_policy.py --no_optimizer)
            load_cfg = dict(load_cfg or {"actor": True, "critic": True, "optimizer": True, "iteration": True, "rnd": True})
            load_cfg["optimizer"] = False               # Adam starts afresh
        load_iteration = self.alg.load(loaded, load_cfg, strict)
        if self.alg.schedule != "adaptive":
            # rsl-rl restores the checkpoint's learning rate with the optimizer; a fixed schedule
            # means the configured rate (a run resumed with a new rate gets it)
            lr = float(self.cfg["algorithm"]["learning_rate"])
            self.alg.learning_rate = lr
            for group in self.alg.optimizer.param_groups:
                group["lr"] = lr
        if load_iteration:
            # the checkpoint holds the state after iteration ``iter``: continue with the next one
            # (OnPolicyRunner would run iteration ``iter`` a second time)
            self.current_learning_iteration = loaded["iter"] + 1
        infos = loaded.get("infos") or {}
        cur = getattr(self.env, "curriculum", None)
        if cur is not None and "curriculum" in infos:
            cur.load_state_dict(infos["curriculum"])
        for kind in SURVIVAL_SCHEDULES:
            schedule = getattr(self.env, kind.env_attr, None)
            if schedule is not None and kind.env_attr in infos:
                schedule.load_state_dict(infos[kind.env_attr])
                setattr(self.env, kind.drives, schedule.value)   # resets from now on (workers: published each step)
        return infos


def read_checkpoint(path: str, map_location: str = "cpu") -> dict:
    """The dict of an rsl-rl PPO checkpoint file, with its actor's and critic's state dicts; a missing,
    unreadable (truncated, foreign) or non-PPO file is a ``CheckpointError`` naming it."""
    if not os.path.isfile(path):
        raise CheckpointError(f"checkpoint not found: {path}")
    try:
        loaded = torch.load(path, weights_only=False, map_location=map_location)
    except Exception as e:  # a truncated or foreign file
        raise CheckpointError(f"cannot read checkpoint {path}: {e}") from None
    for key in ("actor_state_dict", "critic_state_dict"):
        if not isinstance(loaded, dict) or key not in loaded:
            raise CheckpointError(f"{path} has no {key}: not an rsl-rl PPO checkpoint")
    return loaded


def _stream_seed(seed: int, it: int) -> int:
    """The action-noise seed of the rollout of iteration ``it``: a function of the run's seed and the
    iteration only, so a resumed run draws what the uninterrupted run would have drawn."""
    return int(np.random.SeedSequence([seed % 2**63, it]).generate_state(1, np.uint64)[0] % 2**63)


def check_state_dict(expected: dict, got: dict, where: str) -> None:
    missing = [k for k in expected if k not in got]
    unexpected = [k for k in got if k not in expected]
    shapes = [f"{k}: checkpoint {tuple(got[k].shape)} vs network {tuple(v.shape)}"
              for k, v in expected.items() if k in got and tuple(got[k].shape) != tuple(v.shape)]
    if missing or unexpected or shapes:
        parts = []
        if shapes:
            parts.append("shape mismatch " + "; ".join(shapes[:5]))
        if missing:
            parts.append(f"missing {missing[:5]}")
        if unexpected:
            parts.append(f"unexpected {unexpected[:5]}")
        raise CheckpointError(f"checkpoint {where} does not match the network (another task or config?): "
                              + "; ".join(parts))


def find_checkpoint(log_root: str, task: str, load_run: str | None = None, checkpoint: int | None = None) -> str:
    """legged_gym's resume rule: the newest run of the task (or ``load_run``), its last checkpoint (or ``checkpoint``)."""
    task_dir = os.path.join(log_root, task)
    runs = sorted(d for d in os.listdir(task_dir) if os.path.isdir(os.path.join(task_dir, d))) \
        if os.path.isdir(task_dir) else []
    if load_run is None:
        runs = [r for r in runs if glob.glob(os.path.join(task_dir, r, "model_*.pt"))]
        if not runs:
            raise CheckpointError(f"no run with checkpoints under {task_dir}")
        run = runs[-1]
    else:
        run = load_run
        if run not in runs:
            raise CheckpointError(f"run {load_run!r} not found under {task_dir}; runs: {runs[-10:]}")
    ckpts = {int(m.group(1)): p for p in glob.glob(os.path.join(task_dir, run, "model_*.pt"))
             if (m := re.search(r"model_(\d+)\.pt$", p))}
    if not ckpts:
        raise CheckpointError(f"run {run} has no checkpoints")
    if checkpoint is None:
        return ckpts[max(ckpts)]
    if checkpoint not in ckpts:
        raise CheckpointError(f"checkpoint {checkpoint} not in run {run}; available: {sorted(ckpts)}")
    return ckpts[checkpoint]


def quiet_runner(env, train_cfg: dict, device: str = "cpu") -> "PaplRunner":
    """A ``PaplRunner`` without a log directory, built without rsl-rl's printout of the networks
    (for loading a policy to ride, evaluate or teach, where stdout carries a result)."""
    import contextlib
    import io
    with contextlib.redirect_stdout(io.StringIO()):
        return PaplRunner(env, train_cfg, log_dir=None, device=device)


def loaded_runner(env, cfg, checkpoint: str, device: str = "cpu") -> "PaplRunner":
    """A ``quiet_runner`` with the task's networks (``cfg.runner``) and ``checkpoint`` loaded into them:
    the policy that rides, is probed, evaluated or teaches.  A file that does not match the network is a
    ``CheckpointError`` naming the mismatch; the caller owns ``env`` (and closes it)."""
    from papl.tasks import train_cfg
    runner = quiet_runner(env, train_cfg(cfg), device)
    runner.load(checkpoint)
    return runner


def policy_config(path: str, overrides: dict | None = None, default_task: str = "papl"):
    """A policy named on the command line and the config it was trained with: the checkpoint
    (``resolve_policy``), the task its ``config.yaml`` stores (``default_task`` where it stores none), and
    that task's config with the stored keys and then ``overrides`` (dotted keys) set.  Returns
    ``(checkpoint, task, cfg)``; an unknown key is a ``ConfigError``, a missing file a ``CheckpointError``."""
    from papl.config import set_by_path
    from papl.tasks import run_task_config
    ckpt, saved = resolve_policy(path)
    task, cfg = run_task_config(saved, default_task)
    for key, value in (overrides or {}).items():
        set_by_path(cfg, key, value)
    return ckpt, task, cfg


def resolve_policy(path: str) -> tuple[str, dict]:
    """A policy given on the command line: a run folder (its newest ``model_N.pt``), a ``model_N.pt``
    file, or a shipped policy folder (``resources/policies/<name>/`` with ``model.pt``).  Returns the
    checkpoint file and the config stored beside it (``config.yaml``, with its ``task`` key; ``{}``
    when there is none)."""
    import yaml
    if os.path.isdir(path):
        shipped = os.path.join(path, "model.pt")
        if os.path.isfile(shipped):
            ckpt = shipped
        else:
            found = {int(m.group(1)): p for p in glob.glob(os.path.join(path, "model_*.pt"))
                     if (m := re.search(r"model_(\d+)\.pt$", p))}
            if not found:
                raise CheckpointError(f"{path} holds neither model.pt nor model_N.pt checkpoints")
            ckpt = found[max(found)]
    elif os.path.isfile(path):
        ckpt = path
    else:
        raise CheckpointError(f"checkpoint not found: {path}")
    cfg_path = os.path.join(os.path.dirname(os.path.abspath(ckpt)), "config.yaml")
    saved = {}
    if os.path.isfile(cfg_path):
        with open(cfg_path) as fh:
            saved = yaml.safe_load(fh) or {}
        if not isinstance(saved, dict):
            raise CheckpointError(f"{cfg_path} is not a mapping")
    return ckpt, saved
