"""The one detector interface, and the shared torch training loop.

A detector takes RAW windows ``[N, T, C]`` (channels in ``.channels`` order) and
owns everything needed to score them: the z-score normaliser fitted on the
training split, its parameters, and the threshold calibrated on validation.
"""

from __future__ import annotations

import copy
import json
import pickle  # only for the exception type weights_only loading raises
import time
import weakref
from abc import ABC, abstractmethod
from collections.abc import Callable
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import torch
from numpy.lib.stride_tricks import sliding_window_view
from torch import nn

from snapfit.errors import SnapfitError
from snapfit.loaders.normalize import Normalizer
from snapfit.loaders.windows import WindowSet
from snapfit.models.calibration import sweep_threshold
from snapfit.models.config import TrainConfig  # noqa: F401  (defined there, re-exported)
from snapfit.models.flatparams import FlatParams, flat_parameters
from snapfit.models.focal import focal_loss
from snapfit.models.scores import window_probabilities

CHECKPOINT_FORMAT = "snapfit-model/2"
#: formats ``snapfit.models.load`` reads: /1 kept its torch weights in ``weights.pt``
#: (read with ``weights_only=True``), /2 keeps every array in ``model.safetensors``
CHECKPOINT_FORMATS = ("snapfit-model/1", CHECKPOINT_FORMAT)
WEIGHTS = "model.safetensors"  # no pickle: a header of names/dtypes/shapes, then raw bytes
LEGACY_WEIGHTS = "weights.pt"


def focal_loss_np(p: np.ndarray, y: np.ndarray, alpha: float, gamma: float) -> float:
    """The focal loss of probabilities (for validation monitoring, no autograd)."""
    p = np.clip(np.asarray(p, np.float64), 1e-7, 1 - 1e-7)
    y = np.asarray(y, np.float64)
    pos = -alpha * y * (1 - p) ** gamma * np.log(p)
    neg = -(1 - alpha) * (1 - y) * p**gamma * np.log(1 - p)
    return float((pos + neg).mean()) if len(p) else 0.0


