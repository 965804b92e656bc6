"""SnapNet's pool + head + focal loss in C (models/snapnet_head.py) against autograd
through the module: the loss and every gradient, with and without attention, with the
same dropout draw; and the whole training step in C, chunk by chunk (``step_grads``),
against the encoder + head kernels it replaces (bit for bit) and autograd."""

from __future__ import annotations

import pytest
import torch

import snapfit.models as M
from snapfit.models import gru_kernel, snapnet_head
from snapfit.models.focal import focal_loss
from snapfit.models.snapnet import SnapNetModule
from snapfit.models.snapnet_head import fused_ok, head_focal_loss, step_grads, step_ok

pytestmark = pytest.mark.skipif(gru_kernel.library() is None, reason="no C compiler here")


@pytest.mark.parametrize("attention", [True, False])
@pytest.mark.parametrize("dropout", [0.0, 0.2])
def test_loss_and_every_gradient_match_autograd(attention: bool, dropout: float) -> None:
    torch.manual_seed(0)
    m = SnapNetModule(
        d_c=16, kernel=3, d_h=32, d_att=24, head=40, dropout=dropout, attention=attention
    )
    m.train()
    e = (torch.randn(64, 7, 32) * 2).requires_grad_()
    y = (torch.rand(64) < 0.3).float()
    y[:3] = torch.tensor([0.0, 1.0, 0.25])  # a soft label takes the general formula too
    assert fused_ok(m, e)

    torch.manual_seed(1)  # the same dropout draw for both
    ref = focal_loss(m.head(m.pool(e)).squeeze(-1), y, 0.25, 2.0)
    ref_grads = torch.autograd.grad(ref * 3.0, [e, *m.parameters()], allow_unused=True)
    torch.manual_seed(1)
    got = head_focal_loss(m, e, y, 0.25, 2.0)
    got_grads = torch.autograd.grad(got * 3.0, [e, *m.parameters()], allow_unused=True)

    assert got.item() == pytest.approx(ref.item(), rel=1e-5)
    names = ["e", *(n for n, _ in m.named_parameters())]
    checked = 0
    for name, g, r in zip(names, got_grads, ref_grads, strict=True):
        if r is None:  # the encoder's weights: not reached from e
            assert g is None, name
            continue
        torch.testing.assert_close(g, r, rtol=1e-4, atol=1e-6, msg=name)
        checked += 1
    assert checked == (8 if attention else 5)  # e, the pool's 3, the head's 4


def test_not_used_for_scoring() -> None:
    m = SnapNetModule(d_c=16, kernel=3, d_h=32, d_att=24, head=40, dropout=0.2)
    e = torch.randn(4, 7, 32)
    m.eval()
    assert not fused_ok(m, e)
    m.train()
    with torch.no_grad():
        assert not fused_ok(m, e)


def _step_and_two_stage(m: SnapNetModule, xb: torch.Tensor, y: torch.Tensor) -> tuple:
    ps = list(m.parameters())
    for p in ps:
        p.grad = None
    torch.manual_seed(1)  # the same dropout draw for all
    got = step_grads(m, xb, y, 0.25, 2.0)
    got_grads = [p.grad.clone() for p in ps]
    torch.manual_seed(1)
    two = head_focal_loss(m, m.embed(xb), y, 0.25, 2.0)
    two_grads = torch.autograd.grad(two, ps)
    torch.manual_seed(1)
    ref = focal_loss(m(xb), y, 0.25, 2.0)
    ref_grads = torch.autograd.grad(ref, ps)
    return (got, got_grads), (two.item(), two_grads), (ref.item(), ref_grads)


@pytest.mark.parametrize("attention", [True, False])
@pytest.mark.parametrize("batch", [64, 10, 3])  # whole chunks, a partial last one, one
def test_the_chunked_step_is_the_two_kernels_bit_for_bit(attention: bool, batch: int) -> None:
    torch.manual_seed(0)
    m = SnapNetModule(d_c=32, kernel=3, d_h=32, d_att=16, head=64, dropout=0.2, attention=attention)
    m.train()
    xb = torch.randn(batch, 50, 7)
    y = (torch.rand(batch) < 0.3).float()
    assert step_ok(m, xb)
    (got, got_g), (two, two_g), (ref, ref_g) = _step_and_two_stage(m, xb, y)
    names = [n for n, _ in m.named_parameters()]
    assert got == two
    for name, g, t in zip(names, got_g, two_g, strict=True):
        assert torch.equal(g, t), name
    assert got == pytest.approx(ref, rel=1e-5)
    for name, g, r in zip(names, got_g, ref_g, strict=True):
        torch.testing.assert_close(g, r, rtol=1e-4, atol=1e-6, msg=name)


@pytest.mark.parametrize("chunk", [8, 64])
def test_the_chunk_size_does_not_change_a_float(
    chunk: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    torch.manual_seed(0)
    m = SnapNetModule(d_c=32, kernel=3, d_h=32, d_att=16, head=64, dropout=0.2)
    m.train()
    xb, y = torch.randn(64, 50, 7), (torch.rand(64) < 0.3).float()
    (a, a_g), _, _ = _step_and_two_stage(m, xb, y)
    monkeypatch.setattr(snapnet_head, "STEP_CHUNK", chunk)
    (b, b_g), _, _ = _step_and_two_stage(m, xb, y)
    assert a == b
    assert all(torch.equal(g, h) for g, h in zip(a_g, b_g, strict=True))


def test_training_through_the_step_ends_where_the_two_kernels_do(
    window_sets: dict, monkeypatch: pytest.MonkeyPatch
) -> None:
    cfg = M.TrainConfig(epochs=2, patience=5, progress=False, threads=1, batch_size=16)
    hp = {"d_c": 16, "d_h": 16, "d_att": 8, "head": 16}
    calls = []
    real = snapnet_head.step_grads
    monkeypatch.setattr(snapnet_head, "step_grads", lambda *a: calls.append(1) or real(*a))
    fused = M.get("snapnet", **hp)
    fused.fit(window_sets["train"], window_sets["val"], cfg)
    assert calls  # the step ran (d_h 16 and d_c 16 take the kernel's general widths)
    monkeypatch.setattr(snapnet_head, "step_ok", lambda module, xb: False)
    ref = M.get("snapnet", **hp)
    ref.fit(window_sets["train"], window_sets["val"], cfg)
    a, b = fused.module.state_dict(), ref.module.state_dict()
    assert not [k for k in a if not torch.equal(a[k], b[k])]
