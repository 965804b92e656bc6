"""A fused CPU GRU layer for training and batch scoring: ``gru_sequence(gru, x)``.

Why: SnapNet and R-RNN spend most of their training time in ``nn.GRU``, whose CPU
forward and autograd backward run ~10 tensor ops per time step, each a pass over all
N sequences; at our sizes (H = 32, T' = 48, N = 448 per batch) the step is bound by
op overhead and memory traffic, not by arithmetic (issue 17's profile). The kernel in
``gru_kernel.c`` keeps one sequence's state and gates in L1 for all its steps and has a
hand-derived backward. It computes PyTorch's GRU equations on ``nn.GRU``'s own
parameters (state dicts are unchanged), so a checkpoint is the same with or without it
(``tests/models/test_gru_kernel.py`` compares outputs and gradients with ``nn.GRU``).

The C source is compiled once per machine with the system compiler (``cc``, ``gcc``
or ``$CC``; ``-O3 -march=native``, no fast-math) into ``cache_root()/kernels``, named by
the hash of source, flags and compiler, and loaded with ctypes. Without a compiler, for
non-float32 or non-CPU tensors, or with ``SNAPFIT_FUSED_GRU=0``, ``gru_sequence`` runs
``nn.GRU`` itself: same numbers up to float rounding, just slower. The kernel is
single-threaded (the benchmark runs one thread per job).
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile
from functools import lru_cache
from pathlib import Path

import torch
from torch import nn

SOURCE = Path(__file__).with_name("gru_kernel.c")
# Not -ffast-math: gcc 12 then links crtfastmath.o into the library, whose load switches
# subnormals off (FTZ/DAZ) for the whole process, numpy included. The flags below are
# -ffast-math's parts that the gate loops need to vectorise (reciprocal and reassociated
# arithmetic, no NaN/inf/errno care), without that process-wide side effect.
FLAGS = [
    "-O3", "-march=native", "-mprefer-vector-width=512", "-fno-math-errno",
    "-fno-trapping-math", "-ffinite-math-only", "-fno-signed-zeros", "-freciprocal-math",
    "-fassociative-math", "-fopenmp-simd", "-shared", "-fPIC",
]  # fmt: skip
_P = ctypes.POINTER(ctypes.c_float)


def _compiler() -> str | None:
    for cc in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if cc and shutil.which(cc):
            return shutil.which(cc)
    return None


@lru_cache(maxsize=1)
def library() -> ctypes.CDLL | None:
    """The compiled kernel, or None where it cannot be built (then nn.GRU runs)."""
    if os.environ.get("SNAPFIT_FUSED_GRU", "1") == "0":
        return None
    cc = _compiler()
    if cc is None:
        return None
    from snapfit.dataset.layout import cache_root

    src = SOURCE.read_bytes()
    tag = hashlib.sha256(src + " ".join([cc, *FLAGS]).encode()).hexdigest()[:16]
    out = cache_root() / "kernels" / f"gru-{tag}.so"
    if not out.exists():
        out.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(suffix=".so", dir=out.parent)
        os.close(fd)
        try:  # another process may build the same file: each writes its own, then renames
            subprocess.run(
                [cc, *FLAGS, "-o", tmp, str(SOURCE), "-lm"],
                check=True,
                capture_output=True,
                timeout=120,
            )
            os.replace(tmp, out)
        except (OSError, subprocess.SubprocessError):
            Path(tmp).unlink(missing_ok=True)
            return None
    lib = ctypes.CDLL(str(out))
    for f in (lib.gru_forward, lib.gru_backward):
        f.restype = ctypes.c_int
    L, i = ctypes.c_long, ctypes.c_int
    lib.gru_forward.argtypes = [i, i, i, i, _P, L, L, L, *[_P] * 9]
    lib.gru_backward.argtypes = [i, i, i, i, *[_P] * 13, L, L, L]
    return lib


def _ptr(t: torch.Tensor | None) -> _P | None:
    return None if t is None else ctypes.cast(t.data_ptr(), _P)


def _check(rc: int, what: str) -> None:
    if rc == 1:
        raise MemoryError(f"fused GRU {what}: out of memory")
    if rc != 0:
        raise RuntimeError(f"fused GRU {what}: hidden size is not a multiple of 16")


class _FusedGRU(torch.autograd.Function):
    """x [N, T, F] -> hs [N, T, H]; the GEMMs over all steps (x W_ih^T, dx, dW_ih,
    dW_hh) run in torch, the recurrence in the kernel."""

    @staticmethod
    def forward(ctx, x, w_ih, b_ih, w_hh, b_hh, last_only):  # noqa: ANN001, ANN205
        N, T, F = x.shape
        H = w_hh.shape[1]
        train = any(ctx.needs_input_grad)
        keep: list[torch.Tensor | None] = [None, None, None]  # scoring: nothing to keep
        if train:
            keep = [x.new_empty(N, T, 2 * H), x.new_empty(N, T, H), x.new_empty(N, T, H)]
        hs = x.new_empty(N, T, H) if train or not last_only else None
        hlast = x.new_empty(N, H) if hs is None else None
        # held while the kernel runs (a temporary's memory would be freed under it)
        wT = [w_ih.t().contiguous(), b_ih.contiguous(), w_hh.t().contiguous(), b_hh.contiguous()]
        rc = library().gru_forward(
            N, T, H, F, _ptr(x), *x.stride(), *(_ptr(w) for w in wT), _ptr(hs), _ptr(hlast),
            *(_ptr(k) for k in keep),
        )  # fmt: skip
        _check(rc, "forward")
        if train:
            ctx.save_for_backward(x, w_ih, w_hh, hs, *keep)
            ctx.last_only = last_only
        return hs[:, -1] if last_only else hs

    @staticmethod
    def backward(ctx, dout):  # noqa: ANN001, ANN205
        x, w_ih, w_hh, hs, rz, n, ghn = ctx.saved_tensors
        N, T, H = hs.shape
        F, G = x.shape[2], 3 * H
        dout = dout.contiguous()
        dhs, dlast = (None, dout) if ctx.last_only else (dout, None)
        dgi, dgh = hs.new_empty(N, T, G), hs.new_empty(N, T, G)
        db_ih, db_hh = hs.new_zeros(G), hs.new_zeros(G)
        # dx in the kernel, in x's own layout, when F fits its register blocks
        dx = torch.empty_like(x) if ctx.needs_input_grad[0] and F % 16 == 0 else None
        w = [w_hh.contiguous(), w_ih.contiguous()]  # held while the kernel runs
        rc = library().gru_backward(
            N, T, H, F, _ptr(dhs), _ptr(dlast), *(_ptr(v) for v in w), _ptr(hs), _ptr(rz),
            _ptr(n), _ptr(ghn), _ptr(dgi), _ptr(dgh), _ptr(db_ih), _ptr(db_hh), _ptr(dx),
            *(dx.stride() if dx is not None else (0, 0, 0)),
        )  # fmt: skip
        _check(rc, "backward")
        dgi = dgi.view(-1, G)
        if ctx.needs_input_grad[0] and dx is None:
            dx = (dgi @ w_ih).view(N, T, F)
        dw_ih = dgi.t() @ x.reshape(-1, F)
        h_prev = torch.cat([hs.new_zeros(N, 1, H), hs[:, :-1]], 1)  # the state each step read
        dw_hh = dgh.view(-1, G).t() @ h_prev.view(-1, H)
        return dx, dw_ih, db_ih, dw_hh, db_hh, None


def fused_ok(gru: nn.GRU, x: torch.Tensor) -> bool:
    """Whether the kernel can run this layer on this input."""
    return (
        gru.num_layers == 1
        and not gru.bidirectional
        and gru.bias
        and gru.batch_first
        and x.dtype == torch.float32
        and x.device.type == "cpu"
        and gru.hidden_size % 16 == 0  # the kernel's register blocks (BLK in the C file)
        and library() is not None
    )


def gru_sequence(gru: nn.GRU, x: torch.Tensor, last_only: bool = False) -> torch.Tensor:
    """Every hidden state ``[N, T, H]`` of a one-layer, batch-first ``nn.GRU`` over
    ``x [N, T, F]`` (any strides) from h = 0, i.e. ``gru(x)[0]``, or with ``last_only``
    the final state ``[N, H]``; computed by the fused kernel when it can."""
    if not fused_ok(gru, x):
        out = gru(x)[0]
        return out[:, -1] if last_only else out
    w = (gru.weight_ih_l0, gru.bias_ih_l0, gru.weight_hh_l0, gru.bias_hh_l0)
    return _FusedGRU.apply(x, *w, last_only)