class Detector(ABC):
    """Base class. Subclasses set ``name`` and implement ``_fit_normed`` /
    ``_proba_normed`` plus their own state save/load."""

    name: ClassVar[str] = ""
    defaults: ClassVar[dict[str, Any]] = {}
    resamples: ClassVar[bool] = False  # trains in epochs that train.resample can redraw

    def __init__(self, **hparams: Any) -> None:
        unknown = sorted(set(hparams) - set(self.defaults))
        if unknown:
            raise SnapfitError(
                f"model {self.name!r}: unknown hyperparameters {unknown} "
                f"(known: {sorted(self.defaults)})"
            )
        self.hparams: dict[str, Any] = {**self.defaults, **hparams}
        self.channels: list[str] = []
        self.window: int = 0
        self.normalizer: Normalizer | None = None
        self.threshold: float = 0.5
        self.meta: dict[str, Any] = {}  # free-form provenance saved with the checkpoint
        # each trial's streamed probabilities (models/scores.py: trial_probabilities),
        # for as long as the parameters stay as they are: fitting clears it
        self.trial_scores: dict[tuple[int, int], tuple[weakref.ref, np.ndarray]] = {}

    def __repr__(self) -> str:
        return f"{type(self).__name__}(channels={len(self.channels)}, T={self.window})"

    # -- input checks ------------------------------------------------------------
    def check_windows(self, windows: Any) -> np.ndarray:
        x = np.asarray(windows, dtype=np.float32)
        if not self.channels:
            raise SnapfitError(f"model {self.name!r} is not fitted or loaded yet")
        want = (self.window, len(self.channels))
        if x.ndim != 3 or x.shape[1:] != want:
            raise SnapfitError(
                f"model {self.name!r} expects windows [N, {want[0]}, {want[1]}] "
                f"(T={want[0]} samples of channels {self.channels}), got shape {list(x.shape)}"
            )
        return x

    # -- public API --------------------------------------------------------------
    def fit(
        self,
        train: WindowSet,
        val: WindowSet,
        cfg: TrainConfig | None = None,
        test: WindowSet | None = None,
        log: Callable[[dict], None] | None = None,
    ) -> list[dict]:
        """Fit normaliser (train rows only), parameters, and tau on ``val``.

        Returns the per-epoch history (val F1 and, when ``test`` is given and
        ``cfg.curve`` is on, test F1). ``log`` gets each epoch's record as it ends
        (models without epochs: their one record, once complete)."""
        cfg = cfg or TrainConfig()
        self._log, self._logged = log, 0
        self.trial_scores.clear()
        if cfg.resample and not self.resamples:  # no epochs to draw afresh for: once
            train = train.subset(train.thinned(cfg.max_windows, cfg.seed))
        if len(train) == 0 or train.positives == 0:
            raise SnapfitError(f"training split has {len(train)} windows and no positives")
        self.channels, self.window = list(train.channels), int(train.window)
        self.normalizer = Normalizer.fit(train.data, self.channels)
        norm = self.normalizer
        z = [None if s is None else s.with_data(norm(s.data)) for s in (train, val, test)]
        history = self._fit_normed(z[0], z[1], cfg, z[2])
        # from the validation trials' streams, which the operating point reads again
        p_val = window_probabilities(self, val)
        self.threshold, f1_val = sweep_threshold(val.labels, p_val)
        if history and "val_f1" not in history[-1]:  # models without epochs (svm)
            history[-1]["val_f1"] = f1_val
            if test is not None:
                from snapfit.models.metrics import window_metrics

                p_test = window_probabilities(self, test)
                history[-1]["test_f1"] = window_metrics(test.labels, p_test, self.threshold)["f1"]
        for rec in history[self._logged :]:  # what the model did not log per epoch
            self._log_epoch(rec)
        self._log = None
        return history

    def _log_epoch(self, rec: dict) -> None:
        if getattr(self, "_log", None) is not None:
            self._log(rec)
        self._logged = getattr(self, "_logged", 0) + 1

    def predict_proba(self, windows: Any) -> np.ndarray:
        """Snap probability per raw window ``[N, T, C]`` -> ``p[N]`` float64."""
        z = self.normalizer(self.check_windows(windows))
        return self._proba_batched(len(z), z.__getitem__)

    def predict_set(self, ws: WindowSet, batch: int = TrainConfig.eval_batch) -> np.ndarray:
        """Probabilities for a raw WindowSet, normalising its rows once."""
        z = ws.with_data(self.normalizer(ws.data))
        return self._proba_normed_set(z, batch)

    def _proba_normed_set(self, z: WindowSet, batch: int) -> np.ndarray:
        return self._proba_batched(len(z), z.batch, batch)

    def _proba_rows(self, z: np.ndarray, batch: int = TrainConfig.eval_batch) -> np.ndarray:
        """p of every stride-1 window of normalised rows ``z [n, C]``, the window ending
        at row T-1 first (n - T + 1 of them); a model whose overlapping windows share
        work may compute them faster."""
        view = sliding_window_view(z, self.window, axis=0).transpose(0, 2, 1)
        return self._proba_batched(len(view), view.__getitem__, batch)

    def _proba_batched(self, n: int, take: Any, batch: int = TrainConfig.eval_batch) -> np.ndarray:
        """p for ``n`` normalised windows, ``take(slice)`` giving each batch of them
        (L2-sized batches by default: ``TrainConfig.eval_batch``)."""
        out = [self._proba_normed(take(slice(i, i + batch))) for i in range(0, n, batch)]
        return np.concatenate(out) if out else np.empty(0)

    def streamer(self) -> Streamer:
        """Per-sample state machine over normalised samples (subclasses may do better)."""
        return BufferStreamer(self)

    # -- to implement ----------------------------------------------------------
    @abstractmethod
    def _fit_normed(
        self, train: WindowSet, val: WindowSet, cfg: TrainConfig, test: WindowSet | None
    ) -> list[dict]: ...

    @abstractmethod
    def _proba_normed(self, z: np.ndarray) -> np.ndarray: ...

    @abstractmethod
    def _save_state(self, d: Path) -> None: ...

    @abstractmethod
    def _load_state(self, d: Path) -> None: ...

    # -- checkpoints -------------------------------------------------------------
    def config(self) -> dict[str, Any]:
        return {
            "format": CHECKPOINT_FORMAT,
            "name": self.name,
            "hparams": self.hparams,
            "channels": self.channels,
            "window": self.window,
            "threshold": self.threshold,
            "meta": self.meta,
        }

    def save(self, d: str | Path) -> Path:
        """Write config.json, normalizer.json and the model's arrays (model.safetensors)
        into ``d``: nothing in a checkpoint is a pickle."""
        d = Path(d)
        d.mkdir(parents=True, exist_ok=True)
        if self.normalizer is None:
            raise SnapfitError(f"model {self.name!r} is not fitted; nothing to save")
        self._save_state(d)
        self.normalizer.save(d / "normalizer.json")
        (d / "config.json").write_text(json.dumps(self.config(), indent=1, default=str))
        return d

    @classmethod
    def from_config(cls, cfg: dict[str, Any], d: Path) -> Detector:
        det = cls(**cfg["hparams"])
        det.channels, det.window = list(cfg["channels"]), int(cfg["window"])
        det.threshold = float(cfg["threshold"])
        det.meta = dict(cfg.get("meta", {}))
        det.normalizer = Normalizer.load(d / "normalizer.json")
        det._load_state(d)
        return det


