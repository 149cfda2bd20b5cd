"""The deployment estimators of Table II, trained by DAgger on Eq. (3) (paper Sec. IV-B).

  e_per: o_cam^5 (5 x 128 x 256 deck masks)  -> z_per_hat (16)   2D CNN per frame, GRU over the frames, head
  e_ext: (o^10 (10 x 45), z_per_hat)         -> x_ext_hat (14)   1D CNN over time, GRU, head (with z_per_hat)
  e_int: o^10                                -> z_int_hat (16)   1D CNN over time, GRU, head

Each GRU (hidden 32) runs over the explicit window given as input (the last 5 masks, the last 10
observations), oldest first, so no hidden state is carried between policy steps: the window *is*
the memory, as in Table II's inputs.  The student is the frozen teacher actor fed with these
estimates in place of z_per, x_ext and z_int (``StudentPolicy``).
"""
from __future__ import annotations

import copy

import torch
import torch.nn as nn


class PerceptionEstimator(nn.Module):
    """e_per: a 2D CNN encodes every mask, a GRU runs over the frames, a linear head gives z_per_hat."""

    def __init__(self, height: int = 128, width: int = 256, frames: int = 5, channels=(8, 16, 32), hidden: int = 32,
                 output_dim: int = 16, pool: int = 4):
        super().__init__()
        c1, c2, c3 = channels
        self.height, self.width, self.frames, self.output_dim = height, width, frames, output_dim
        # A fixed pool x pool average first: the masks are binary shapes, and the same CNN at full
        # resolution costs ~13x more per Adam step on a CPU (scripts/benchmark_estimators.py).
        self.cnn = nn.Sequential(
            nn.AvgPool2d(pool) if pool > 1 else nn.Identity(),                   # 128 x 256 -> 32 x 64
            nn.Conv2d(1, c1, kernel_size=5, stride=2, padding=2), nn.ELU(),       # -> 16 x 32
            nn.Conv2d(c1, c2, kernel_size=3, stride=2, padding=1), nn.ELU(),      # -> 8 x 16
            nn.Conv2d(c2, c3, kernel_size=3, stride=2, padding=1), nn.ELU(),      # -> 4 x 8
            nn.AdaptiveAvgPool2d((4, 8)), nn.Flatten(),
            nn.Linear(c3 * 32, 64), nn.ELU())
        self.gru = nn.GRU(64, hidden, batch_first=True)
        self.head = nn.Linear(hidden, output_dim)

    def forward(self, masks: torch.Tensor) -> torch.Tensor:
        """masks: (B, frames, H, W), oldest first, values 0/1."""
        if masks.dim() != 4 or tuple(masks.shape[1:]) != (self.frames, self.height, self.width):
            raise ValueError(f"e_per wants masks of shape (B, {self.frames}, {self.height}, {self.width}), "
                             f"got {tuple(masks.shape)}")
        b = masks.shape[0]
        f = self.cnn(masks.reshape(b * self.frames, 1, self.height, self.width).float())
        _, h = self.gru(f.reshape(b, self.frames, -1))
        return self.head(h[-1])


