"""``DaggerRunner``: the second stage of PAPL (Sec. IV-B, Eq. 3), the estimators by DAgger.

The teacher is a trained actor (a PPO checkpoint of a papl task), frozen.  Every iteration:

1. Roll out ``distill.num_steps_per_env`` steps in every environment.  A ``distill.teacher_envs``
   share of the environments is always acted by the teacher (its return and episode length are
   the reference).  In the others each step is acted by the teacher with probability
   beta = max(0, 1 - it / distill.beta_iterations) (the teacher's own, privileged inputs), else by
   the student (the frozen teacher backbone fed with the estimates, ``StudentPolicy``): DAgger's
   mixture, pure student from iteration ``beta_iterations`` on.
2. Label every step of the student environments with the teacher's z_per = e_scan(x_scan),
   x_ext, and z_int = e_enc(x_int), and append (o^10, o_cam^5, labels) to the aggregated dataset D,
   a ring buffer of the newest ``distill.buffer_size`` samples (masks stored as packed bits).
3. ``distill.num_updates`` Adam steps on mini-batches of D minimising Eq. (3):
   E_D[ ||z_per - z_per_hat||^2 + ||x_ext - x_ext_hat||^2 + ||z_int - z_int_hat||^2 ].

Masks come from the belly camera's fast path (``SkateEnv.deck_masks``) with the training
augmentation of Fig. 2 (``camera.augment``) applied as they enter the history, so rollouts and
dataset both see perturbed masks.  The camera needs the PyBullet world, so distillation runs the
environments in-process.  Tensorboard: ``Loss/z_per``, ``Loss/x_ext``, ``Loss/z_int``,
``Loss/dagger``, ``Student/*`` and ``Teacher/*`` return and episode length, ``DAgger/beta``,
``DAgger/dataset_size``.  Checkpoints (atomic, like ``PaplRunner``'s) hold the student (its frozen
teacher parts included), the teacher actor, the optimizer and the iteration; the dataset is not
kept, so a resumed run aggregates a new one.
"""
from __future__ import annotations

import os
import time

import numpy as np
import torch

from papl.modules.estimators import StudentPolicy
from papl.runners.episodes import EpisodeTally
from papl.runners.papl_runner import CheckpointError, check_state_dict, quiet_runner
from papl.sensors.belly_camera import augment


class DaggerDataset:
    """The aggregated dataset D: a ring buffer of (o^10, packed o_cam^5, labels)."""

    def __init__(self, capacity: int, obs_shape, mask_shape, label_dims: dict):
        self.capacity, self.size, self.head = int(capacity), 0, 0
        self.mask_shape = tuple(mask_shape)
        self.mask_bytes = int(np.prod(mask_shape)) // 8 + (int(np.prod(mask_shape)) % 8 > 0)
        self.obs = np.zeros((self.capacity,) + tuple(obs_shape), np.float32)
        self.masks = np.zeros((self.capacity, self.mask_bytes), np.uint8)
        self.labels = {k: np.zeros((self.capacity, d), np.float32) for k, d in label_dims.items()}

    def add(self, obs_hist: np.ndarray, masks: np.ndarray, labels: dict) -> None:
        n = len(obs_hist)
        if n == 0:
            return
        idx = (self.head + np.arange(n)) % self.capacity
        self.obs[idx] = obs_hist
        self.masks[idx] = np.packbits(masks.reshape(n, -1), axis=1)
        for k, v in labels.items():
            self.labels[k][idx] = v
        self.head = int((self.head + n) % self.capacity)
        self.size = int(min(self.capacity, self.size + n))

    def sample(self, batch: int, rng: np.random.Generator):
        i = rng.integers(0, self.size, size=min(batch, self.size))
        m = np.unpackbits(self.masks[i], axis=1, count=int(np.prod(self.mask_shape))).reshape((len(i),) + self.mask_shape)
        return (torch.from_numpy(self.obs[i]), torch.from_numpy(m),
                {k: torch.from_numpy(v[i]) for k, v in self.labels.items()})


def eq3_loss(est: dict, labels: dict) -> tuple[torch.Tensor, dict]:
    """Eq. (3): the sum over the estimators of the batch mean of the squared L2 error."""
    parts = {k: ((est[k] - labels[k]) ** 2).sum(-1).mean() for k in est}
    return sum(parts.values()), {k: float(v.detach()) for k, v in parts.items()}