class Streamer(ABC):
    """Advances a detector by one normalised sample; ``push`` returns p or NaN."""

    @abstractmethod
    def reset(self) -> None: ...

    @abstractmethod
    def push(self, z: np.ndarray) -> float: ...


class SlidingRows:
    """The newest ``size`` rows of a stream as one contiguous slice: rows go into a
    buffer of 2 x size, and when it is full the newest size-1 slide to its front (one
    copy per size rows rather than a shift per row)."""

    def __init__(self, size: int, row_shape: tuple[int, ...]) -> None:
        self.size = size
        self.buf = np.zeros((2 * size, *row_shape), np.float32)
        self.n = 0  # rows in the buffer

    def clear(self) -> None:
        self.n = 0

    def append(self, row: np.ndarray) -> bool:
        """Add a row; True once ``size`` rows have been seen (``newest`` is a window)."""
        if self.n == len(self.buf):
            self.buf[: self.size - 1] = self.buf[self.size + 1 :]
            self.n = self.size - 1
        self.buf[self.n] = row
        self.n += 1
        return self.n >= self.size

    def newest(self) -> np.ndarray:
        """The last ``size`` rows, oldest first (a view: valid until the next append)."""
        return self.buf[self.n - self.size : self.n]


class BufferStreamer(Streamer):
    """Keeps the last T samples and scores the full window each step: exactly the batch
    computation on the same window (used by models without an incremental form)."""

    def __init__(self, det: Detector) -> None:
        self.det = det
        self.rows = SlidingRows(det.window, (len(det.channels),))

    def reset(self) -> None:
        self.rows.clear()

    def push(self, z: np.ndarray) -> float:
        if not self.rows.append(z):
            return float("nan")
        return float(self.det._proba_normed(self.rows.newest()[None])[0])


