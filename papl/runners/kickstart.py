"""``KickstartRunner``: PPO on the task with a behaviour-cloning term toward a composed teacher.

Issue 11 (not in the paper).  ``merge_experts.py`` puts the phase experts' skills into one network by
DAgger; plain PPO on the main line then gives the mount up within 250 iterations (docs/RESULTS.md,
session 13, run ride_merged).  Kickstarting (Schmitt et al. 2018) keeps the teacher in the objective
while PPO improves on it: every iteration,

1. rsl-rl's PPO update, unchanged, on the rollout the PPO policy collected;
2. the composed teacher (``merge_runner.PhaseExperts``: the expert of each environment's phase window,
   with the configured hand-off) labels that rollout's states with its mean action, step by step in
   the order they were visited (so a "fresh" take-over is found as in ``evaluate.py --expert``);
3. ``num_epochs`` passes of ``num_mini_batches`` Adam steps on mean ||mu(o) - a_teacher(o)||^2, the actor's
   mean action against the label, at the learning rate ``learning_rate`` * coef(it), coef(it) falling
   linearly from ``coef`` to ``coef_end`` over ``decay_iterations``; each sample's error weighted by its
   phase window's ``window_weights`` entry (0: that window is PPO's alone); with ``com_correction`` the
   labels are moved against Table I's CoM shift first (``com_correction.ComCorrection``, session 19).  The
   BC steps have their own Adam (PPO's moments stay PPO's), whose step does not depend on the loss's scale:
   the term's weight is its step size, so coef scales the rate, not the loss.  With ``command_offsets``
   (session 50) the teacher labels a sample whose phase lies in an entry's stretch as if commanded c_v + dv
   (the c_v column of o moved, c_v kept >= 0): a slower push from the same expert, the student's own c_v
   input unchanged; ``command_offsets_ramp`` (session 51) scales dv with the commanded c_v.  Under
   ``torch.distributed`` they average their gradients over the ranks like PPO's.

The states are the PPO policy's own (DAgger's distribution: the student's mistakes are labelled).
Tensorboard: ``Loss/bc`` (the unweighted error, also measured when the weight is 0), ``Loss/bc_<window>``,
``Loss/bc_coef``.  Config: ``runner.kickstart`` in base.yaml.  Checkpoints are PaplRunner's (the BC
optimizer's moments are not kept: a resumed run starts them afresh).
"""
from __future__ import annotations

import numpy as np
import torch

from rsl_rl.utils.utils import reduce_gradients_in_buckets

from papl.config import is_number
from papl.envs.curriculum import SURVIVAL_SCHEDULES
from papl.envs.phase_windows import check_phase_entries, phase_entry_values
from papl.envs.skate_env import O_COMMAND_V, c_v_scale
from papl.runners.com_correction import ComCorrection
from papl.runners.merge_runner import (HANDOFFS, WINDOW_NAMES, PhaseExperts, check_expert_scales, parse_assignment,
                                       parse_edges)
from papl.runners.papl_runner import PaplRunner


def check_kickstart_cfg(kc) -> None:
    """A ValueError naming the first bad value of ``runner.kickstart`` (experts given)."""
    parse_assignment(list(kc["experts"]))
    parse_edges(kc["windows"])
    if kc["handoff"] not in HANDOFFS:
        raise ValueError(f"runner.kickstart.handoff must be one of {list(HANDOFFS)}, got {kc['handoff']!r}")
    for key in ("coef", "coef_end"):
        if not kc[key] >= 0:
            raise ValueError(f"runner.kickstart.{key} must be >= 0, got {kc[key]}")
    for key, low in (("decay_iterations", 0), ("num_epochs", 1), ("num_mini_batches", 1)):
        if int(kc[key]) != kc[key] or kc[key] < low:
            raise ValueError(f"runner.kickstart.{key} must be an integer >= {low}, got {kc[key]}")
    if not kc["learning_rate"] > 0:
        raise ValueError(f"runner.kickstart.learning_rate must be > 0, got {kc['learning_rate']}")
    weights = window_weights(kc)
    if not (np.all(weights >= 0) and weights.sum() > 0):
        raise ValueError("runner.kickstart.window_weights must be >= 0 and not all 0, got "
                         f"{dict(zip(WINDOW_NAMES, weights.tolist()))}")
    check_phase_entries(kc["phase_weights"], "runner.kickstart.phase_weights", "weight")
    check_phase_entries(kc["command_offsets"], "runner.kickstart.command_offsets", "dv", signed=True)
    check_offsets_ramp(kc["command_offsets_ramp"])


def check_offsets_ramp(ramp) -> tuple[float, float] | None:
    """``runner.kickstart.command_offsets_ramp`` checked: null, or [c_lo, c_hi] m/s, two finite numbers with
    0 <= c_lo < c_hi; a ValueError names the key."""
    if ramp is None:
        return None
    ok = (isinstance(ramp, (list, tuple)) and len(ramp) == 2
          and all(is_number(v) and np.isfinite(v) for v in ramp))
    if not ok or not 0.0 <= ramp[0] < ramp[1]:
        raise ValueError("runner.kickstart.command_offsets_ramp must be null or [c_lo, c_hi] (m/s, "
                         f"0 <= c_lo < c_hi), got {ramp!r}")
    return float(ramp[0]), float(ramp[1])


