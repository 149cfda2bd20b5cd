"""Simulator workers: the environments split across K processes, one PyBullet world each.

``WorkerVecEnv`` has ``SkateEnv``'s ``VecEnv`` interface.  Worker i runs a ``SkateEnv`` on a
contiguous slice of the environments (their global indices fix each one's random stream and
grid place, so results do not depend on K).  Per policy step the main process writes the
actions and the curriculum grid into shared memory and sends each worker one short message; the
worker steps its environments and writes observations (one block, one contiguous segment per
group), rewards, dones and its episode statistics (a fixed vector of log keys) back into shared
memory.  Only the rare curriculum events and the step's duration are pickled.  The command
curriculum's grid lives here, in the main process: workers sample from the grid as it was when
the step began and report their successful commands, which grow it at the end of the step (as
``SkateEnv`` does in-process).

A worker that raises, dies or does not answer within ``env.worker_timeout_s`` is an error
naming the worker and its environments; every worker is then shut down (no orphans).
"""
from __future__ import annotations

import atexit
import multiprocessing as mp
import os
import time
import traceback
from multiprocessing import shared_memory

import numpy as np
import torch
from tensordict import TensorDict

try:
    from rsl_rl.env import VecEnv
except ImportError:  # pragma: no cover
    VecEnv = object

from papl.envs.curriculum import GridCurriculum, build_survival_schedules, record_survival
from papl.envs.skate_env import check_actions, episode_steps


# the log keys the workers report (summed or averaged over them); the Curriculum/ keys come from the main process
MERGED_LOG_PREFIXES = ("Episode_Reward/", "Episode_Skill/", "Episode_Termination/", "Episode_Falls/", "Sim/",
                       "DomainRand/")
MEAN_LOG_PREFIXES = ("Episode_Reward/", "Episode_Skill/")    # merged as episode means (the others: summed counts)


class WorkerError(RuntimeError):
    """A simulator worker raised, died or hung."""