class HistoryEstimator(nn.Module):
    """e_ext / e_int: a 1D CNN over the observation window (time as the axis), a GRU over its steps,
    a head on the last state (and on ``extra``, e.g. z_per_hat for e_ext)."""

    def __init__(self, obs_dim: int = 45, steps: int = 10, output_dim: int = 14, extra_dim: int = 0,
                 conv_channels: int = 32, hidden: int = 32):
        super().__init__()
        self.obs_dim, self.steps, self.extra_dim, self.output_dim = obs_dim, steps, extra_dim, output_dim
        self.conv = nn.Sequential(nn.Conv1d(obs_dim, conv_channels, kernel_size=3, padding=1), nn.ELU(),
                                  nn.Conv1d(conv_channels, conv_channels, kernel_size=3, padding=1), nn.ELU())
        self.gru = nn.GRU(conv_channels, hidden, batch_first=True)
        self.head = nn.Sequential(nn.Linear(hidden + extra_dim, 64), nn.ELU(), nn.Linear(64, output_dim))

    def forward(self, history: torch.Tensor, extra: torch.Tensor | None = None) -> torch.Tensor:
        """history: (B, steps, obs_dim), oldest first."""
        if history.dim() != 3 or tuple(history.shape[1:]) != (self.steps, self.obs_dim):
            raise ValueError(f"history must have shape (B, {self.steps}, {self.obs_dim}), got {tuple(history.shape)}")
        f = self.conv(history.transpose(1, 2)).transpose(1, 2)            # (B, steps, C)
        _, h = self.gru(f)
        z = h[-1]
        if self.extra_dim:
            if extra is None or extra.shape[-1] != self.extra_dim:
                raise ValueError(f"this estimator wants an extra input of {self.extra_dim} values")
            z = torch.cat([z, extra], -1)
        return self.head(z)


class StudentPolicy(nn.Module):
    """The deployable policy: the teacher actor (frozen copy of its normaliser, backbone and mean
    head) fed with [Phi | o, z_per_hat, z_int_hat, x_ext_hat] in the teacher's group order.

    ``privileged``: for every actor group the estimators replace, which estimator gives it:
    x_scan -> e_per (its output stands where e_scan(x_scan) stood), x_int -> e_int (for e_enc(x_int)),
    x_ext -> e_ext (a raw group: the estimate goes through the teacher's normaliser like x_ext did)."""

    ESTIMATOR_OF = {"x_scan": "e_per", "x_int": "e_int", "x_ext": "e_ext"}

    def __init__(self, teacher_actor, cfg_distill: dict, camera: dict, obs_dim: int = 45):
        super().__init__()
        groups = list(teacher_actor.obs_groups)
        if groups[0] != "o" or teacher_actor.phase_group != "o":
            raise ValueError(f"the teacher's actor must read o first (and its phase there); it reads {groups}")
        unknown = [g for g in groups[1:] if g not in self.ESTIMATOR_OF]
        if unknown:
            raise ValueError(f"no estimator for the teacher's actor groups {unknown}")
        self.groups = groups
        self.is_encoded = [g in teacher_actor.encoders for g in groups]
        self.group_dims = list(teacher_actor.group_dims)
        self.phase_index = list(teacher_actor.phase_index)
        self.obs_dim, self.obs_steps = obs_dim, int(cfg_distill["obs_history"])
        self.mask_steps = int(cfg_distill["mask_history"])
        self.height, self.width = int(camera["height"]), int(camera["width"])
        est = cfg_distill["estimators"]
        self.has_per, self.has_ext, self.has_int = "x_scan" in groups, "x_ext" in groups, "x_int" in groups
        if not (self.has_per or self.has_ext or self.has_int):
            raise ValueError("the teacher's actor reads no privileged group: there is nothing to distil")
        z_per_dim = teacher_actor.encoders["x_scan"].output_dim if self.has_per else 0
        self.z_per_dim = z_per_dim
        self.e_per = PerceptionEstimator(self.height, self.width, self.mask_steps, tuple(est["image_channels"]),
                                         int(est["hidden"]), z_per_dim, int(est["image_pool"])) \
            if self.has_per else nn.Identity()
        self.e_ext = HistoryEstimator(obs_dim, self.obs_steps, self.group_dims[groups.index("x_ext")], z_per_dim,
                                      int(est["conv_channels"]), int(est["hidden"])) if self.has_ext else nn.Identity()
        z_int_dim = teacher_actor.encoders["x_int"].output_dim if self.has_int else 0
        self.z_int_dim = z_int_dim
        self.e_int = HistoryEstimator(obs_dim, self.obs_steps, z_int_dim, 0, int(est["conv_channels"]),
                                      int(est["hidden"])) if self.has_int else nn.Identity()
        # the teacher's parts, frozen
        self.normalizer = copy.deepcopy(teacher_actor.obs_normalizer)
        self.mlp = copy.deepcopy(teacher_actor.mlp)
        self.deterministic = teacher_actor.distribution.as_deterministic_output_module()
        for m in (self.normalizer, self.mlp, self.deterministic):
            for p in m.parameters():
                p.requires_grad_(False)
        self.raw_dims = [d for d, e in zip(self.group_dims, self.is_encoded) if not e]

    def estimator_parameters(self):
        return [p for m in (self.e_per, self.e_ext, self.e_int) for p in m.parameters()]

    def estimate(self, obs_hist: torch.Tensor, masks: torch.Tensor) -> dict:
        """{"z_per", "x_ext", "z_int"}: what the estimators give (only those the teacher needs)."""
        out = {}
        z_per = None
        if self.has_per:
            z_per = out["z_per"] = self.e_per(masks)
        if self.has_ext:
            out["x_ext"] = self.e_ext(obs_hist, z_per if self.has_per else None)
        if self.has_int:
            out["z_int"] = self.e_int(obs_hist)
        return out

    def act_from(self, o: torch.Tensor, est: dict) -> torch.Tensor:
        """The teacher's backbone on [Phi | o and the estimates], in the teacher's group order."""
        parts = {"o": o, "x_scan": est.get("z_per"), "x_ext": est.get("x_ext"), "x_int": est.get("z_int")}
        raw = self.normalizer(torch.cat([parts[g] for g, e in zip(self.groups, self.is_encoded) if not e], -1))
        raw_parts = torch.split(raw, self.raw_dims, dim=-1)
        latent, k = [o[:, self.phase_index[0]:self.phase_index[0] + 1], o[:, self.phase_index[1]:self.phase_index[1] + 1]], 0
        for g, e in zip(self.groups, self.is_encoded):
            if e:
                latent.append(parts[g])
            else:
                latent.append(raw_parts[k]); k += 1
        return self.deterministic(self.mlp(torch.cat(latent, -1)))

    def forward(self, obs_hist: torch.Tensor, masks: torch.Tensor) -> torch.Tensor:
        """obs_hist (B, 10, 45), oldest first, the newest is the current o; masks (B, 5, H, W)."""
        return self.act_from(obs_hist[:, -1], self.estimate(obs_hist, masks))


