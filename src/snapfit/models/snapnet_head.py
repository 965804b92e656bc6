"""SnapNet's training loss from the joint embeddings on: the pool (attention over the
joints, or their mean), the head and the focal loss, with all their gradients, in one
call of ``head_kernel.c`` (built into the fused GRU kernel's library).

Why: after the fused encoder, these ~60 small tensor ops (forward and autograd's
backward) were ~1.2 ms of each 64-window batch on one thread, the largest part of an
epoch outside the encoder (issue 17's profile); the kernel computes the same equations
in ~0.1 ms. It runs only while training (grad enabled, module in train mode) and only
where the fused GRU encoder runs; scoring, checkpoints and the streamer use the module itself.
The dropout mask is drawn from torch's generator as ``nn.Dropout`` draws it.
``tests/models/test_snapnet_head.py`` compares the loss and every gradient with
autograd through the module.
"""

from __future__ import annotations

import torch

from snapfit.models import gru_kernel
from snapfit.models.gru_kernel import _ptr


class _HeadLoss(torch.autograd.Function):
    """(e [B, J, E], y [B], the pool's and head's weights) -> the mean focal loss; the
    gradients are computed with the loss and kept for backward."""

    @staticmethod
    def forward(ctx, e, y, keep, alpha, gamma, wa, ba, u, w1, b1, w2, b2):  # noqa: ANN001, ANN205
        B, J, E = e.shape
        M = w1.shape[0]
        att = wa is not None
        A = wa.shape[0] if att else 0
        e, y = e.contiguous(), y.contiguous()
        held = [w.contiguous() if w is not None else None for w in (wa, ba, u, w1, b1, w2)]
        grads = [torch.empty_like(w) if w is not None else None for w in (wa, ba, u, w1, b1, w2)]
        grads.append(torch.empty(1))  # d b2
        de = torch.empty_like(e)
        loss = torch.empty(())
        rc = gru_kernel.library().head_loss(
            B, J, E, A, M, _ptr(e), *(_ptr(w) for w in held[:5]), _ptr(held[5]),
            float(b2), _ptr(keep), _ptr(y), float(alpha), float(gamma), _ptr(loss), _ptr(de),
            *(_ptr(g) for g in grads),
        )  # fmt: skip
        if rc != 0:
            raise MemoryError("SnapNet head kernel: out of memory")
        ctx.grads = (de, *grads[:6], grads[6].reshape(1))
        return loss

    @staticmethod
    def backward(ctx, dloss):  # noqa: ANN001, ANN205
        de, dwa, dba, du, dw1, db1, dw2, db2 = (None if g is None else g * dloss for g in ctx.grads)
        return de, None, None, None, None, dwa, dba, du, dw1, db1, dw2, db2


def fused_ok(module: torch.nn.Module, e: torch.Tensor) -> bool:
    """Whether the kernel can compute this module's training loss from ``e``."""
    head = module.head
    return (
        module.training
        and torch.is_grad_enabled()
        and e.dtype == torch.float32
        and e.device.type == "cpu"
        and len(head) == 4
        and isinstance(head[1], torch.nn.ReLU)
        # with the fused encoder only: where nn.GRU runs, the head's ops are a small part
        # of a batch, and the library is then not built (or its build failure reported)
        # by the head alone
        and module.gru is not None
        and gru_kernel.fused_ok(module.gru, e)
    )


def head_focal_loss(
    module: torch.nn.Module, e: torch.Tensor, y: torch.Tensor, alpha: float, gamma: float
) -> torch.Tensor:
    """``focal_loss(module.head(module.pool(e)).squeeze(-1), y, alpha, gamma)`` for a
    module in train mode, computed by the kernel."""
    lin1, drop, lin2 = module.head[0], module.head[2], module.head[3]
    keep = None
    if drop.p > 0:  # nn.Dropout's own draw: bernoulli(1 - p), scaled by 1 / (1 - p)
        keep = torch.empty(e.shape[0], lin1.out_features).bernoulli_(1 - drop.p)
        keep.div_(1 - drop.p)
    if module.use_att:
        att = (module.att_w.weight, module.att_w.bias, module.att_u.weight[0])
    else:
        att = (None, None, None)
    return _HeadLoss.apply(
        e, y.to(torch.float32), keep, alpha, gamma, *att, lin1.weight, lin1.bias,
        lin2.weight[0], lin2.bias,
    )  # fmt: skip
