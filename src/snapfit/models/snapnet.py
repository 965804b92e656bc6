"""SnapNet (the paper's "Model Architecture") and its Table V ablations.

Per joint n: shared Conv1d(1 -> d_c, kernel k) + ReLU -> GRU(d_c -> d_h), final
hidden state h_n -> attention across joints (e_n = u^T tanh(W h_n + b), softmax)
-> head. Defaults follow the authors' public implementation: conv 1->32, k=3,
GRU 32, head 32->64->1 with dropout 0.2.

The convolution is "valid" (no padding), so window feature t depends only on
samples inside the window; that is what makes the streaming form exact: a new
sample yields one new conv output shared by every window containing it, and we
keep T' = T-k+1 GRU states in flight, one per window still being filled. Each
step advances all of them by one GRU step (one batched matmul), starts a fresh
state, and finishes the state that started T'-1 outputs ago — the same numbers
as running the GRU over that window from h=0. Where the fused GRU kernel runs,
``SnapNet.streamer()`` keeps one row of input projections per sample instead and runs
the kernel's recurrence over the newest window (faster there, see its docstring).

Ablations: ``attention=False`` (mean over joints), ``gru=False`` (max over time
of the CNN features), ``cnn=False`` (GRU on the raw normalised velocities).
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from snapfit.errors import SnapfitError
from snapfit.loaders.windows import WindowSet
from snapfit.models import gru_kernel, snapnet_head
from snapfit.models.base import SlidingRows, Streamer, TorchDetector
from snapfit.models.config import SnapNetParams, TrainConfig, hparam_defaults
from snapfit.models.flatparams import FlatParams
from snapfit.models.focal import focal_loss
from snapfit.models.gru_kernel import conv_gru_sequence, gru_sequence
from snapfit.models.scores import normed_stream, read_off, stream_windows

#: a window set is scored through its trials' streams when it holds at least this share
#: of their stride-1 windows: a stream cost 0.52-0.65 of scoring its windows one by one
#: (401 windows of a random SnapNet, 6 runs, 1 thread, AMD Zen 3:
#: ``python docs/measurements/shared_rows/cost.py``)
STREAM_SHARE = 0.6


class SnapNetModule(nn.Module):
    def __init__(
        self,
        # hyper-parameters: SnapNetParams (models/config.py) holds their values
        *,
        d_c: int,
        kernel: int,
        d_h: int,
        d_att: int,
        head: int,
        dropout: float,
        cnn: bool = True,
        gru: bool = True,
        attention: bool = True,
    ) -> None:
        super().__init__()
        if not (cnn or gru):
            raise SnapfitError("snapnet needs at least one of the CNN and GRU encoders")
        self.use_cnn, self.use_gru, self.use_att = cnn, gru, attention
        self.kernel = kernel if cnn else 1
        self.conv = nn.Conv1d(1, d_c, kernel) if cnn else None
        feat = d_c if cnn else 1
        self.gru = nn.GRU(feat, d_h, batch_first=True) if gru else None
        emb = d_h if gru else d_c
        if attention:
            self.att_w = nn.Linear(emb, d_att)
            self.att_u = nn.Linear(d_att, 1, bias=False)
        self.head = nn.Sequential(
            nn.Linear(emb, head), nn.ReLU(), nn.Dropout(dropout), nn.Linear(head, 1)
        )

    def embed(self, x: torch.Tensor) -> torch.Tensor:
        """[B, T, J] -> joint embeddings [B, J, E]."""
        B, T, J = x.shape
        s = x.permute(0, 2, 1).reshape(B * J, 1, T)
        if self.conv is not None and self.gru is not None:
            # conv + ReLU + GRU in one fused kernel on CPU (nn modules without it)
            e = conv_gru_sequence(self.conv, self.gru, s[:, 0], last_only=True)
            return e.reshape(B, J, -1)
        if self.conv is not None:
            s = F.relu(self.conv(s))  # [BJ, d_c, T']
        s = s.transpose(1, 2)  # [BJ, T', F]
        # the GRU's final state (by the fused kernel on CPU), or max over time without it
        e = s.amax(1) if self.gru is None else gru_sequence(self.gru, s, last_only=True)
        return e.reshape(B, J, -1)

    def pool(self, e: torch.Tensor) -> torch.Tensor:
        if not self.use_att:
            return e.mean(1)
        score = self.att_u(torch.tanh(self.att_w(e)))  # [B, J, 1]
        return (torch.softmax(score, dim=1) * e).sum(1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.head(self.pool(self.embed(x))).squeeze(-1)


class SnapNet(TorchDetector):
    name: ClassVar[str] = "snapnet"
    variant: ClassVar[dict[str, bool]] = {}
    defaults: ClassVar[dict[str, Any]] = hparam_defaults(SnapNetParams)

    def build(self) -> nn.Module:
        return SnapNetModule(**self.hparams, **self.variant)

    def streamer(self) -> Streamer:
        """Where the fused kernel runs, the row streamer (each sample's conv output and
        input projection once, the kernel's recurrence over the newest window's rows):
        p50/p99 0.20/0.39 ms here (AMD Zen 3), against 0.77/1.30 for the incremental numpy
        streamer, which advances T' windows' states per sample in ~10 numpy ops on
        [T', J, 3H] arrays, and 0.50/0.84 for rescoring the whole window through the
        kernel (`speed models`' side-by-side table). Without the kernel (or without a
        GRU) the incremental streamer runs."""
        gru = self.module.gru
        if gru is not None and gru_kernel.fused_ok(gru, torch.empty(1, 1, gru.input_size)):
            return SnapNetRowStreamer(self)
        return SnapNetStreamer(self)

    def _shares_rows(self, x: torch.Tensor) -> bool:
        """Whether overlapping windows of the rows ``x [J, n]`` can share their conv and
        input projection (``_proba_rows``): the fused kernel runs this encoder."""
        m = self.module
        return (
            m.conv is not None and m.gru is not None and gru_kernel.conv_fused_ok(m.conv, m.gru, x)
        )

    @torch.inference_mode()
    def _proba_rows(self, z: np.ndarray, batch: int = TrainConfig.eval_batch) -> np.ndarray:
        """Every stride-1 window of ``z [n, J]``: a window starting one row later runs its
        GRU over the same conv outputs one step earlier, so the conv + ReLU and the input
        projection x W_ih^T + b_ih run once per row (torch: conv1d, addmm) and the kernel
        reads each window's steps off those rows (``gru_from_gates``): per window, the
        recurrence only. The same numbers as the window by window path up to float
        rounding (the conv and projection sum in another order)."""
        m = self.module
        T, (n, J) = self.window, z.shape
        if n < T or not self._shares_rows(torch.empty(J, T)):
            return super()._proba_rows(z, batch)
        x = torch.from_numpy(np.ascontiguousarray(z.T, np.float32))  # [J, n]
        m.eval()
        gru = m.gru
        H, steps = gru.hidden_size, T - m.kernel + 1
        G, nw, out = 3 * H, n - T + 1, []
        hh = gru_kernel.recurrent_weights(gru)
        span = 8 * batch  # windows per chunk: its rows of projections stay a few MB
        for w0 in range(0, nw, span):
            nb = min(span, nw - w0)
            c = torch.relu(m.conv(x[None, :, w0 : w0 + nb + T - 1].transpose(0, 1)))
            rows = c.permute(2, 0, 1).reshape(-1, c.shape[1])  # output tau of joint j: tau J + j
            gi = torch.addmm(gru.bias_ih_l0, rows, gru.weight_ih_l0.t()).contiguous()
            # sequence w J + j (w in the chunk) reads row (w + t) J + j at step t: s G + t J G
            h = gru_kernel.gru_from_gates(hh, gi, nb * J, steps, G, J * G)
            logit = m.head(m.pool(h.view(nb, J, H))).squeeze(-1)
            out.append(torch.sigmoid(logit).double().numpy())
        return np.concatenate(out)

    def _proba_normed_set(self, z: WindowSet, batch: int) -> np.ndarray:
        """A set that holds most of its trials' stride-1 windows (a validation split) is
        scored through those trials' streams (``_proba_rows``: per window the recurrence
        only), a sparser one window by window."""
        x = torch.empty(len(self.channels), self.window)  # the shapes _shares_rows checks
        if z.trial_rows and len(z) >= STREAM_SHARE * stream_windows(z) and self._shares_rows(x):
            return read_off(z, lambda tid: normed_stream(self, z.trial(tid), batch))
        return super()._proba_normed_set(z, batch)

    def _train_step(
        self, xb: torch.Tensor, yb: torch.Tensor, cfg: TrainConfig, params: FlatParams
    ) -> float:
        if not snapnet_head.step_ok(self.module, xb):
            return super()._train_step(xb, yb, cfg, params)
        params.zero_grad()  # the whole step in C, a few windows at a time, no autograd
        return snapnet_head.step_grads(self.module, xb, yb, cfg.focal_alpha, cfg.focal_gamma)

    def _train_loss(self, xb: torch.Tensor, yb: torch.Tensor, cfg: TrainConfig) -> torch.Tensor:
        m = self.module
        e = m.embed(xb)
        if snapnet_head.fused_ok(m, e):  # pool + head + loss and their gradients in C
            return snapnet_head.head_focal_loss(m, e, yb, cfg.focal_alpha, cfg.focal_gamma)
        return focal_loss(m.head(m.pool(e)).squeeze(-1), yb, cfg.focal_alpha, cfg.focal_gamma)


class SnapNetNoAttention(SnapNet):
    name = "snapnet_no_attention"
    variant = {"attention": False}


class SnapNetNoGRU(SnapNet):
    name = "snapnet_no_gru"
    variant = {"gru": False}


class SnapNetNoCNN(SnapNet):
    name = "snapnet_no_cnn"
    variant = {"cnn": False}


def _sigmoid(x: np.ndarray) -> np.ndarray:
    # exp(-log(1 + e^-x)): no overflow warning for very negative logits
    return np.exp(-np.logaddexp(0.0, -x))


class SnapNetStreamer(Streamer):
    """Exact incremental SnapNet in numpy float32 (see the module docstring)."""

    def __init__(self, det: SnapNet) -> None:
        m: SnapNetModule = det.module
        g = {k: v.detach().cpu().numpy().astype(np.float32) for k, v in m.state_dict().items()}
        self.J, self.T = len(det.channels), det.window
        self.k = m.kernel
        self.L = self.T - self.k + 1  # conv outputs per window (T')
        self.cnn, self.gru, self.att = m.use_cnn, m.use_gru, m.use_att
        if self.cnn:
            self.cw = g["conv.weight"][:, 0, :].T.copy()  # [k, d_c]
            self.cb = g["conv.bias"]
        if self.gru:
            self.w_ih, self.w_hh = g["gru.weight_ih_l0"].T.copy(), g["gru.weight_hh_l0"].T.copy()
            self.b_ih, self.b_hh = g["gru.bias_ih_l0"], g["gru.bias_hh_l0"]
            self.H = self.b_hh.shape[0] // 3
        if self.att:
            self.aw, self.ab = g["att_w.weight"].T.copy(), g["att_w.bias"]
            self.au = g["att_u.weight"][0]
        self.h1w, self.h1b = g["head.0.weight"].T.copy(), g["head.0.bias"]
        self.h2w, self.h2b = g["head.3.weight"][0], g["head.3.bias"][0]
        self.reset()

    def reset(self) -> None:
        self.raw = np.zeros((self.k, self.J), np.float32)  # last k samples, oldest first
        self.n = 0  # samples seen
        self._reset_embedding()

    def _reset_embedding(self) -> None:
        self.m = 0  # conv outputs produced
        if self.gru:
            self.hs = np.zeros((self.L, self.J, self.H), np.float32)
        else:
            self.feats = np.zeros((self.L, self.J, self.cw.shape[1]), np.float32)

    def push(self, z: np.ndarray) -> float:
        self.raw[:-1] = self.raw[1:]
        self.raw[-1] = z
        self.n += 1
        if self.n < self.k:
            return float("nan")
        # one new conv output per joint: c[J, F]
        raw = self.raw
        c = np.maximum(raw.T @ self.cw + self.cb, 0.0) if self.cnn else raw[-1][:, None]
        e = self._embedding(c)
        return float("nan") if e is None else self._head(e)

    def _embedding(self, c: np.ndarray) -> np.ndarray | None:
        """The joint embeddings [J, E] of the window that the conv output ``c`` completes
        (None while the first window fills)."""
        m, L = self.m, self.L
        self.m += 1
        if self.gru:
            hs = self.hs
            hs[m % L] = 0.0  # the window whose first conv output is c starts here
            gi = c @ self.w_ih + self.b_ih  # [J, 3H], shared by all windows in flight
            gh = hs @ self.w_hh + self.b_hh  # [L, J, 3H]
            H = self.H
            r = _sigmoid(gi[:, :H] + gh[..., :H])
            u = _sigmoid(gi[:, H : 2 * H] + gh[..., H : 2 * H])
            cand = np.tanh(gi[:, 2 * H :] + r * gh[..., 2 * H :])
            hs[:] = (1.0 - u) * cand + u * hs
            if m < L - 1:
                return None
            return hs[(m + 1) % L]  # the state that has now consumed L outputs
        self.feats[m % L] = c
        return None if m < L - 1 else self.feats.max(0)

    def _head(self, e: np.ndarray) -> float:
        if self.att:
            s = np.tanh(e @ self.aw + self.ab) @ self.au  # [J]
            w = np.exp(s - s.max())
            pooled = (w / w.sum()) @ e
        else:
            pooled = e.mean(0)
        hid = np.maximum(pooled @ self.h1w + self.h1b, 0.0)
        return float(_sigmoid(np.float64(hid @ self.h2w + self.h2b)))


class SnapNetRowStreamer(SnapNetStreamer):
    """Where the fused kernel runs: each sample's conv output and input projection once
    (rows of x W_ih^T + b_ih [J, 3H], the newest T' kept as ``SlidingRows``), the
    kernel's recurrence over the newest window's rows (``gru_from_gates``, J sequences
    x T' steps) and the numpy head. The incremental streamer advances T' states per
    sample in numpy; rescoring the whole window recomputes T' conv outputs and
    projections."""

    def __init__(self, det: SnapNet) -> None:
        m: SnapNetModule = det.module
        self.hh = gru_kernel.recurrent_weights(m.gru)
        # allocated once; a reset (each new stream) only empties it
        steps = det.window - m.kernel + 1  # T', as the base class's L
        self.rows = SlidingRows(steps, (len(det.channels), 3 * m.gru.hidden_size))
        super().__init__(det)

    def _reset_embedding(self) -> None:
        self.rows.clear()

    def _embedding(self, c: np.ndarray) -> np.ndarray | None:
        if not self.rows.append(c @ self.w_ih + self.b_ih):
            return None
        G = 3 * self.H
        gi = torch.from_numpy(self.rows.newest())
        return gru_kernel.gru_from_gates(self.hh, gi, self.J, self.L, G, self.J * G).numpy()
