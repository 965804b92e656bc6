"""Binary focal loss (Lin et al. 2017), the paper's alpha=0.25, gamma=2."""

from __future__ import annotations

import torch
import torch.nn.functional as F


def focal_loss(
    logits: torch.Tensor, y: torch.Tensor, alpha: float = 0.25, gamma: float = 2.0
) -> torch.Tensor:
    """Mean of -alpha y (1-p)^g log p - (1-alpha)(1-y) p^g log(1-p), computed from logits.

    ``binary_cross_entropy_with_logits`` gives -log p_t stably; p_t is the
    probability of the true class.
    """
    y = y.to(logits.dtype)
    ce = F.binary_cross_entropy_with_logits(logits, y, reduction="none")
    p = torch.sigmoid(logits)
    p_t = p * y + (1 - p) * (1 - y)
    a_t = alpha * y + (1 - alpha) * (1 - y)
    return (a_t * (1 - p_t) ** gamma * ce).mean()
