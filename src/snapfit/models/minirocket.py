"""MiniRocket baseline (Dempster et al. 2021, arXiv 2012.08791): aeon's MiniRocket
transform of each (z-scored) window, then a linear classifier on its features.

The transform is fitted on the training windows (dilations and biases from them; it
has no trainable weights), giving ``n_kernels`` (rounded down to a multiple of 84)
proportion-of-positive-values features per window. The features are standardised on
the training windows and a linear classifier is fitted, class-balanced as every other
baseline here: ``classifier=ridge`` (``RidgeClassifierCV`` over ``alphas``, the
classifier the MiniRocket paper pairs with it) or ``classifier=logistic``
(``LogisticRegression``, for N much larger than the feature count). Either way the
score is linear, ``sigmoid(w . f + b)``, and the threshold is calibrated on validation
like every other model. At most ``max_train`` training windows are used (a seeded
sample in the classes' proportions): N x n_kernels float64 features must fit in memory
(6000 x 9996 x 8 B = 480 MB).

The checkpoint stores MiniRocket's fitted parameters (channel combinations, dilations,
features per dilation, biases) and the classifier's arrays in ``model.safetensors``: no
pickle. aeon is the ``[tsc]`` extra; without it the model says so in one line.

Streaming: every 100 Hz step transforms the newest window and scores it
(``BufferStreamer``): the cost the model-zoo speed table reports.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from snapfit.errors import SnapfitError
from snapfit.extras import missing_extra
from snapfit.loaders.windows import WindowSet
from snapfit.models.base import WEIGHTS, Detector, TrainConfig
from snapfit.models.config import MiniRocketParams, hparam_defaults
from snapfit.models.svm import stratified_subset

#: MiniRocket.parameters, in aeon's order (aeon/transformations/collection/
#: convolution_based/_minirocket.py: n_channels_per_comb, channel_indices, dilations,
#: n_features_per_dilation, biases)
PARAMETERS = ("n_channels_per_comb", "channel_indices", "dilations", "n_features_per_dil", "biases")
MIN_T = 9  # MiniRocket's kernels have length 9


def _minirocket_class() -> Any:
    try:
        from aeon.transformations.collection.convolution_based import MiniRocket
    except ModuleNotFoundError as e:
        if (e.name or "").split(".")[0] in ("aeon", "numba"):
            raise missing_extra("model 'minirocket'", "aeon") from None
        raise
    return MiniRocket


class MiniRocketDetector(Detector):
    name: ClassVar[str] = "minirocket"
    defaults: ClassVar[dict[str, Any]] = hparam_defaults(MiniRocketParams)

    def _transformer(self, seed: int) -> Any:
        return _minirocket_class()(
            n_kernels=int(self.hparams["n_kernels"]),
            max_dilations_per_kernel=int(self.hparams["max_dilations"]),
            n_jobs=1,  # one numba thread: jobs run one per core (bench.threads_per_job)
            random_state=seed,
        )

    def features(self, z: np.ndarray) -> np.ndarray:
        """[N, T, C] normalised windows -> MiniRocket features [N, F] (float32)."""
        x = np.ascontiguousarray(np.transpose(z, (0, 2, 1)), np.float32)  # aeon: [N, C, T]
        return np.asarray(self.rocket.transform(x), np.float32)

    def _fit_normed(
        self, train: WindowSet, val: WindowSet, cfg: TrainConfig, test: WindowSet | None
    ) -> list[dict]:
        t0 = time.perf_counter()
        if train.window < MIN_T:
            raise SnapfitError(
                f"model 'minirocket' needs windows of at least {MIN_T} samples "
                f"(its kernel length), got protocol.window={train.window}"
            )
        keep = stratified_subset(train.labels, int(self.hparams["max_train"]), cfg.seed)
        x = train.batch(keep)
        y = train.labels[keep]
        if len(set(y.tolist())) < 2:
            raise SnapfitError("minirocket: the training windows need both classes")
        self.rocket = self._transformer(cfg.seed)
        self.rocket.fit(np.ascontiguousarray(np.transpose(x, (0, 2, 1)), np.float32))
        f = self.features(x).astype(np.float64)
        self.f_mean = f.mean(0)
        self.f_std = np.maximum(f.std(0), 1e-8)
        fz = (f - self.f_mean) / self.f_std
        self.w, self.b = self._fit_linear(fz, y, cfg.seed)
        return [
            {
                "epoch": 1,
                "train_windows": int(len(keep)),
                "features": int(f.shape[1]),
                "train_s": time.perf_counter() - t0,
            }
        ]

    def _fit_linear(self, fz: np.ndarray, y: np.ndarray, seed: int) -> tuple[np.ndarray, float]:
        kind = self.hparams["classifier"]
        if kind == "ridge":
            from sklearn.linear_model import RidgeClassifierCV

            clf = RidgeClassifierCV(
                alphas=np.asarray(self.hparams["alphas"], np.float64), class_weight="balanced"
            )
        else:
            from sklearn.linear_model import LogisticRegression

            clf = LogisticRegression(
                C=float(self.hparams["C"]),
                class_weight="balanced",
                max_iter=1000,
                random_state=seed,
            )
        clf.fit(fz, y)
        if list(clf.classes_) != [0, 1]:
            raise SnapfitError("minirocket: the training windows need both classes")
        return np.ravel(clf.coef_).astype(np.float64), float(np.ravel(clf.intercept_)[0])

    def decision(self, z: np.ndarray) -> np.ndarray:
        fz = (self.features(z).astype(np.float64) - self.f_mean) / self.f_std
        return fz @ self.w + self.b

    def _proba_normed(self, z: np.ndarray) -> np.ndarray:
        return 1.0 / (1.0 + np.exp(-self.decision(z)))

    def _save_state(self, d: Path) -> None:
        from safetensors.numpy import save_file

        arrays = dict(zip(PARAMETERS, self.rocket.parameters, strict=True))
        arrays.update(
            f_mean=self.f_mean,
            f_std=self.f_std,
            w=self.w,
            b=np.array([self.b]),
            n_kernels_=np.array([int(self.rocket.n_kernels_)], np.int64),
        )
        save_file({k: np.ascontiguousarray(v) for k, v in arrays.items()}, d / WEIGHTS)

    def _load_state(self, d: Path) -> None:
        from safetensors import SafetensorError
        from safetensors.numpy import load_file

        try:
            a = load_file(d / WEIGHTS)
            self.f_mean, self.f_std, self.w = a["f_mean"], a["f_std"], a["w"]
            self.b = float(a["b"][0])
            params = tuple(a[k] for k in PARAMETERS)
            n_kernels_ = int(a["n_kernels_"][0])
        except (OSError, KeyError, ValueError, SafetensorError) as e:
            raise SnapfitError(f"cannot load minirocket state ({e})", d) from None
        self.rocket = self._fitted_transformer(params, n_kernels_)

    def _fitted_transformer(self, params: tuple[np.ndarray, ...], n_kernels_: int) -> Any:
        """aeon's MiniRocket in the state its ``fit`` leaves (``_fit`` sets these; the
        base class's ``fit`` marks it fitted and records the shape it saw)."""
        rocket = self._transformer(0)
        rocket.parameters = params
        rocket.n_kernels_ = n_kernels_
        rocket._n_jobs = 1
        rocket.is_fitted = True
        rocket.metadata_ = {}  # no shape check (check_windows makes it, before aeon)
        return rocket
