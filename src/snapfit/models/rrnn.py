"""R-RNN baseline (Cui et al. 2023), a documented reconstruction.

The paper describes it only as a recent, more computationally intensive
recurrent model. We build a residual recurrent network over all channels:
a linear input projection to ``width``, ``layers`` stacked GRU layers each
wrapped as x <- x + GRU(LayerNorm(x)) (residual over time steps), and a head
on the last time step. At the defaults (width 64, 3 layers) it has ~8x
SnapNet's parameters and 3x its sequential depth, and it has no incremental
streaming form here: each 100 Hz step re-runs the whole window.
"""

from __future__ import annotations

from typing import Any, ClassVar

import torch
from torch import nn

from snapfit.models.base import TorchDetector
from snapfit.models.config import RRNNParams, hparam_defaults
from snapfit.models.gru_kernel import gru_sequence


class RRNNModule(nn.Module):
    def __init__(self, c_in: int, width: int, layers: int, head: int, dropout: float) -> None:
        super().__init__()
        self.proj = nn.Linear(c_in, width)
        self.norms = nn.ModuleList(nn.LayerNorm(width) for _ in range(layers))
        self.grus = nn.ModuleList(nn.GRU(width, width, batch_first=True) for _ in range(layers))
        self.head = nn.Sequential(
            nn.Linear(width, head), nn.ReLU(), nn.Dropout(dropout), nn.Linear(head, 1)
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:  # [B, T, C] -> [B]
        h = self.proj(x)
        for norm, gru in zip(self.norms, self.grus, strict=True):
            h = h + gru_sequence(gru, norm(h))  # nn.GRU's outputs, fused kernel on CPU
        return self.head(h[:, -1]).squeeze(-1)


class RRNN(TorchDetector):
    name: ClassVar[str] = "rrnn"
    defaults: ClassVar[dict[str, Any]] = hparam_defaults(RRNNParams)

    def build(self) -> nn.Module:
        return RRNNModule(len(self.channels), **self.hparams)
