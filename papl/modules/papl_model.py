"""``PaplModel``: the asymmetric actor and critic of the paper (Sec. IV-B, Table II) as an
rsl-rl-lib model class (``class_name: papl.modules.papl_model:PaplModel``).

It is an ``MLPModel`` whose latent is built from the observation groups of its set, each
either passed raw or through its encoder, with the phase embedding Phi in front for the
phase-conditioned backbone:

  actor:  [Phi | o, e_scan(x_scan) = z_per, e_enc(x_int) = z_int, x_ext] -> F(512, 256, 128, 12)
  critic: [Phi | o, x_scan, x_full]                                     -> F(1024, 512, 256, 1)

(45 + 16 + 16 + 14 = 91 actor inputs, as the paper's Table II.)  The groups come from the
runner's ``obs_groups``; the ablations (No-FiLM, No-Extero, No-Priv, MoE) are other
``backbone`` or ``obs_groups`` values of the same class.  ``phase_group: null`` leaves Phi out
(a plain MLP on the groups: the go1_walk control task, which has no phase clock).
``phase_std_scales`` (a training aid, session 47) scales the rollouts' std by the phase read from Phi
(papl/modules/distributions.py: PhaseScaledGaussian); the mean action is unchanged.
"""
from __future__ import annotations

import copy

import torch
import torch.nn as nn
from tensordict import TensorDict

from rsl_rl.models import MLPModel
from rsl_rl.modules import EmpiricalNormalization
from rsl_rl.modules.distribution import GaussianDistribution
from rsl_rl.utils import resolve_class

from papl.modules.distributions import PhaseScaledGaussian, check_phase_scales, phase_std_factor
from papl.modules.encoders import ENCODERS
from papl.modules.film import BACKBONES


class PaplModel(MLPModel):
    is_recurrent = False

    def __init__(self, obs: TensorDict, obs_groups: dict, obs_set: str, output_dim: int,
                 hidden_dims=(512, 256, 128), activation: str = "elu", obs_normalization: bool = False,
                 distribution_cfg: dict | None = None, backbone: str = "film", encoders: dict | None = None,
                 phase_group: str = "o", phase_index=(7, 8), backbone_cfg: dict | None = None,
                 phase_std_scales=()):
        nn.Module.__init__(self)
        if backbone not in BACKBONES:
            raise ValueError(f"backbone must be one of {sorted(BACKBONES)}, got {backbone!r}")
        groups = list(obs_groups[obs_set])
        missing = [g for g in groups if g not in obs.keys()]
        if missing:
            raise ValueError(f"{obs_set} observation groups {missing} are not produced by the environment "
                             f"(it gives {sorted(obs.keys())})")
        if phase_group is None and backbone != "mlp":
            raise ValueError(f"backbone {backbone!r} is conditioned on the phase: it needs a phase_group")
        if phase_group is not None and phase_group not in obs.keys():
            raise ValueError(f"phase group {phase_group!r} is not an observation group")
        self.obs_groups, self.phase_group, self.phase_index = groups, phase_group, list(phase_index)
        self.has_phase = phase_group is not None
        self.group_dims = [int(obs[g].shape[-1]) for g in groups]
        encoders = dict(encoders or {})
        self.encoders = nn.ModuleDict()
        latent = 0
        raw_dim = 0
        for g, d in zip(groups, self.group_dims):
            if g in encoders:
                cfg = dict(encoders[g])
                cls = ENCODERS[cfg.pop("class_name")]
                self.encoders[g] = cls(d, **cfg)
                latent += self.encoders[g].output_dim
            else:
                raw_dim += d
                latent += d
        self.obs_dim = raw_dim                         # what the normaliser sees: the raw groups
        self.obs_normalization = obs_normalization
        self.obs_normalizer = EmpiricalNormalization(raw_dim) if obs_normalization else nn.Identity()
        self.phase_std_scales = check_phase_scales(phase_std_scales)
        if self.phase_std_scales and (distribution_cfg is None or not self.has_phase):
            raise ValueError("phase_std_scales scales the std of the action distribution by the clock's phase: "
                             "it needs a distribution_cfg and a phase_group")
        if distribution_cfg is not None:
            dist_class, dist_cfg = resolve_class(dict(distribution_cfg))
            if self.phase_std_scales:                  # the same parameters, the std scaled by phase
                if dist_class is not GaussianDistribution:
                    raise ValueError(f"phase_std_scales needs distribution_cfg.class_name GaussianDistribution, "
                                     f"got {dist_class.__name__}")
                dist_class = PhaseScaledGaussian
            self.distribution = dist_class(output_dim, **dist_cfg)
            head_dim = self.distribution.input_dim
        else:
            self.distribution = None
            head_dim = output_dim
        self.latent_dim = latent + 2 * self.has_phase  # Phi in front
        self.mlp = BACKBONES[backbone](self.latent_dim, head_dim, list(hidden_dims), activation,
                                       **dict(backbone_cfg or {}))
        self.backbone = backbone

    # ------------------------------------------------------------------ latent
    def _latent(self, parts: list[torch.Tensor]) -> torch.Tensor:
        raw = [p for g, p in zip(self.obs_groups, parts) if g not in self.encoders]
        raw = self.obs_normalizer(torch.cat(raw, dim=-1)) if raw else None
        out, i = [], 0
        for g, p in zip(self.obs_groups, parts):
            if g in self.encoders:
                out.append(self.encoders[g](p))
            else:
                d = p.shape[-1]
                out.append(raw[..., i:i + d])
                i += d
        return torch.cat(out, dim=-1)

    def get_latent(self, obs: TensorDict, masks=None, hidden_state=None) -> torch.Tensor:
        latent = self._latent([obs[g] for g in self.obs_groups])
        if not self.has_phase:
            return latent
        phase_embedding = obs[self.phase_group][..., self.phase_index]
        if self.phase_std_scales:                      # the std of this batch's actions (PhaseScaledGaussian)
            self.distribution.std_factor = phase_std_factor(phase_embedding, self.phase_std_scales)
        return torch.cat([phase_embedding, latent], dim=-1)

    def update_normalization(self, obs: TensorDict) -> None:
        if self.obs_normalization:
            raw = [obs[g] for g in self.obs_groups if g not in self.encoders]
            self.obs_normalizer.update(torch.cat(raw, dim=-1))

    def _get_latent_dim(self) -> int:
        return self.latent_dim

    # ------------------------------------------------------------------ export
    def as_jit(self) -> nn.Module:
        return _JitPaplModel(self)

    def as_onnx(self, verbose: bool) -> nn.Module:
        m = _JitPaplModel(self)
        m.verbose = verbose
        return m


