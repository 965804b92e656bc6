"""A fused CPU GRU layer for training and batch scoring: ``gru_sequence(gru, x)``, and
SnapNet's whole per-joint encoder (Conv1d 1->F + ReLU + GRU): ``conv_gru_sequence``.

Why: SnapNet and R-RNN spend most of their training time in ``nn.GRU``, whose CPU
forward and autograd backward run ~10 tensor ops per time step, each a pass over all
N sequences; at our sizes (H = 32, T' = 48, N = 448 per batch) the step is bound by
op overhead and memory traffic, not by arithmetic (issue 17's profile). The kernel in
``gru_kernel.c`` keeps a group of sequences' states and gates in L1 for all their
steps (4 sequences share each weight-row load) and has a hand-derived backward that
also accumulates every weight gradient, so no [N, T, 3H] array goes through memory;
SnapNet's conv outputs are computed inside it (and recomputed in backward). It computes
PyTorch's GRU (and Conv1d) equations on the modules' own parameters (state dicts are
unchanged), so a checkpoint is the same with or without it
(``tests/models/test_gru_kernel.py`` compares outputs and every gradient with
``nn.GRU`` and ``nn.Conv1d``).

The C source is compiled once per machine with the system compiler (``cc``, ``gcc``
or ``$CC``; ``-O3 -march=native``, no fast-math) into ``cache_root()/kernels``, named by
the hash of source, flags and compiler, and loaded with ctypes. Without a compiler, for
non-float32 or non-CPU tensors, or with ``SNAPFIT_FUSED_GRU=0``, ``gru_sequence`` runs
``nn.GRU`` (and ``conv_gru_sequence`` the conv + ReLU + ``nn.GRU``) itself: same numbers
up to float rounding, just slower. The kernel is
single-threaded (the benchmark runs one thread per job).
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import platform
import shutil
import subprocess
import tempfile
import warnings
from functools import lru_cache
from pathlib import Path

import torch
from torch import nn

SOURCE = Path(__file__).with_name("gru_kernel.c")
#: built into the same library: SnapNet's pool + head + focal loss (models/snapnet_head.py)
HEAD_SOURCE = Path(__file__).with_name("head_kernel.c")
#: the entry points both C files declare from (part of the build's hash)
HEADER = Path(__file__).with_name("gru_kernel.h")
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
COMPILE_TIMEOUT_S = 900


def _compiler() -> str | None:
    for cc in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if cc and shutil.which(cc):
            return shutil.which(cc)
    return None


def _cpu_flags() -> str:
    """This CPU's model and instruction-set flags (Linux), else its platform name."""
    try:
        info = Path("/proc/cpuinfo").read_text().splitlines()
    except OSError:
        return platform.processor() or platform.machine()
    keep = [line for line in info if line.startswith(("model name", "flags"))]
    return " ".join(dict.fromkeys(keep))  # one per distinct line (every core repeats them)


@lru_cache(maxsize=1)
def library() -> ctypes.CDLL | None:
    """The compiled kernel, or None where it cannot be built (then nn.GRU runs)."""
    if os.environ.get("SNAPFIT_FUSED_GRU", "1") == "0":
        return None
    cc = _compiler()
    if cc is None:
        return None
    from snapfit.dataset.layout import cache_root

    src = SOURCE.read_bytes() + HEAD_SOURCE.read_bytes() + HEADER.read_bytes()
    # -march=native: a library built on one CPU must not be loaded on another
    build = " ".join([cc, *FLAGS, _cpu_flags()])
    tag = hashlib.sha256(src + build.encode()).hexdigest()[:16]
    out = cache_root() / "kernels" / f"gru-{tag}.so"
    if not out.exists():
        out.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(suffix=".so", dir=out.parent)
        os.close(fd)
        try:  # another process may build the same file: each writes its own, then renames
            subprocess.run(
                [cc, *FLAGS, "-o", tmp, str(SOURCE), str(HEAD_SOURCE), "-lm"],
                check=True,
                capture_output=True,
                # ~11 s of CPU; generous, for a machine busy with other jobs
                timeout=COMPILE_TIMEOUT_S,
            )
            os.replace(tmp, out)
        except (OSError, subprocess.SubprocessError) as e:
            Path(tmp).unlink(missing_ok=True)
            # say so once: training still runs (nn.GRU), several times slower
            why = "timed out" if isinstance(e, subprocess.TimeoutExpired) else type(e).__name__
            warnings.warn(
                f"fused GRU kernel not built with {cc} ({why}): nn.GRU runs instead", stacklevel=2
            )
            return None
    lib = ctypes.CDLL(str(out))
    for f in (lib.gru_forward, lib.gru_backward):
        f.restype = ctypes.c_int
    L, i = ctypes.c_long, ctypes.c_int
    lib.gru_forward.argtypes = [i, i, i, i, i, _P, L, L, L, *[_P] * 11]
    lib.gru_backward.argtypes = [i, i, i, i, i, *[_P] * 9, L, L, L, *[_P] * 9, L, L, L]
    lib.gru_forward_gi.restype = ctypes.c_int
    lib.gru_forward_gi.argtypes = [i, i, i, _P, L, L, _P, _P, _P]
    f = ctypes.c_float
    lib.head_loss.restype = ctypes.c_int
    lib.head_loss.argtypes = [i, i, i, i, i, *[_P] * 7, f, _P, _P, f, f, *[_P] * 9]
    lib.snapnet_step.restype = ctypes.c_int
    lib.snapnet_step.argtypes = [
        *[i] * 7, _P, L, L, *[_P] * 8, i, i, *[_P] * 6, f, _P, _P, f, f, *[_P] * 14
    ]  # fmt: skip
    return lib


