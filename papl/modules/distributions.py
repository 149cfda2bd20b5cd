"""``PhaseScaledGaussian``: rsl-rl's Gaussian action distribution with its std scaled by the clock's phase
(runner.actor.phase_std_scales; issue 11, session 47).

The std is rsl-rl's (one learnable parameter per action, clamped to std_range) times a factor that
depends on each sample's phase phi (read from Phi = (cos phi, sin phi) by ``PaplModel``): the factor of
the last entry [from, to, scale] with from pi <= phi < to pi, else 1.  E.g. [[1.6, 2.0, 0.67]] rides the
hop onto the deck with two thirds of the std used elsewhere.  Why: at the hop the sampled rides fall about
twice as often as the mean action's (scripts/probe_hop_noise.py, session 46), so the PPO samples there are
mostly about surviving the exploration noise the evaluation (mean action) never sees.

The learnable parameters are GaussianDistribution's (``std_param``), so a checkpoint of either class
loads into the other; the mean action (the exported policy) is unchanged.
"""
from __future__ import annotations

import math

import torch
from torch.distributions import Normal

from rsl_rl.modules.distribution import GaussianDistribution

from papl.envs.phase_windows import check_phase_entries


def check_phase_scales(entries) -> list[tuple[float, float, float]]:
    """runner.actor.phase_std_scales checked: [[from, to, scale], ...], 0 <= from < to <= 2 (units of pi), scale
    finite and > 0 (papl/envs/phase_windows.py: check_phase_entries, as the BC term's phase_weights)."""
    return check_phase_entries(entries, "runner.actor.phase_std_scales", "scale", positive=True)


def phase_std_factor(phase_embedding: torch.Tensor, entries) -> torch.Tensor:
    """The std factor (..., 1) of each sample from Phi = (cos phi, sin phi) (..., 2): the last entry holding phi."""
    phi = torch.atan2(phase_embedding[..., 1], phase_embedding[..., 0]) % (2 * math.pi)
    factor = torch.ones_like(phi)
    for lo, hi, s in entries:
        factor = torch.where((phi >= lo * math.pi) & (phi < hi * math.pi), torch.full_like(phi, s), factor)
    return factor.unsqueeze(-1)


class PhaseScaledGaussian(GaussianDistribution):
    """GaussianDistribution whose std is multiplied by ``std_factor`` (set by the model before each update)."""

    def __init__(self, output_dim: int, **kwargs):
        super().__init__(output_dim, **kwargs)
        self.std_factor: torch.Tensor | None = None     # (batch, 1), from PaplModel.get_latent

    def update(self, mlp_output: torch.Tensor) -> None:
        super().update(mlp_output)
        f = self.std_factor
        if f is None:
            return
        if f.shape[:-1] != mlp_output.shape[:-1]:
            raise ValueError(f"PhaseScaledGaussian: std factor of shape {tuple(f.shape)} for actions of shape "
                             f"{tuple(mlp_output.shape)} (the model must set it from the same observations)")
        d = self._distribution
        self._distribution = Normal(d.mean, d.stddev * f)
