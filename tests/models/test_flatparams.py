"""Training through one parameter buffer (models/flatparams.py) ends with the same
parameters, bit for bit, as the per-tensor Adam loop it replaced."""

from __future__ import annotations

from contextlib import contextmanager

import pytest
import torch

import snapfit.models as M
from snapfit.models import base


class _PerTensor:
    """The loop before the buffer: Adam over each parameter, gradients set to None."""

    def __init__(self, module: torch.nn.Module) -> None:
        self.module = module
        self.params = list(module.parameters())

    def zero_grad(self) -> None:
        self.module.zero_grad(set_to_none=True)


@contextmanager
def _per_tensor(module: torch.nn.Module):
    yield _PerTensor(module)


@pytest.mark.parametrize("name", ["snapnet", "cnn1d"])
def test_one_buffer_trains_bit_for_bit_like_per_tensor_adam(
    name: str, window_sets: dict, monkeypatch: pytest.MonkeyPatch
) -> None:
    # d_h 16: the fused GRU kernel's own weight gradients go into the buffer too
    hp = {"d_c": 16, "d_h": 16, "d_att": 8, "head": 16} if name == "snapnet" else {}
    cfg = M.TrainConfig(epochs=2, patience=5, progress=False, threads=1, batch_size=16)
    flat = M.get(name, **hp)
    flat.fit(window_sets["train"], window_sets["val"], cfg)
    monkeypatch.setattr(base, "flat_parameters", _per_tensor)
    ref = M.get(name, **hp)
    ref.fit(window_sets["train"], window_sets["val"], cfg)
    a, b = flat.module.state_dict(), ref.module.state_dict()
    assert a.keys() == b.keys()
    moved = [k for k in a if not torch.equal(a[k], b[k])]
    assert not moved, f"parameters differ: {moved}"
    # the trained module owns its parameters again: none is a view of the buffer
    ptrs = [p.untyped_storage().data_ptr() for p in flat.module.parameters()]
    assert len(set(ptrs)) == len(ptrs)
    assert all(p.grad is None for p in flat.module.parameters())