def cores_per_rank(ranks_on_machine: int = 1) -> int:
    """This rank's share of the machine's cores (torchrun ranks on one machine share them)."""
    return max(1, (os.cpu_count() or 1) // max(1, ranks_on_machine))


def default_num_workers(num_envs: int, ranks_on_machine: int = 1) -> int:
    """One worker per core, less one for the learner, at least one, at most one per environment."""
    cores = cores_per_rank(ranks_on_machine)
    return min(max(1, cores - 1), num_envs)


def learner_threads(num_workers: int, ranks_on_machine: int = 1, overlapped: bool = True) -> int:
    """torch intra-op threads for the learner.  Overlapped with collection, the learner runs
    while the workers simulate: it gets the cores they leave, at least one.  Otherwise the
    workers sleep while it learns, and it gets every core of its rank.  Measured on two cores,
    one worker (docs/scaling.md): overlapped, one thread beats two (0.92 s against 1.15 s an
    iteration); sequential, two beat one (1.52 s against 1.76 s)."""
    cores = cores_per_rank(ranks_on_machine)
    if not overlapped or num_workers < 1:
        return cores
    return max(1, cores - int(num_workers))


def _shm_array(shm: shared_memory.SharedMemory, shape, dtype) -> np.ndarray:
    return np.ndarray(shape, dtype=dtype, buffer=shm.buf)


def _worker_main(index: int, cfg_dict: dict, env_ids: list, conn, parent_pid: int) -> None:
    """A worker process: build the environments, attach to shared memory, serve steps."""
    shms = []
    try:
        torch.set_num_threads(1)
        from papl.config import _wrap
        from papl.envs.registry import env_class
        cfg = _wrap(cfg_dict)
        env = env_class(cfg)(cfg, env_ids=env_ids, device="cpu")
        env.apply_curriculum_each_step = False
        log_keys = [k for k in env._episode_log(np.arange(env.num_envs)) if k.startswith(MERGED_LOG_PREFIXES)]
        log_keys += [k for k in env.skill_log_keys if k not in log_keys]     # reported only when an episode had the mode
        conn.send(("ready", {k: int(v.shape[1]) for k, v in env.obs.items()}, log_keys))
        _, names, layout, offsets = conn.recv()
        arrays = {}
        for key, (shape, dtype) in layout.items():
            shm = shared_memory.SharedMemory(name=names[key])
            shms.append(shm)
            arrays[key] = _shm_array(shm, shape, dtype)
        lo, hi = env_ids[0], env_ids[-1] + 1
        n_all = layout["rew"][0][0]
        obs_views = {g: arrays["obs"][o:o + n_all * d].reshape(n_all, d)[lo:hi] for g, (o, d) in offsets.items()}
        log_row = arrays["log"][index]
        log_index = {k: i for i, k in enumerate(log_keys)}

        def publish(obs, rew=None, done=None, time_outs=None, log=None):
            for g, v in obs.items():
                obs_views[g][...] = v.numpy()
            if rew is not None:
                arrays["rew"][lo:hi] = rew.numpy()
                arrays["done"][lo:hi] = done.numpy()
                arrays["time_outs"][lo:hi] = time_outs.numpy()
                log_row[:] = np.nan                  # a key this step did not report stays NaN
                for k, v in log.items():
                    i = log_index.get(k)
                    if i is not None:
                        log_row[i] = v
                    elif k.startswith(MERGED_LOG_PREFIXES):     # would be lost: never silently
                        raise KeyError(f"log key {k!r} was not among the keys announced at start-up")
                arrays["ended"][index] = int(done.sum())
            arrays["episode_length"][lo:hi] = env.episode_length_buf.numpy()

        def read_grid():
            if env.curriculum is not None:
                env.curriculum.active[...] = arrays["grid"]
            env.bushing_scale = float(arrays["bushing_scale"][0])     # the main process owns the curricula
            env.test_share = float(arrays["test_share"][0])

        publish(env.obs)
        conn.send(("attached",))
        while True:
            if not conn.poll(1.0):
                if os.getppid() != parent_pid:      # the main process is gone: do not linger
                    return
                continue
            msg = conn.recv()
            cmd = msg[0]
            if cmd == "step":
                read_grid()
                t = time.perf_counter()
                obs, rew, done, extras = env.step(torch.from_numpy(arrays["actions"][lo:hi].copy()))
                publish(obs, rew, done, extras["time_outs"], extras["log"])
                conn.send(("stepped", env.curriculum_events or None, time.perf_counter() - t,
                           env.ended_survival.tolist() if len(env.ended_survival) else None))
                env.curriculum_events = []
            elif cmd == "set_episode_length":
                env.episode_length_buf[:] = torch.from_numpy(arrays["episode_length"][lo:hi].copy())
                conn.send(("ok",))
            elif cmd == "reset":
                read_grid()
                obs, _ = env.reset()
                publish(obs)
                conn.send(("ok",))
            elif cmd == "_raise":                    # tests: a worker whose simulation raises
                raise RuntimeError("requested failure")
            elif cmd == "_hang":                     # tests: a worker that stops answering
                time.sleep(msg[1])
            elif cmd == "close":
                env.close()
                conn.send(("closed",))
                return
    except (EOFError, BrokenPipeError, KeyboardInterrupt):
        return
    except Exception:
        try:
            conn.send(("error", traceback.format_exc()))
        except Exception:
            pass
    finally:
        for shm in shms:
            shm.close()


class WorkerVecEnv(VecEnv):
    num_actions = 12
    runs_in_workers = True        # PaplRunner may overlap collection with its update (other processes step)

    def __init__(self, cfg, num_workers: int, device: str | None = None):
        n = int(cfg.env.num_envs)
        if num_workers < 1:
            raise ValueError(f"num_workers must be >= 1 for WorkerVecEnv, got {num_workers}")
        k = min(int(num_workers), n)
        self.cfg, self.num_envs = cfg, n
        self.device = torch.device(device or cfg.env.device)
        self.max_episode_length = episode_steps(cfg)
        self.timeout = float(cfg.env.worker_timeout_s)
        self.slices = [s.tolist() for s in np.array_split(np.arange(n), k)]
        self.log_constants: dict = {}
        self.curriculum = GridCurriculum.from_config(cfg.commands)
        build_survival_schedules(self, cfg.domain_rand, cfg.sim.dt * cfg.sim.substeps)   # as SkateEnv's
        ctx = mp.get_context("spawn")
        self.procs, self.conns, self._shms = [], [], {}
        self._closed = False
        atexit.register(self.close)
        cfg_dict = cfg.to_dict()
        try:
            for i, ids in enumerate(self.slices):
                parent, child = ctx.Pipe()
                p = ctx.Process(target=_worker_main, args=(i, cfg_dict, ids, child, os.getpid()), daemon=True,
                                name=f"papl-sim-{i}")
                p.start()
                child.close()
                self.procs.append(p)
                self.conns.append(parent)
            dims = None
            for i in range(k):
                msg = self._recv(i, timeout=max(self.timeout, 120.0))    # start-up imports torch
                dims, self.log_keys = msg[1], msg[2]
            self.obs_offsets, total = {}, 0
            for g, d in dims.items():                # group-major: each group a contiguous (n, d) segment
                self.obs_offsets[g] = (total, d)
                total += n * d
            grid = (1, 1) if self.curriculum is None else self.curriculum.active.shape
            layout = {"actions": ((n, 12), np.float32), "rew": ((n,), np.float32), "done": ((n,), np.bool_),
                      "time_outs": ((n,), np.bool_), "episode_length": ((n,), np.int64),
                      "obs": ((total,), np.float32), "grid": (grid, np.bool_), "bushing_scale": ((1,), np.float64),
                      "test_share": ((1,), np.float64),
                      "log": ((k, max(1, len(self.log_keys))), np.float64), "ended": ((k,), np.int64)}
            self.arrays, names = {}, {}
            for key, (shape, dtype) in layout.items():
                size = max(1, int(np.prod(shape)) * np.dtype(dtype).itemsize)
                shm = shared_memory.SharedMemory(create=True, size=size)
                self._shms[key] = shm
                names[key] = shm.name
                self.arrays[key] = _shm_array(shm, shape, dtype)
                self.arrays[key][...] = 0
            self.arrays["bushing_scale"][0] = self.bushing_scale
            self.arrays["test_share"][0] = self.test_share
            for c in self.conns:
                c.send(("attach", names, layout, self.obs_offsets))
            for i in range(k):
                self._recv(i)
        except BaseException:
            self.close()
            raise
        self._log_names = np.array(self.log_keys, dtype=object)
        self._reward_keys = np.array([k.startswith(MEAN_LOG_PREFIXES) for k in self.log_keys], bool)
        self.obs = self._obs()
        self.extras: dict = {}

    # ------------------------------------------------------------------ plumbing
    def _who(self, i: int) -> str:
        ids = self.slices[i]
        return f"simulator worker {i} (environments {ids[0]}..{ids[-1]}, pid {self.procs[i].pid})"

    def _recv(self, i: int, timeout: float | None = None):
        timeout = self.timeout if timeout is None else timeout
        start = time.monotonic()
        conn, proc = self.conns[i], self.procs[i]
        while True:
            try:
                ready = conn.poll(0.05)
            except (EOFError, OSError):
                ready = False
            if ready:
                try:
                    msg = conn.recv()
                except (EOFError, OSError):
                    msg = None
                if msg is None:
                    err = WorkerError(f"{self._who(i)} closed its pipe (exit code {proc.exitcode})")
                elif msg[0] == "error":
                    err = WorkerError(f"{self._who(i)} raised:\n{msg[1]}")
                else:
                    return msg
            elif not proc.is_alive():
                err = WorkerError(f"{self._who(i)} died (exit code {proc.exitcode})")
            elif time.monotonic() - start > timeout:
                err = WorkerError(f"{self._who(i)} did not answer within {timeout:.0f} s (hung)")
            else:
                continue
            self.close()
            raise err

    def _broadcast(self, msg) -> list:
        for i, c in enumerate(self.conns):
            try:
                c.send(msg)
            except (BrokenPipeError, OSError):
                self._recv(i)                    # raises the worker's own error
        return [self._recv(i) for i in range(len(self.conns))]

    def _obs(self) -> TensorDict:
        """One copy of the whole observation block (the shared memory is overwritten by the next
        step, and rsl-rl stores the observations only after it), then a view per group."""
        n = self.num_envs
        block = torch.from_numpy(self.arrays["obs"].copy()).to(self.device)
        return TensorDict({g: block[o:o + n * d].view(n, d) for g, (o, d) in self.obs_offsets.items()},
                          batch_size=[n], device=self.device)

    def _publish_grid(self) -> None:
        if self.curriculum is not None:
            self.arrays["grid"][...] = self.curriculum.active
        if self.stiffness is not None:
            self.bushing_scale = self.stiffness.scale
        self.arrays["bushing_scale"][0] = self.bushing_scale
        if self.test_column is not None:
            self.test_share = self.test_column.share
        self.arrays["test_share"][0] = self.test_share

    # ------------------------------------------------------------------ VecEnv
    def get_observations(self) -> TensorDict:
        return self.obs

    def reset(self):
        self._publish_grid()
        self._broadcast(("reset",))
        self.obs = self._obs()
        return self.obs, self.extras

    def step(self, actions: torch.Tensor):
        if self._closed:
            raise WorkerError("the simulator workers are shut down")
        self.arrays["actions"][...] = check_actions(actions, self.num_envs, self.num_actions, np.float32)
        self._publish_grid()
        replies = self._broadcast(("step",))
        self.worker_step_s = np.array([r[2] for r in replies])     # each worker's own step time (diagnostics)
        log = self._merge_logs()
        if self.curriculum is not None:
            for r in replies:
                for cmds in r[1] or ():
                    self.curriculum.update(cmds, np.ones(len(cmds), bool))
            log["Curriculum/coverage"] = self.curriculum.coverage
        log["Curriculum/bushing_scale"] = float(self.bushing_scale)    # the values this step ran with
        log["Curriculum/test_share"] = float(self.test_share)
        survived = [x for r in replies if r[3] for x in r[3]]
        if survived:
            record_survival(self, survived)                          # published to the workers next step
        log.update(self.log_constants)
        self.obs = self._obs()
        t = lambda key, dt: torch.from_numpy(self.arrays[key].copy()).to(self.device, dt)
        self.extras = {"time_outs": t("time_outs", torch.bool), "log": log}
        return self.obs, t("rew", torch.float32), t("done", torch.bool), self.extras

    def _merge_logs(self) -> dict:
        """The workers' log vectors merged: episode means weighted by the episodes that ended in
        each worker (workers where none ended do not count), counts summed; a key no worker
        reported this step is left out (as SkateEnv leaves it out)."""
        rows, ended = self.arrays["log"], self.arrays["ended"].astype(float)
        present = ~np.isnan(rows)
        w = np.where(present & (ended[:, None] > 0), ended[:, None], 0.0)
        wsum = w.sum(0)
        with np.errstate(invalid="ignore", divide="ignore"):
            means = (np.where(w > 0, rows, 0.0) * w).sum(0) / wsum
        sums = np.where(present, rows, 0.0).sum(0)
        values = np.where(self._reward_keys, means, sums)
        keep = np.where(self._reward_keys, wsum > 0, present.any(0))
        return dict(zip(self._log_names[keep].tolist(), values[keep].tolist()))

    @property
    def episode_length_buf(self) -> torch.Tensor:
        return torch.from_numpy(self.arrays["episode_length"].copy())

    @episode_length_buf.setter
    def episode_length_buf(self, value) -> None:
        self.arrays["episode_length"][...] = torch.as_tensor(value).cpu().numpy()
        self._broadcast(("set_episode_length",))

    def close(self) -> None:
        if getattr(self, "_closed", True):
            return
        self._closed = True
        for c, p in zip(self.conns, self.procs):
            if p.is_alive():
                try:
                    c.send(("close",))
                except (BrokenPipeError, OSError):
                    pass
        deadline = time.monotonic() + 3.0
        for p in self.procs:
            p.join(max(0.0, deadline - time.monotonic()))
            if p.is_alive():
                p.kill()
                p.join(1.0)
        for c in self.conns:
            c.close()
        for shm in self._shms.values():
            try:
                shm.close()
                shm.unlink()
            except FileNotFoundError:
                pass
        self._shms = {}

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass


def make_env(cfg, num_workers: int | None = None, device: str | None = None):
    """The task's environment (``env.class_name``, SkateEnv by default) in-process (K = 0) or split
    across K simulator workers (``env.num_workers``)."""
    from papl.envs.registry import env_class
    cls = env_class(cfg)
    k = cfg.env.num_workers if num_workers is None else num_workers
    if k == 0:
        return cls(cfg, device=device)
    return WorkerVecEnv(cfg, k, device=device)
