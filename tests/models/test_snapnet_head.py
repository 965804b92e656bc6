"""SnapNet's pool + head + focal loss in C (models/snapnet_head.py) against autograd
through the module: the loss and every gradient, with and without attention, with the
same dropout draw."""

from __future__ import annotations

import pytest
import torch

from snapfit.models import gru_kernel
from snapfit.models.focal import focal_loss
from snapfit.models.snapnet import SnapNetModule
from snapfit.models.snapnet_head import fused_ok, head_focal_loss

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
