"""The naive reference of issue 17: SnapNet's architecture as anyone would first write it
in plain PyTorch, trained by a plain loop. Used ONLY by ``speed models`` to put our
training throughput beside it, measured in the same run; nothing else imports it.

Same architecture and sizes as ``models/snapnet.py`` (9,729 parameters at 7 joints):
per-joint shared Conv1d 1->32 k3 + ReLU, ``nn.GRU`` 32 over the B*J sequences, attention
across joints, head 32->64->1 with dropout 0.2; sigmoid focal loss (alpha 0.25, gamma
2), Adam 1e-3, batch 64, the whole training split pre-normalised in one tensor.
"""

from __future__ import annotations

import time

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn


class NaiveSnapNet(nn.Module):
    def __init__(self, d_c: int = 32, d_h: int = 32, d_att: int = 32, head: int = 64) -> None:
        super().__init__()
        self.conv = nn.Conv1d(1, d_c, 3)
        self.gru = nn.GRU(d_c, d_h, batch_first=True)
        self.att_w = nn.Linear(d_h, d_att)
        self.att_u = nn.Linear(d_att, 1, bias=False)
        self.head = nn.Sequential(
            nn.Linear(d_h, head), nn.ReLU(), nn.Dropout(0.2), nn.Linear(head, 1)
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:  # [B, T, J] -> logits [B]
        B, T, J = x.shape
        s = F.relu(self.conv(x.permute(0, 2, 1).reshape(B * J, 1, T))).transpose(1, 2)
        _, h = self.gru(s)
        e = h[-1].reshape(B, J, -1)
        a = torch.softmax(self.att_u(torch.tanh(self.att_w(e))), dim=1)
        return self.head((a * e).sum(1)).squeeze(-1)


def focal(logits: torch.Tensor, y: torch.Tensor, alpha: float = 0.25, gamma: float = 2.0):
    p = torch.sigmoid(logits)
    ce = F.binary_cross_entropy_with_logits(logits, y, reduction="none")
    pt = p * y + (1 - p) * (1 - y)
    return ((alpha * y + (1 - alpha) * (1 - y)) * (1 - pt) ** gamma * ce).mean()


def train_epoch(z: np.ndarray, y: np.ndarray, seed: int = 0, batch: int = 64) -> dict:
    """One epoch of the naive loop over normalised windows ``z [N, T, J]``; returns
    its wall time, windows/s and parameter count."""
    torch.manual_seed(seed)
    model = NaiveSnapNet()
    opt = torch.optim.Adam(model.parameters(), lr=1e-3)
    x, t = torch.from_numpy(np.ascontiguousarray(z, np.float32)), torch.from_numpy(y)
    t = t.float()
    model.train()
    t0 = time.perf_counter()
    for idx in torch.randperm(len(x)).split(batch):
        loss = focal(model(x[idx]), t[idx])
        opt.zero_grad()
        loss.backward()
        opt.step()
    dt = time.perf_counter() - t0
    return {
        "epoch_s": dt,
        "windows_per_s": len(x) / dt,
        "params": sum(p.numel() for p in model.parameters()),
    }
