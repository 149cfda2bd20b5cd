"""Phase-conditioned MLP backbones (paper Sec. IV-B, Fig. 4).

``FiLMMLP`` is the paper's F(dims): at each hidden layer l
    z = W_l h_{l-1} + b_l,   h_l = sigma(gamma_l(Phi) * z + beta_l(Phi)),
with gamma_l, beta_l generated from the phase embedding Phi = (cos phi, sin phi) by a small
MLP whose last layer starts at zero with gamma's bias at 1: at initialisation the network is
exactly the plain MLP with the same weights.  The output layer is linear (unmodulated).

``MoEMLP`` is the ablation of Fig. 4-(c): K expert MLPs whose outputs blend with weights
softmax(g(Phi)) (the paper's MoE variant).

Both take ``x = cat([Phi, features])``: the first ``phase_dim`` columns are the embedding.
"""
from __future__ import annotations

import torch
import torch.nn as nn

from rsl_rl.modules import MLP
from rsl_rl.utils import resolve_nn_activation


class FiLMMLP(nn.Module):
    def __init__(self, input_dim: int, output_dim: int, hidden_dims, activation: str = "elu",
                 phase_dim: int = 2, generator_dims=(32,)):
        super().__init__()
        if input_dim <= phase_dim:
            raise ValueError(f"FiLMMLP needs features beside the {phase_dim}-dim phase embedding, got input {input_dim}")
        self.phase_dim = phase_dim
        dims = [input_dim - phase_dim, *hidden_dims]
        self.layers = nn.ModuleList(nn.Linear(a, b) for a, b in zip(dims[:-1], dims[1:]))
        self.head = nn.Linear(dims[-1], output_dim)
        self.act = resolve_nn_activation(activation)
        self.hidden_dims = list(hidden_dims)
        # one generator for all layers' (gamma, beta): Phi -> [gamma_1, beta_1, gamma_2, ...]
        self.film_sizes = [2 * d for d in hidden_dims]
        gen_dims = [phase_dim, *generator_dims]
        gen = []
        for a, b in zip(gen_dims[:-1], gen_dims[1:]):
            gen += [nn.Linear(a, b), nn.Tanh()]
        last = nn.Linear(gen_dims[-1], sum(self.film_sizes))
        nn.init.zeros_(last.weight)
        bias = torch.cat([torch.cat([torch.ones(d), torch.zeros(d)]) for d in hidden_dims])
        with torch.no_grad():
            last.bias.copy_(bias)                    # gamma = 1, beta = 0: the plain MLP
        self.generator = nn.Sequential(*gen, last)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        phase, h = x[..., : self.phase_dim], x[..., self.phase_dim:]
        film = self.generator(phase)
        start = 0
        for i, layer in enumerate(self.layers):
            d = self.hidden_dims[i]
            gamma = film[..., start:start + d]
            beta = film[..., start + d:start + 2 * d]
            start += 2 * d
            h = self.act(gamma * layer(h) + beta)     # h_l = sigma(gamma(Phi) * (W h + b) + beta(Phi))
        return self.head(h)


class MoEMLP(nn.Module):
    def __init__(self, input_dim: int, output_dim: int, hidden_dims, activation: str = "elu",
                 phase_dim: int = 2, num_experts: int = 3, gate_dims=(32,)):
        super().__init__()
        self.phase_dim = phase_dim
        self.experts = nn.ModuleList(MLP(input_dim - phase_dim, output_dim, hidden_dims, activation)
                                     for _ in range(num_experts))
        self.gate = MLP(phase_dim, num_experts, list(gate_dims), "tanh")

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        phase, h = x[..., : self.phase_dim], x[..., self.phase_dim:]
        weights = torch.softmax(self.gate(phase), dim=-1)                    # (B, K): blended by phase
        outs = torch.stack([expert(h) for expert in self.experts], dim=-1)   # (B, out, K)
        return (outs * weights.unsqueeze(-2)).sum(-1)


class PlainMLP(nn.Module):
    """The No-FiLM backbone: rsl-rl's MLP on the features, the phase columns dropped (Phi is in o)."""

    def __init__(self, input_dim: int, output_dim: int, hidden_dims, activation: str = "elu", phase_dim: int = 2):
        super().__init__()
        self.phase_dim = phase_dim
        self.mlp = MLP(input_dim - phase_dim, output_dim, hidden_dims, activation)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.mlp(x[..., self.phase_dim:])


BACKBONES = {"film": FiLMMLP, "mlp": PlainMLP, "moe": MoEMLP}