class TorchDetector(Detector):
    """A detector whose model is an ``nn.Module`` mapping [B, T, C] -> logits [B]."""

    module: nn.Module | None = None
    resamples: ClassVar[bool] = True

    def build(self) -> nn.Module: ...

    def _fit_normed(
        self, train: WindowSet, val: WindowSet, cfg: TrainConfig, test: WindowSet | None
    ) -> list[dict]:
        torch.set_num_threads(max(int(cfg.threads), 1))
        torch.manual_seed(cfg.seed)
        self.module = self.build()
        # the optimiser steps one buffer holding every parameter (models/flatparams.py)
        with flat_parameters(self.module) as params:
            return self._train_epochs(train, val, cfg, test, params)

    def _train_epochs(
        self,
        train: WindowSet,
        val: WindowSet,
        cfg: TrainConfig,
        test: WindowSet | None,
        params: FlatParams,
    ) -> list[dict]:
        from tqdm import tqdm

        opt = torch.optim.Adam(params.params, lr=cfg.lr)
        gen = np.random.default_rng([cfg.seed, 1])
        y_all = torch.from_numpy(train.labels.astype(np.float32))
        best: tuple = ((-1.0, 0.0), None, 0)  # ((val score, -val loss), state, epoch)
        sel_best, sel_epoch = -1.0, 0  # the best validation score so far and its epoch
        history: list[dict] = []
        bar = tqdm(range(cfg.epochs), desc=f"train {self.name}", disable=not cfg.progress)
        for epoch in bar:
            t0 = time.perf_counter()
            self.module.train()
            # train.resample: this epoch's own draw of the capped negatives
            if cfg.resample:
                order = gen.permutation(train.thinned(cfg.max_windows, cfg.seed * 1000 + epoch))
            else:
                order = gen.permutation(len(train))
            total = 0.0
            for i in range(0, len(order), cfg.batch_size):
                idx = order[i : i + cfg.batch_size]
                xb = torch.from_numpy(train.batch(idx))
                loss = self._train_step(xb, y_all[idx], cfg, params)
                opt.step()
                total += loss * len(idx)
            t_train = time.perf_counter() - t0
            if (epoch + 1) % cfg.eval_every and epoch + 1 < cfg.epochs:
                rec = {"epoch": epoch + 1, "train_loss": total / len(order), "train_s": t_train}
                # the same keys as a validated epoch's: a csv log takes them from the first
                rec.update(dict.fromkeys(_validation_keys(cfg, test is not None), None))
                history.append(rec)
                self._log_epoch(rec)
                continue
            p_val = self._proba_normed_set(val, cfg.eval_batch)
            tau, f1_val = sweep_threshold(val.labels, p_val)
            val_loss = focal_loss_np(p_val, val.labels, cfg.focal_alpha, cfg.focal_gamma)
            rec = {
                "epoch": epoch + 1,
                "train_loss": total / len(order),
                "val_loss": val_loss,
                "val_f1": f1_val,
                "threshold": tau,
                "train_s": t_train,
            }
            if cfg.select == "auprc":
                rec["val_auprc"] = _auprc(val.labels, p_val)
            if test is not None and cfg.curve:
                from snapfit.models.metrics import window_metrics

                p_test = self._proba_normed_set(test, cfg.eval_batch)
                rec["test_f1"] = window_metrics(test.labels, p_test, tau)["f1"]
            history.append(rec)
            self._log_epoch(rec)
            bar.set_postfix(loss=f"{rec['train_loss']:.4f}", val_f1=f"{f1_val:.3f}")
            # the kept state: the best validation score (train.select); a tie (F1 often
            # saturates on a small validation split) goes to the lower validation loss
            sel = rec["val_auprc"] if cfg.select == "auprc" else f1_val
            score = (sel, -val_loss)
            if score > best[0]:
                best = (score, copy.deepcopy(self.module.state_dict()), epoch)
            # early stopping: `patience` epochs without a better validation score. Not the
            # loss tie-break: once F1 saturates the loss keeps falling for many epochs,
            # and a run would then only stop at its epoch cap
            if sel > sel_best:
                sel_best, sel_epoch = sel, epoch
            elif epoch - sel_epoch >= cfg.patience:
                break
        if best[1] is not None:
            self.module.load_state_dict(best[1])
        self.meta["best_epoch"] = best[2] + 1
        return history

    def _train_step(
        self, xb: torch.Tensor, yb: torch.Tensor, cfg: TrainConfig, params: FlatParams
    ) -> float:
        """One batch: its mean focal loss, with its gradient in ``params`` (zeroed first).
        A model may compute the gradient without autograd."""
        loss = self._train_loss(xb, yb, cfg)
        params.zero_grad()
        loss.backward()
        return loss.item()

    def _train_loss(self, xb: torch.Tensor, yb: torch.Tensor, cfg: TrainConfig) -> torch.Tensor:
        """The mean focal loss of one training batch (a model may compute it faster)."""
        return focal_loss(self.module(xb), yb, cfg.focal_alpha, cfg.focal_gamma)

    @torch.inference_mode()
    def _proba_normed(self, z: np.ndarray) -> np.ndarray:
        self.module.eval()
        # writeable too: torch warns on (and must not write into) a read-only strided view
        logits = self.module(torch.from_numpy(np.require(z, np.float32, ["C", "W"])))
        return torch.sigmoid(logits).double().numpy()

    def _save_state(self, d: Path) -> None:
        from safetensors.torch import save_file

        # contiguous copies: safetensors refuses views and tensors that share storage
        state = {k: v.detach().contiguous().clone() for k, v in self.module.state_dict().items()}
        save_file(state, d / WEIGHTS, metadata={"format": "pt", "model": self.name})

    def _load_state(self, d: Path) -> None:
        self.module = self.build()
        try:
            self.module.load_state_dict(_read_torch_state(d))
        except (OSError, RuntimeError, KeyError, EOFError, pickle.UnpicklingError) as e:
            raise SnapfitError(f"cannot load weights ({str(e).splitlines()[0]})", d) from None
        self.module.eval()


def _validation_keys(cfg: TrainConfig, test: bool) -> tuple[str, ...]:
    """The keys a validated epoch's record adds to its training figures."""
    auprc = ("val_auprc",) if cfg.select == "auprc" else ()
    curve = ("test_f1",) if test and cfg.curve else ()
    return ("val_loss", "val_f1", "threshold", *auprc, *curve)


def _auprc(y: np.ndarray, p: np.ndarray) -> float:
    """Average precision; 0 where the validation split has no positive (nothing to rank)."""
    from sklearn.metrics import average_precision_score

    return float(average_precision_score(y, p)) if y.any() else 0.0


def _read_torch_state(d: Path) -> dict[str, torch.Tensor]:
    """``model.safetensors``, or a snapfit-model/1 checkpoint's ``weights.pt``."""
    from safetensors import SafetensorError
    from safetensors.torch import load_file

    if (d / WEIGHTS).is_file() or not (d / LEGACY_WEIGHTS).is_file():
        try:
            return load_file(d / WEIGHTS, device="cpu")
        except SafetensorError as e:  # truncated or not a safetensors file
            raise RuntimeError(f"{WEIGHTS}: {e}") from None
    # the old format: weights_only refuses any pickle that would build other objects
    return torch.load(d / LEGACY_WEIGHTS, map_location="cpu", weights_only=True)
