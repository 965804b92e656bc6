"""The common 1D-CNN of the paper's sensor benchmark (Table III).

The paper gives no layer sizes; this is a small, conventional reconstruction:
two Conv1d+ReLU blocks over all channels of the modality ("same" padding), a
third conv, global max pooling over time (a transient anywhere in the window
counts), then a 2-layer head with dropout. Its input is any modality's channel set.
"""

from __future__ import annotations

from typing import Any, ClassVar

import torch
from torch import nn

from snapfit.models.base import TorchDetector
from snapfit.models.config import CNN1DParams, hparam_defaults


class CNN1DModule(nn.Module):
    def __init__(self, c_in: int, width: int, kernel: int, head: int, dropout: float) -> None:
        super().__init__()
        pad = kernel // 2
        self.features = nn.Sequential(
            nn.Conv1d(c_in, width, kernel, padding=pad),
            nn.ReLU(),
            nn.Conv1d(width, 2 * width, kernel, padding=pad),
            nn.ReLU(),
            nn.Conv1d(2 * width, 2 * width, 3, padding=1),
            nn.ReLU(),
            nn.AdaptiveMaxPool1d(1),
        )
        self.head = nn.Sequential(
            nn.Flatten(),
            nn.Linear(2 * width, head),
            nn.ReLU(),
            nn.Dropout(dropout),
            nn.Linear(head, 1),
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:  # [B, T, C] -> [B]
        return self.head(self.features(x.transpose(1, 2))).squeeze(-1)


class CNN1D(TorchDetector):
    name: ClassVar[str] = "cnn1d"
    defaults: ClassVar[dict[str, Any]] = hparam_defaults(CNN1DParams)

    def build(self) -> nn.Module:
        return CNN1DModule(len(self.channels), **self.hparams)