def offset_commands(obs, offsets, phase: np.ndarray, v_scale: float, ramp: tuple[float, float] | None = None):
    """``obs`` with its c_v column (o, ``O_COMMAND_V``, scaled by ``v_scale``) moved by dv m/s where the phase (rad)
    lies in [from pi, to pi) of a ``command_offsets`` entry (the last that holds it), c_v kept >= 0; ``obs``
    itself where no entry holds a sample (no copy).  ``ramp`` (c_lo, c_hi) m/s: dv scaled by the commanded
    c_v's place between them, clip((c_v - c_lo) / (c_hi - c_lo), 0, 1) (session 51: no offset at a slow command,
    the whole of it at a fast one)."""
    dv = phase_entry_values(offsets, phase, 0.0)
    if not dv.any():
        return obs
    obs = obs.clone()
    o = obs["o"]
    shift = torch.as_tensor(dv * v_scale, dtype=o.dtype, device=o.device)
    if ramp is not None:
        c_v = o[:, O_COMMAND_V] / v_scale
        shift = shift * torch.clamp((c_v - ramp[0]) / (ramp[1] - ramp[0]), 0.0, 1.0)
    o[:, O_COMMAND_V] = torch.clamp(o[:, O_COMMAND_V] + shift, min=0.0)
    return obs


def sample_weights(kc, windows: np.ndarray, phase: np.ndarray) -> np.ndarray:
    """Each sample's BC weight: its window's ``window_weights`` entry, or, where its phase (rad, any real) lies in
    [from pi, to pi) of a ``phase_weights`` entry (the last that holds it), that entry's weight (session 42: the
    hop's start, 1.6-1.8 pi, left to PPO while the rest of PUSHING's window is cloned); ``phase`` None: the window
    weights alone."""
    w = window_weights(kc)[np.asarray(windows, int)]
    if phase is None:
        return w
    return phase_entry_values(kc["phase_weights"], phase, w)


def window_weights(kc) -> np.ndarray:
    """``runner.kickstart.window_weights`` in ``WINDOW_NAMES``' order."""
    w = kc["window_weights"]
    return np.array([float(w[name]) for name in WINDOW_NAMES])


def build_teacher(env, cfg, task: str = "papl", device: str = "cpu") -> PhaseExperts:
    """The composed teacher of ``cfg.runner.kickstart`` for a run of ``task``: its experts must be of that task
    and read their observations at the run's scales (a ``CheckpointError`` otherwise).  Loading an expert sets the environment's
    curriculum states to the expert's; they are put back, so the student's own (its checkpoint's, or the
    config's from scratch) are the ones the run keeps."""
    kc = cfg.runner.kickstart
    check_kickstart_cfg(kc)
    kept = {name: getattr(env, name).state_dict()
            for name in ("curriculum",) + tuple(kind.env_attr for kind in SURVIVAL_SCHEDULES)
            if getattr(env, name, None) is not None}
    driven = {kind.drives: getattr(env, kind.drives) for kind in SURVIVAL_SCHEDULES if hasattr(env, kind.drives)}
    assignment = parse_assignment(list(kc.experts))
    check_expert_scales(assignment.values(), task, cfg.normalization.to_dict(), "this run")
    teacher = PhaseExperts(env, cfg, assignment, device, kc.windows, kc.handoff)
    for name, state in kept.items():
        getattr(env, name).load_state_dict(state)
    for name, value in driven.items():
        setattr(env, name, value)
    return teacher


