"""The privileged-feature encoders of Table II, trained with the actor through PPO (Fig. 4).

``ScanEncoder`` e_scan: x_scan -> z_per (16).  A 1D CNN reads each row of the scan grid
(height and deck semantics across the y points), a GRU (hidden 32) runs along the rows from
the back of the grid to the front, and a linear head maps its last state to z_per.  The GRU
runs over the grid's rows within one observation, so the actor carries no hidden state
between time steps.
``IntrinsicEncoder`` e_enc: x_int (35) -> z_int, an MLP [128, 64, 16].
"""
from __future__ import annotations

import torch
import torch.nn as nn

from rsl_rl.modules import MLP


class ScanEncoder(nn.Module):
    def __init__(self, input_dim: int, rows: int, cols: int, channels: int = 2, conv_channels: int = 16,
                 hidden: int = 32, output_dim: int = 16):
        super().__init__()
        if input_dim != channels * rows * cols:
            raise ValueError(f"x_scan has {input_dim} values; expected {channels} x {rows} x {cols} "
                             f"(channels x scan.x_points x scan.y_points)")
        self.rows, self.cols, self.channels = rows, cols, channels
        self.conv = nn.Sequential(nn.Conv1d(channels, conv_channels, kernel_size=3, padding=1), nn.ELU(),
                                  nn.Conv1d(conv_channels, conv_channels, kernel_size=3, padding=1), nn.ELU())
        self.gru = nn.GRU(conv_channels * cols, hidden, batch_first=True)
        self.head = nn.Linear(hidden, output_dim)
        self.output_dim = output_dim

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        b = x.shape[0]
        # x_scan is [heights (rows*cols), semantics (rows*cols)], row-major over (x, y) points
        g = x.reshape(b, self.channels, self.rows, self.cols).permute(0, 2, 1, 3)       # (B, rows, C, cols)
        f = self.conv(g.reshape(b * self.rows, self.channels, self.cols))                # along y
        seq = f.reshape(b, self.rows, -1)
        _, h = self.gru(seq)                                                             # along x
        return self.head(h[-1])


class IntrinsicEncoder(nn.Module):
    def __init__(self, input_dim: int, hidden_dims=(128, 64), output_dim: int = 16, activation: str = "elu"):
        super().__init__()
        self.mlp = MLP(input_dim, output_dim, list(hidden_dims), activation)
        self.output_dim = output_dim

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.mlp(x)


ENCODERS = {"ScanEncoder": ScanEncoder, "IntrinsicEncoder": IntrinsicEncoder}