class _JitPaplModel(nn.Module):
    """Deterministic policy for TorchScript/ONNX: the input is the model's groups concatenated in order
    (``group_names``, ``group_dims``)."""

    is_recurrent: bool = False

    def __init__(self, model: PaplModel):
        super().__init__()
        self.group_names = list(model.obs_groups)
        self.group_dims = list(model.group_dims)
        self.input_size = sum(self.group_dims)
        self.is_encoded = [g in model.encoders for g in model.obs_groups]
        self.raw_idx = [i for i, e in enumerate(self.is_encoded) if not e]
        self.raw_dims = [self.group_dims[i] for i in self.raw_idx]
        self.encs = nn.ModuleList(copy.deepcopy(model.encoders[g]) if g in model.encoders else nn.Identity()
                                  for g in model.obs_groups)
        self.normalizer = copy.deepcopy(model.obs_normalizer)
        self.mlp = copy.deepcopy(model.mlp)
        self.deterministic = model.distribution.as_deterministic_output_module() \
            if model.distribution is not None else nn.Identity()
        self.has_phase = bool(model.has_phase)
        self.phase_cols = [0, 1]
        if self.has_phase:
            offset = 0
            for g, d in zip(model.obs_groups, model.group_dims):
                if g == model.phase_group:
                    break
                offset += d
            else:
                raise ValueError(f"phase group {model.phase_group!r} is not among the model's inputs {model.obs_groups}")
            self.phase_cols = [offset + i for i in model.phase_index]
            if self.phase_cols[1] != self.phase_cols[0] + 1:
                raise ValueError("phase_index must name two adjacent columns (cos phi, sin phi)")

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        parts = torch.split(x, self.group_dims, dim=-1)
        raw = self.normalizer(torch.cat([parts[i] for i in self.raw_idx], dim=-1))
        raw_parts = torch.split(raw, self.raw_dims, dim=-1)
        outs = [x[:, self.phase_cols[0]:self.phase_cols[1] + 1]] if self.has_phase else []
        k = 0
        for i, enc in enumerate(self.encs):
            if self.is_encoded[i]:
                outs.append(enc(parts[i]))
            else:
                outs.append(raw_parts[k])
                k += 1
        return self.deterministic(self.mlp(torch.cat(outs, dim=-1)))

    @torch.jit.export
    def reset(self) -> None:
        pass

    def get_dummy_inputs(self):
        return (torch.zeros(1, self.input_size),)

    @property
    def input_names(self):
        return ["obs"]

    @property
    def output_names(self):
        return ["actions"]
