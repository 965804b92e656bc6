"""SVM baseline after Doltsinis et al. (2019): hand-crafted window features + RBF SVC.

The original feature set is not available to us; this is a reconstruction.
Per channel of the (z-scored) window, 14 features:
mean, std, min, max, peak-to-peak, RMS, largest |first difference|, mean
|first difference|, high-band energy (mean squared second difference, a
discrete high-pass), share of spectral energy above a quarter of the sample
rate, skewness, excess kurtosis, last-minus-first, and where in the window the
largest |difference| occurs (0..1). Features are standardised on the training
windows, then ``sklearn.svm.SVC(kernel="rbf", gamma="scale",
class_weight="balanced")`` is fitted on at most ``max_train`` training windows
(a seeded sample in the classes' proportions: SVC training is quadratic in N).

The probability is ``sigmoid(decision_function)``; the threshold is calibrated on
validation like every other model. The checkpoint stores the support vectors,
dual coefficients, intercept and gamma as plain arrays in ``model.safetensors``
(snapfit-model/1 checkpoints: ``svm.npz``, loaded with ``allow_pickle=False``), and
scoring is done by our own numpy RBF expansion, so nothing is ever unpickled.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from snapfit.errors import SnapfitError
from snapfit.loaders.windows import WindowSet
from snapfit.models.base import WEIGHTS, Detector, TrainConfig
from snapfit.models.config import SVMParams, hparam_defaults

N_FEATURES = 14
LEGACY_STATE = "svm.npz"  # the snapfit-model/1 state file


def window_features(z: np.ndarray) -> np.ndarray:
    """[N, T, C] -> [N, C * 14] float64."""
    z = np.asarray(z, np.float64)
    N, T, C = z.shape
    d1 = np.diff(z, axis=1)
    d2 = np.diff(z, n=2, axis=1)
    mean = z.mean(1)
    std = z.std(1)
    c = z - mean[:, None]
    safe = np.maximum(std, 1e-8)
    skew = (c**3).mean(1) / safe**3
    kurt = (c**4).mean(1) / safe**4 - 3.0
    spec = np.abs(np.fft.rfft(c, axis=1)) ** 2
    hi = spec[:, spec.shape[1] // 2 :].sum(1) / np.maximum(spec.sum(1), 1e-12)
    ad1 = np.abs(d1)
    feats = [
        mean,
        std,
        z.min(1),
        z.max(1),
        z.max(1) - z.min(1),
        np.sqrt((z**2).mean(1)),
        ad1.max(1),
        ad1.mean(1),
        (d2**2).mean(1),
        hi,
        np.where(std > 1e-8, skew, 0.0),
        np.where(std > 1e-8, kurt, 0.0),
        z[:, -1] - z[:, 0],
        ad1.argmax(1) / max(T - 2, 1),
    ]
    return np.stack(feats, axis=2).reshape(N, C * N_FEATURES)


def stratified_subset(labels: np.ndarray, max_n: int, seed: int) -> np.ndarray:
    """At most ``max_n`` indices, drawn per class in the classes' proportions (seeded)."""
    if len(labels) <= max_n:
        return np.arange(len(labels))
    rng = np.random.default_rng([seed, 5])
    keep = []
    for c in (0, 1):
        idx = np.flatnonzero(labels == c)
        n = max(int(round(max_n * len(idx) / len(labels))), 1)
        keep.append(rng.choice(idx, min(n, len(idx)), replace=False))
    return np.sort(np.concatenate(keep))


class SVMDetector(Detector):
    name: ClassVar[str] = "svm"
    defaults: ClassVar[dict[str, Any]] = hparam_defaults(SVMParams)

    def _fit_normed(
        self, train: WindowSet, val: WindowSet, cfg: TrainConfig, test: WindowSet | None
    ) -> list[dict]:
        import time

        from sklearn.svm import SVC

        t0 = time.perf_counter()
        keep = stratified_subset(train.labels, int(self.hparams["max_train"]), cfg.seed)
        f = window_features(train.batch(keep))
        y = train.labels[keep]
        self.f_mean = f.mean(0)
        self.f_std = np.maximum(f.std(0), 1e-8)
        svc = SVC(
            C=float(self.hparams["C"]),
            kernel="rbf",
            gamma=self.hparams["gamma"],
            class_weight="balanced",
        )
        svc.fit((f - self.f_mean) / self.f_std, y)
        if list(svc.classes_) != [0, 1]:
            raise SnapfitError("svm: the training windows need both classes")
        self.sv = svc.support_vectors_.astype(np.float64)
        self.dual = svc.dual_coef_[0].astype(np.float64)
        self.intercept = float(svc.intercept_[0])
        self.gamma = float(svc._gamma)
        return [
            {
                "epoch": 1,
                "train_windows": int(len(keep)),
                "support_vectors": len(self.sv),
                "train_s": time.perf_counter() - t0,
            }
        ]

    def decision(self, z: np.ndarray) -> np.ndarray:
        f = (window_features(z) - self.f_mean) / self.f_std
        d2 = (f**2).sum(1)[:, None] + (self.sv**2).sum(1)[None] - 2.0 * f @ self.sv.T
        return np.exp(-self.gamma * np.maximum(d2, 0.0)) @ self.dual + self.intercept

    def _proba_normed(self, z: np.ndarray) -> np.ndarray:
        return 1.0 / (1.0 + np.exp(-self.decision(z)))

    def _save_state(self, d: Path) -> None:
        from safetensors.numpy import save_file

        arrays = {
            "sv": self.sv,
            "dual": self.dual,
            "intercept": np.array([self.intercept]),
            "gamma": np.array([self.gamma]),
            "f_mean": self.f_mean,
            "f_std": self.f_std,
        }
        save_file({k: np.ascontiguousarray(v, np.float64) for k, v in arrays.items()}, d / WEIGHTS)

    def _load_state(self, d: Path) -> None:
        from safetensors import SafetensorError
        from safetensors.numpy import load_file

        try:
            if (d / WEIGHTS).is_file() or not (d / LEGACY_STATE).is_file():
                a = load_file(d / WEIGHTS)
            else:  # snapfit-model/1
                with np.load(d / LEGACY_STATE, allow_pickle=False) as z:
                    a = {k: z[k] for k in z.files}
            self.sv, self.dual = a["sv"], a["dual"]
            self.intercept = float(np.ravel(a["intercept"])[0])
            self.gamma = float(np.ravel(a["gamma"])[0])
            self.f_mean, self.f_std = a["f_mean"], a["f_std"]
        except (OSError, KeyError, ValueError, SafetensorError) as e:
            raise SnapfitError(f"cannot load svm state ({e})", d) from None
