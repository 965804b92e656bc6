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

``step_grads`` goes further: SnapNet's whole training step (encoder forward, pool, head,
loss, encoder backward) in one call of ``snapnet_step``, a few windows at a time so that
what the encoder's backward needs stays in L2, its gradients added straight into the
parameters' ``.grad`` (no autograd graph). Its floats are those of the encoder kernel +
``head_focal_loss`` + autograd's backward, bit for bit (the same test file shows it);
in one process, epochs alternating with that path: ~18 % more training windows/s
(README, "Measured performance").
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
    keep, att, head = _head_args(module, e.shape[0])
    return _HeadLoss.apply(e, y.to(torch.float32), keep, alpha, gamma, *att, *head)


def _head_args(module: torch.nn.Module, batch: int) -> tuple:
    """(dropout multiplier [batch, M] or None, the pool's weights or Nones, the head's)."""
    lin1, drop, lin2 = module.head[0], module.head[2], module.head[3]
    keep = None
    if drop.p > 0:  # nn.Dropout's own draw: bernoulli(1 - p), scaled by 1 / (1 - p)
        keep = torch.empty(batch, lin1.out_features).bernoulli_(1 - drop.p)
        keep.div_(1 - drop.p)
    if module.use_att:
        att = (module.att_w.weight, module.att_w.bias, module.att_u.weight[0])
    else:
        att = (None, None, None)
    return keep, att, (lin1.weight, lin1.bias, lin2.weight[0], lin2.bias)


#: windows per chunk of ``snapnet_step`` (head_kernel.c): a multiple of the kernel's
#: 4-sequence groups, so the chunked step computes the whole batch's floats; 4 windows'
#: kept states (0.9 MB at T = 50, 7 joints) stay in this core's 2 MB L2
STEP_CHUNK = 4


def _grad(p: torch.Tensor) -> torch.Tensor:
    """p's gradient buffer, which the kernel adds into (made, zero, when p has none)."""
    if p.grad is None:
        p.grad = torch.zeros_like(p)
    if not p.grad.is_contiguous():
        raise RuntimeError("SnapNet step kernel: a parameter's gradient is not contiguous")
    return p.grad


def step_ok(module: torch.nn.Module, xb: torch.Tensor) -> bool:
    """Whether ``step_grads`` can run this module's training step on ``xb``."""
    if module.conv is None or module.gru is None:
        return False
    raw = xb.new_empty(1, xb.shape[1])
    return fused_ok(module, xb) and gru_kernel.conv_fused_ok(module.conv, module.gru, raw)


def step_grads(
    module: torch.nn.Module, xb: torch.Tensor, y: torch.Tensor, alpha: float, gamma: float
) -> float:
    """The mean focal loss of ``module(xb)`` (train mode, xb [B, T, J]) against y, its
    gradient ADDED to every parameter's ``.grad``, as ``focal_loss(...).backward()``
    would: the whole step computed by the kernel a few windows at a time
    (``snapnet_step``), without autograd (no graph, no per-tensor gradient ops)."""
    B, T, J = xb.shape
    raw = xb.permute(0, 2, 1).reshape(B * J, T).contiguous()  # sequence b J + j: joint j
    keep, att, head = _head_args(module, B)
    conv, gru = module.conv, module.gru
    w_ih, w_hh = gru.weight_ih_l0, gru.weight_hh_l0
    F, K, H = conv.out_channels, conv.kernel_size[0], gru.hidden_size
    wa, ba, u = att
    w1, b1, w2, b2 = head
    detached = [conv.weight[:, 0].t(), conv.bias, w_ih.t(), gru.bias_ih_l0, w_hh.t(),
                gru.bias_hh_l0, w_hh, w_ih]  # fmt: skip
    # held while the kernel runs (a temporary's memory would be freed under it)
    enc = [w.detach().contiguous() for w in detached]
    hw = [None if w is None else w.detach().contiguous() for w in (wa, ba, u, w1, b1, w2)]
    # the conv's and GRU's weight gradients come transposed ([K, F], [F, 3H], [H, 3H])
    tg = [raw.new_zeros(K, F), raw.new_zeros(F, 3 * H), raw.new_zeros(H, 3 * H)]
    grads = [tg[0], _grad(conv.bias), tg[1], _grad(gru.bias_ih_l0), tg[2], _grad(gru.bias_hh_l0)]
    if wa is not None:
        grads += [_grad(module.att_w.weight), _grad(module.att_w.bias), _grad(module.att_u.weight)]
    else:
        grads += [None, None, None]
    lin1, lin2 = module.head[0], module.head[3]
    grads += [_grad(lin1.weight), _grad(lin1.bias), _grad(lin2.weight), _grad(lin2.bias)]
    yc = y.to(torch.float32).contiguous()
    loss = torch.empty(())
    rc = gru_kernel.library().snapnet_step(
        B, J, T - K + 1, H, F, K, STEP_CHUNK, _ptr(raw), *raw.stride(),
        *(_ptr(w) for w in enc), 0 if wa is None else wa.shape[0], w1.shape[0],
        *(_ptr(w) for w in hw), float(b2.detach()), _ptr(keep), _ptr(yc),
        float(alpha), float(gamma), _ptr(loss), *(_ptr(g) for g in grads),
    )  # fmt: skip
    gru_kernel._check(rc, "training step")
    _grad(conv.weight).add_(tg[0].t().unsqueeze(1))
    _grad(w_ih).add_(tg[1].t())
    _grad(w_hh).add_(tg[2].t())
    return float(loss)
