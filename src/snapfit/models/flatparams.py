"""All of a module's parameters, and their gradients, as views into one buffer each,
for the training loop: the optimiser then steps ONE tensor.

Why: on one CPU thread, ``torch.optim.Adam`` over SnapNet's 13 parameter tensors
costs ~0.56 ms a step (a dozen small ops per tensor, each mostly dispatch overhead),
~5 % of a training epoch; over their 9,729 floats as one tensor it is ~0.12 ms, and
zeroing the gradients is one op instead of thirteen. Adam's update is elementwise and
a gradient accumulated into a zeroed buffer is the gradient itself (0 + g = g), so the
parameters a run ends with are bit-for-bit those of the per-tensor loop
(``tests/models/test_flatparams.py`` trains both ways and compares them).

While the context is open each parameter's ``.data`` and ``.grad`` are views into
``flat`` and ``flat.grad``; on exit every parameter gets its own storage back (a
checkpoint's tensors share no memory) and no gradient.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import torch
from torch import nn


class FlatParams:
    """What the training loop uses: ``params`` for the optimiser, ``zero_grad()``."""

    def __init__(self, module: nn.Module) -> None:
        self.members = [p for p in module.parameters() if p.requires_grad]
        self.flat = nn.Parameter(torch.cat([p.detach().reshape(-1) for p in self.members]))
        self.flat.grad = torch.zeros_like(self.flat)
        offset = 0
        for p in self.members:
            n = p.numel()
            p.data = self.flat.data[offset : offset + n].view_as(p)
            # autograd accumulates into an existing .grad in place: into the buffer
            p.grad = self.flat.grad[offset : offset + n].view_as(p)
            offset += n
        self.params = [self.flat]

    def zero_grad(self) -> None:
        self.flat.grad.zero_()

    def release(self) -> None:
        for p in self.members:
            p.data = p.data.clone()
            p.grad = None


@contextmanager
def flat_parameters(module: nn.Module) -> Iterator[FlatParams]:
    buf = FlatParams(module)
    try:
        yield buf
    finally:
        buf.release()