def _ptr(t: torch.Tensor | None) -> _P | None:
    return None if t is None else ctypes.cast(t.data_ptr(), _P)


def _check(rc: int, what: str) -> None:
    if rc == 1:
        raise MemoryError(f"fused GRU {what}: out of memory")
    if rc != 0:
        raise RuntimeError(f"fused GRU {what}: hidden size is not a multiple of its block")


def _run_forward(ctx, x, conv, w_ih, b_ih, w_hh, b_hh, last_only, T):  # noqa: ANN001, ANN202
    """The kernel's forward over x (strided GRU input, or raw samples when ``conv`` is
    (weight [F, 1, K], bias [F])); keeps what backward needs on ctx when training, and
    with ctx None (scoring, no autograd) keeps nothing."""
    N, H, F = x.shape[0], w_hh.shape[1], w_ih.shape[1]
    train = ctx is not None and any(ctx.needs_input_grad)
    keep: list[torch.Tensor | None] = [None, None, None]  # scoring: nothing to keep
    if train:
        keep = [x.new_empty(N, T, 2 * H), x.new_empty(N, T, H), x.new_empty(N, T, H)]
    hs = x.new_empty(N, T, H) if train or not last_only else None
    hlast = x.new_empty(N, H) if hs is None else None
    # held while the kernel runs (a temporary's memory would be freed under it)
    cw = [None, None] if conv is None else [conv[0][:, 0].t().contiguous(), conv[1].contiguous()]
    wT = [w_ih.t().contiguous(), b_ih.contiguous(), w_hh.t().contiguous(), b_hh.contiguous()]
    K = 1 if conv is None else conv[0].shape[2]
    strides = (*x.stride(), 0) if conv is not None else x.stride()
    rc = library().gru_forward(
        N, T, H, F, K, _ptr(x), *strides, *(_ptr(c) for c in cw), *(_ptr(w) for w in wT),
        _ptr(hs), _ptr(hlast), *(_ptr(k) for k in keep),
    )  # fmt: skip
    _check(rc, "forward")
    if train:
        ctx.save_for_backward(x, w_ih, w_hh, hs, *keep, *cw)
        ctx.last_only, ctx.conv, ctx.strides, ctx.K = last_only, conv is not None, strides, K
    if hs is None:
        return hlast
    return hs[:, -1] if last_only else hs


def _run_backward(ctx, dout):  # noqa: ANN001, ANN202
    """All the gradients from the kernel's backward: (dx or None, dW_ih, db_ih, dW_hh,
    db_hh, dconv_w or None, dconv_b or None)."""
    x, w_ih, w_hh, hs, rz, n, ghn, cwT, cb = ctx.saved_tensors
    N, T, H = hs.shape
    F, G, K = w_ih.shape[1], 3 * H, ctx.K
    dout = dout.contiguous()
    dhs, dlast = (None, dout) if ctx.last_only else (dout, None)
    dwihT, dwhhT = hs.new_zeros(F, G), hs.new_zeros(H, G)
    db_ih, db_hh = hs.new_zeros(G), hs.new_zeros(G)
    dcwT, dcb = (hs.new_zeros(K, F), hs.new_zeros(F)) if ctx.conv else (None, None)
    # dx in x's own layout (the raw samples under a conv need none)
    dx = torch.empty_like(x) if not ctx.conv and ctx.needs_input_grad[0] else None
    w = [w_hh.contiguous(), w_ih.contiguous()]  # held while the kernel runs
    rc = library().gru_backward(
        N, T, H, F, K, _ptr(dhs), _ptr(dlast), *(_ptr(v) for v in w), _ptr(hs), _ptr(rz),
        _ptr(n), _ptr(ghn), _ptr(x), *ctx.strides, _ptr(cwT), _ptr(cb), _ptr(dwihT),
        _ptr(dwhhT), _ptr(db_ih), _ptr(db_hh), _ptr(dcwT), _ptr(dcb), _ptr(dx),
        *(dx.stride() if dx is not None else (0, 0, 0)),
    )  # fmt: skip
    _check(rc, "backward")
    dcw = None if dcwT is None else dcwT.t().unsqueeze(1)
    return dx, dwihT.t(), db_ih, dwhhT.t(), db_hh, dcw, dcb