class KickstartRunner(PaplRunner):
    def __init__(self, env, train_cfg: dict, log_dir: str | None = None, device: str = "cpu",
                 teacher: PhaseExperts | None = None, correction: ComCorrection | None = None):
        super().__init__(env, train_cfg, log_dir=log_dir, device=device)
        if teacher is None:
            raise ValueError("KickstartRunner needs a teacher (kickstart.build_teacher)")
        kc = self.cfg["kickstart"]
        check_kickstart_cfg(kc)
        if bool(kc["com_correction"]) != (correction is not None):
            raise ValueError("runner.kickstart.com_correction needs a ComCorrection of the task's config "
                             "(papl/runners/com_correction.py), and none without it")
        self.teacher, self.correction = teacher, correction
        self.coef0, self.coef1 = float(kc["coef"]), float(kc["coef_end"])
        self.decay_iterations = int(kc["decay_iterations"])
        self.bc_epochs, self.bc_mini_batches = int(kc["num_epochs"]), int(kc["num_mini_batches"])
        actor = self.alg._raw_actor
        self.bc_params = [p for n, p in actor.named_parameters() if not n.startswith("distribution.") and p.requires_grad]
        self.bc_learning_rate = float(kc["learning_rate"])
        self.bc_optimizer = torch.optim.Adam(self.bc_params, lr=self.bc_learning_rate)
        a = self.cfg["actor"]
        self.phase_group, self.phase_index = a["phase_group"], list(a["phase_index"])
        self.command_offsets = check_phase_entries(kc["command_offsets"], "runner.kickstart.command_offsets", "dv",
                                                   signed=True)
        self.offsets_ramp = check_offsets_ramp(kc["command_offsets_ramp"])
        self.v_scale = c_v_scale(env.cfg)                     # o's c_v is c_v x this (docs/observations.md)
        self._bc_start_it: int | None = None
        self._bc_generator = torch.Generator().manual_seed(int(train_cfg.get("seed", 0)) + 7)

    def coef(self, it: int) -> float:
        """The BC weight at iteration ``it`` of this run (linear from coef to coef_end)."""
        if self._bc_start_it is None:
            self._bc_start_it = it
        k = it - self._bc_start_it
        if self.decay_iterations <= 0:
            return self.coef0
        u = min(1.0, k / self.decay_iterations)
        return self.coef0 + u * (self.coef1 - self.coef0)

    def phase_of(self, observations) -> np.ndarray:
        """The clock's phase (rad) of every sample, from the actor's phase embedding."""
        emb = observations[self.phase_group][..., self.phase_index].cpu().numpy().astype(float)
        return np.arctan2(emb[..., 1], emb[..., 0])            # Phi = (cos phi, sin phi), Sec. IV-A

    def label(self, observations, phase: np.ndarray | None = None) -> tuple[torch.Tensor, np.ndarray]:
        """The teacher's mean actions (T, N, A) for a rollout's observations (T, N), step by step in their
        order (the hand-off's take-overs), and the phase window of each sample (T, N); ``phase``: the samples'
        (``phase_of``), when the caller has them."""
        phase = self.phase_of(observations) if phase is None else phase
        targets, windows = [], []
        for t in range(phase.shape[0]):
            window, fresh = self.teacher.step_inputs(phase[t])
            seen = observations[t]
            if self.command_offsets:                             # aid: labelled as if commanded c_v + dv
                seen = offset_commands(seen, self.command_offsets, phase[t], self.v_scale,
                                       self.offsets_ramp)
            target = self.teacher(seen, window, fresh)
            if self.correction is not None:                     # aid: the labels moved against the CoM shift
                target = self.correction.correct(target, observations[t]["x_int"], phase[t], window)
            targets.append(target)
            windows.append(window)
        return torch.stack(targets), np.stack(windows)

    def update_policy(self, it: int) -> dict:
        storage = self.alg.storage
        phase = self.phase_of(storage.observations)
        targets, windows = self.label(storage.observations, phase)
        loss_dict = self.alg.update()                           # PPO (rsl-rl), on the same rollout
        loss_dict.update(self.behaviour_cloning(storage.observations, targets, windows, self.coef(it), phase=phase))
        return loss_dict

    def behaviour_cloning(self, observations, targets: torch.Tensor, windows: np.ndarray, coef: float,
                          phase: np.ndarray | None = None) -> dict:
        """The BC passes over one rollout; returns the mean unweighted error (and per window).  With
        ``coef`` 0 the error is measured without a step.  ``phase`` (rad, as ``windows``): the samples' phases,
        for ``phase_weights`` (None: the window weights alone)."""
        actor = self.alg._raw_actor
        obs = observations.flatten(0, 1)
        target = targets.flatten(0, 1).to(self.device)
        window = windows.reshape(-1)
        weights = torch.as_tensor(sample_weights(self.cfg["kickstart"], windows, phase).reshape(-1), dtype=torch.float32)
        n = target.shape[0]
        sums, counts, total, steps = np.zeros(len(WINDOW_NAMES)), np.zeros(len(WINDOW_NAMES)), 0.0, 0
        epochs = self.bc_epochs if coef > 0 else 1
        for group in self.bc_optimizer.param_groups:
            group["lr"] = self.bc_learning_rate * coef
        for _ in range(epochs):
            order = torch.randperm(n, generator=self._bc_generator)
            for idx in order.chunk(self.bc_mini_batches):
                with torch.set_grad_enabled(coef > 0):
                    err = ((actor(obs[idx.to(obs.device)]) - target[idx.to(target.device)]) ** 2).mean(-1)
                loss = err.mean()                               # the unweighted error (Loss/bc)
                if coef > 0:
                    w = weights[idx].to(err.device)
                    self.bc_optimizer.zero_grad()
                    (err * w).mean().backward()
                    if self.is_distributed:
                        reduce_gradients_in_buckets(self.bc_params, self.gpu_world_size, self.alg.grad_reduce_bucket_mb)
                    torch.nn.utils.clip_grad_norm_(self.bc_params, self.alg.max_grad_norm)
                    self.bc_optimizer.step()
                e = err.detach().cpu().numpy()
                np.add.at(sums, window[idx.numpy()], e)
                np.add.at(counts, window[idx.numpy()], 1)
                total += float(loss.detach())
                steps += 1
        out = {"bc": total / max(steps, 1), "bc_coef": coef}
        out |= {f"bc_{w}": sums[i] / counts[i] for i, w in enumerate(WINDOW_NAMES) if counts[i] > 0}
        return out