class ExportedStudent(nn.Module):
    """What ``play.py --student`` exports: (obs_hist, masks) -> (joint_targets, actions, z_per_hat,
    x_ext_hat, z_int_hat).  joint_targets = q0 + action_scale * clip(actions) are the 12 PD targets
    (rad, FR FL RR RL x hip thigh calf); estimates a teacher does not use come back with zero columns."""

    def __init__(self, student: StudentPolicy, q0=None, action_scale: float = 0.25, clip_actions: float = 10.0):
        super().__init__()
        self.student = copy.deepcopy(student).eval()
        self.register_buffer("q0", torch.as_tensor(q0 if q0 is not None else torch.zeros(12), dtype=torch.float32))
        self.action_scale, self.clip_actions = float(action_scale), float(clip_actions)
        self.has_per, self.has_ext, self.has_int = student.has_per, student.has_ext, student.has_int
        ext_dim = student.group_dims[student.groups.index("x_ext")] if student.has_ext else 0
        self.ext_dim, self.per_dim, self.int_dim = ext_dim, student.z_per_dim, student.z_int_dim

    def forward(self, obs_hist: torch.Tensor, masks: torch.Tensor):
        est = self.student.estimate(obs_hist, masks)
        b = obs_hist.shape[0]
        z = torch.zeros(b, 0, dtype=obs_hist.dtype, device=obs_hist.device)
        a = self.student.act_from(obs_hist[:, -1], est)
        q = self.q0 + self.action_scale * torch.clamp(a, -self.clip_actions, self.clip_actions)
        return (q, a, est["z_per"] if self.has_per else z, est["x_ext"] if self.has_ext else z,
                est["z_int"] if self.has_int else z)