class DaggerRunner:
    def __init__(self, env, cfg, teacher_path: str | None, log_dir: str | None = None, device: str = "cpu",
                 teacher_state: dict | None = None):
        """``teacher_path``: the teacher's PPO checkpoint; or ``teacher_state`` (an actor state dict, as a
        student checkpoint stores it).  Either must match the task's actor network (CheckpointError)."""
        from papl.tasks import train_cfg
        self.env, self.cfg, self.device, self.log_dir = env, cfg, torch.device(device), log_dir
        d = cfg.distill
        self.d = d
        self._teacher_runner = quiet_runner(env, train_cfg(cfg), device)
        if teacher_state is not None:
            check_state_dict(self._teacher_runner.alg._raw_actor.state_dict(), teacher_state, "teacher (stored)")
            self._teacher_runner.alg._raw_actor.load_state_dict(teacher_state)
        elif teacher_path is not None:
            self._teacher_runner.load(teacher_path)
        else:
            raise CheckpointError("distillation needs a teacher: --teacher PATH")
        self.teacher_path = teacher_path
        self.teacher = self._teacher_runner.alg.get_policy()
        self.teacher.eval()
        for p in self.teacher.parameters():
            p.requires_grad_(False)
        self.teacher_act = self._teacher_runner.get_inference_policy(device)
        self.student = StudentPolicy(self.teacher, d, cfg.camera, obs_dim=int(env.get_observations()["o"].shape[1]))
        self.student.to(self.device)
        self.optimizer = torch.optim.Adam(self.student.estimator_parameters(), lr=float(d.learning_rate))
        self.rng = np.random.default_rng(int(cfg.env.seed) + 7919)
        n = env.num_envs
        self.n_teacher = int(round(float(d.teacher_envs) * n))
        self.teacher_env = np.zeros(n, bool)
        self.teacher_env[n - self.n_teacher:] = True
        labels = {}
        if self.student.has_per:
            labels["z_per"] = self.student.z_per_dim
        if self.student.has_ext:
            labels["x_ext"] = self.student.group_dims[self.student.groups.index("x_ext")]
        if self.student.has_int:
            labels["z_int"] = self.student.z_int_dim
        self.label_dims = labels
        H, W = int(cfg.camera.height), int(cfg.camera.width)
        self.dataset = DaggerDataset(int(d.buffer_size), (int(d.obs_history), self.student.obs_dim),
                                     (int(d.mask_history), H, W), labels)
        self.current_iteration = 0
        self.reset_histories(np.arange(n))
        self.writer = None

    # ------------------------------------------------------------------ histories
    def _augment(self, masks: np.ndarray) -> np.ndarray:
        a = self.cfg.camera.augment
        return augment(masks, self.rng, float(a.p_noise), float(a.noise_density), float(a.p_blank))

    def reset_histories(self, ids: np.ndarray) -> None:
        """After a reset the window holds the first observation and mask, repeated."""
        obs = self.env.get_observations()["o"].cpu().numpy()
        masks = self._augment(self.env.deck_masks())
        d = self.d
        if not hasattr(self, "obs_hist"):
            n = self.env.num_envs
            self.obs_hist = np.zeros((n, int(d.obs_history), obs.shape[1]), np.float32)
            self.mask_hist = np.zeros((n, int(d.mask_history)) + masks.shape[1:], np.uint8)
        self.obs_hist[ids] = obs[ids, None]
        self.mask_hist[ids] = masks[ids, None]

    def observe(self, obs_o: np.ndarray, done: np.ndarray) -> None:
        """After an environment step: the new o and the new (augmented) belly-camera mask enter the
        windows; environments that were reset start theirs over."""
        self._push_histories(obs_o, self._augment(self.env.deck_masks()), done)

    def _push_histories(self, obs: np.ndarray, masks: np.ndarray, done: np.ndarray) -> None:
        self.obs_hist = np.roll(self.obs_hist, -1, axis=1); self.obs_hist[:, -1] = obs
        self.mask_hist = np.roll(self.mask_hist, -1, axis=1); self.mask_hist[:, -1] = masks
        ids = np.nonzero(done)[0]
        if len(ids):
            self.obs_hist[ids] = obs[ids, None]
            self.mask_hist[ids] = masks[ids, None]

    # ------------------------------------------------------------------ labels
    @torch.no_grad()
    def teacher_labels(self, obs) -> dict:
        out = {}
        a = self.teacher
        if self.student.has_per:
            out["z_per"] = a.encoders["x_scan"](obs["x_scan"]).cpu().numpy()
        if self.student.has_ext:
            out["x_ext"] = obs["x_ext"].cpu().numpy()
        if self.student.has_int:
            out["z_int"] = a.encoders["x_int"](obs["x_int"]).cpu().numpy()
        return out

    # ------------------------------------------------------------------ loop
    def beta(self, it: int) -> float:
        b = int(self.d.beta_iterations)
        return 0.0 if b <= 0 else max(0.0, 1.0 - it / b)

    def learn(self, num_iterations: int) -> None:
        if self.log_dir is not None and self.writer is None:
            from torch.utils.tensorboard import SummaryWriter
            self.writer = SummaryWriter(self.log_dir)
        env, n = self.env, self.env.num_envs
        tally = EpisodeTally(n)
        start = self.current_iteration
        for it in range(start, start + num_iterations):
            t0 = time.monotonic()
            beta = self.beta(it)
            tally.clear()
            obs = env.get_observations()
            for _ in range(int(self.d.num_steps_per_env)):
                oh = torch.from_numpy(self.obs_hist).to(self.device)
                mh = torch.from_numpy(self.mask_hist).to(self.device)
                with torch.no_grad():
                    a_student = self.student(oh, mh)
                    a_teacher = self.teacher_act(obs)
                use_teacher = self.teacher_env | (self.rng.random(n) < beta)
                actions = torch.where(torch.from_numpy(use_teacher)[:, None].to(self.device), a_teacher, a_student)
                labels = self.teacher_labels(obs)
                learn_from = ~self.teacher_env
                self.dataset.add(self.obs_hist[learn_from], self.mask_hist[learn_from],
                                 {k: v[learn_from] for k, v in labels.items()})
                obs, rew, done, _ = env.step(actions)
                tally.record(rew, done)
                self.observe(obs["o"].cpu().numpy(), done.cpu().numpy())
            t1 = time.monotonic()
            losses = self.update()
            t2 = time.monotonic()
            self.current_iteration = it
            ended = {"student": tally.episodes(~self.teacher_env), "teacher": tally.episodes(self.teacher_env)}
            self._log(it, beta, losses, ended, t1 - t0, t2 - t1)
            if self.log_dir is not None and (it % int(self.d.save_interval) == 0 or it == start + num_iterations - 1):
                self.save(os.path.join(self.log_dir, f"model_{it}.pt"))
        if self.writer is not None:
            self.writer.flush()

    def update(self) -> dict:
        sums, steps = {}, 0
        if self.dataset.size == 0:
            return {}
        self.student.train()
        for _ in range(int(self.d.num_updates)):
            oh, mh, lab = self.dataset.sample(int(self.d.batch_size), self.rng)
            est = self.student.estimate(oh.to(self.device), mh.to(self.device))
            loss, parts = eq3_loss(est, {k: v.to(self.device) for k, v in lab.items()})
            self.optimizer.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(self.student.estimator_parameters(), 1.0)
            self.optimizer.step()
            for k, v in parts.items():
                sums[k] = sums.get(k, 0.0) + v
            sums["dagger"] = sums.get("dagger", 0.0) + float(loss.detach())
            steps += 1
        self.student.eval()
        return {k: v / steps for k, v in sums.items()}

    def _log(self, it, beta, losses, ended, t_collect, t_learn) -> None:
        line = [f"it {it}", f"beta {beta:.2f}", f"D {self.dataset.size}"]
        scalars = {"DAgger/beta": beta, "DAgger/dataset_size": self.dataset.size,
                   "Perf/collection_time": t_collect, "Perf/learning_time": t_learn}
        for k, v in losses.items():
            scalars[f"Loss/{k}"] = v
            line.append(f"{k} {v:.4f}")
        for who, eps in ended.items():
            if eps:
                r, l_ = eps
                scalars[f"{who.capitalize()}/mean_return"] = r
                scalars[f"{who.capitalize()}/mean_episode_length"] = l_
                line.append(f"{who} return {r:.2f} len {l_:.0f}")
        self.last_scalars = scalars
        if self.writer is not None:
            for k, v in scalars.items():
                self.writer.add_scalar(k, v, it)
        print(" | ".join(line), flush=True)

    # ------------------------------------------------------------------ checkpoints
    def save(self, path: str) -> None:
        data = {"student_state_dict": self.student.state_dict(), "optimizer_state_dict": self.optimizer.state_dict(),
                "teacher_actor_state_dict": self.teacher.state_dict(), "teacher_path": self.teacher_path,
                "iter": self.current_iteration, "kind": "papl_student"}
        tmp = f"{path}.tmp"
        torch.save(data, tmp)
        os.replace(tmp, path)

    def load(self, path: str, with_optimizer: bool = True) -> None:
        data = load_student_checkpoint(path)
        check_state_dict(self.student.state_dict(), data["student_state_dict"], f"{path} (student)")
        self.student.load_state_dict(data["student_state_dict"])
        if with_optimizer and "optimizer_state_dict" in data:
            self.optimizer.load_state_dict(data["optimizer_state_dict"])
        self.current_iteration = int(data["iter"]) + 1


def load_student_checkpoint(path: str) -> dict:
    if not os.path.isfile(path):
        raise CheckpointError(f"checkpoint not found: {path}")
    try:
        data = torch.load(path, weights_only=False, map_location="cpu")
    except Exception as e:
        raise CheckpointError(f"cannot read checkpoint {path}: {e}") from None
    if not isinstance(data, dict) or data.get("kind") != "papl_student":
        raise CheckpointError(f"{path} is not a student (distillation) checkpoint")
    return data