class _FusedGRU(torch.autograd.Function):
    """x [N, T, F] (any strides) -> hs [N, T, H], or the final state [N, H]."""

    @staticmethod
    def forward(ctx, x, w_ih, b_ih, w_hh, b_hh, last_only):  # noqa: ANN001, ANN205
        return _run_forward(ctx, x, None, w_ih, b_ih, w_hh, b_hh, last_only, x.shape[1])

    @staticmethod
    def backward(ctx, dout):  # noqa: ANN001, ANN205
        return (*_run_backward(ctx, dout)[:5], None)


class _FusedConvGRU(torch.autograd.Function):
    """Raw one-channel samples x [N, T] -> Conv1d(1, F, K) -> ReLU -> GRU: hs [N, T-K+1,
    H] or the final state; the conv's outputs are never stored (backward recomputes
    them), and its weight gradients come from the same kernel pass."""

    @staticmethod
    def forward(ctx, x, cw, cb, w_ih, b_ih, w_hh, b_hh, last_only):  # noqa: ANN001, ANN205
        T = x.shape[1] - cw.shape[2] + 1
        return _run_forward(ctx, x, (cw, cb), w_ih, b_ih, w_hh, b_hh, last_only, T)

    @staticmethod
    def backward(ctx, dout):  # noqa: ANN001, ANN205
        _, dw_ih, db_ih, dw_hh, db_hh, dcw, dcb = _run_backward(ctx, dout)
        return None, dcw, dcb, dw_ih, db_ih, dw_hh, db_hh, None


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
    if not torch.is_grad_enabled():  # scoring: no graph, so nothing kept for a backward
        return _run_forward(None, x, None, *w, last_only, x.shape[1])
    return _FusedGRU.apply(x, *w, last_only)


def recurrent_weights(gru: nn.GRU) -> tuple[torch.Tensor, torch.Tensor]:
    """W_hh^T [H, 3H] and b_hh, contiguous, as ``gru_from_gates`` takes them (a copy:
    prepared once per streamer or per scored recording, not once per step)."""
    return gru.weight_hh_l0.detach().t().contiguous(), gru.bias_hh_l0.detach().contiguous()


def gru_from_gates(
    hh: tuple[torch.Tensor, torch.Tensor], gi: torch.Tensor, n_seq: int, steps: int,
    sgn: int, sgt: int,
) -> torch.Tensor:  # fmt: skip
    """Final states ``[n_seq, H]`` of a GRU (its ``recurrent_weights`` ``hh``) from h = 0
    over ``steps`` steps whose input pre-activations (x W_ih^T + b_ih, [3H]) sequence s
    reads at step t from contiguous ``gi``'s storage at ``s * sgn + t * sgt``:
    overlapping windows of one recording share those rows (``SnapNet._proba_rows``).
    Scoring only, fused kernel only (``fused_ok``); the caller keeps ``gi`` covering
    every row it names."""
    whT, bhh = hh
    H = whT.shape[0]
    hlast = gi.new_empty(n_seq, H)
    rc = library().gru_forward_gi(
        n_seq, steps, H, _ptr(gi), sgn, sgt, _ptr(whT), _ptr(bhh), _ptr(hlast)
    )
    _check(rc, "forward from gates")
    return hlast


def conv_fused_ok(conv: nn.Conv1d, gru: nn.GRU, x: torch.Tensor) -> bool:
    """Whether the kernel can also run the one-channel "valid" conv in front of ``gru``."""
    return (
        conv.in_channels == 1
        and conv.out_channels == gru.input_size
        and conv.out_channels % 16 == 0  # its gradient runs in the kernel's register blocks
        and conv.stride == (1,)
        and conv.padding == (0,)
        and conv.dilation == (1,)
        and conv.groups == 1
        and conv.bias is not None
        and x.dim() == 2
        and x.shape[1] >= conv.kernel_size[0]
        and fused_ok(gru, x)
    )


def conv_gru_sequence(
    conv: nn.Conv1d, gru: nn.GRU, x: torch.Tensor, last_only: bool = False
) -> torch.Tensor:
    """``gru(relu(conv(x[:, None])).transpose(1, 2))[0]`` (or its final state) for raw
    one-channel sequences ``x [N, T]``: SnapNet's per-joint encoder, with the conv's
    outputs computed inside the fused kernel (never stored) when it can."""
    if not conv_fused_ok(conv, gru, x):
        return gru_sequence(gru, torch.relu(conv(x[:, None])).transpose(1, 2), last_only)
    w = (gru.weight_ih_l0, gru.bias_ih_l0, gru.weight_hh_l0, gru.bias_hh_l0)
    if not torch.is_grad_enabled():  # scoring: no graph, so nothing kept for a backward
        T = x.shape[1] - conv.kernel_size[0] + 1
        return _run_forward(None, x, (conv.weight, conv.bias), *w, last_only, T)
    return _FusedConvGRU.apply(x, conv.weight, conv.bias, *w, last_only)
