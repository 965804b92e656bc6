"""The floor: one number per window, one threshold (issue 21, "a floor row").

Over the z-scored channels of a window, two candidate features, each the max over
channels: the window's peak-to-peak and its largest absolute first difference.
``fit`` picks, on the TRAIN split, the single (feature, cut) pair with the best
train F1. A benchmark that this detector nearly solves does not need a learned
model; every learned row must clear it.

``predict_proba`` is a logistic of the distance to the cut in units of the
feature's train standard deviation: monotone in the feature (so AUROC is the
feature's own AUROC) and 0.5 at the train cut. Like every model, the operating
threshold tau is then calibrated on validation (``Detector.fit``); being monotone,
that only moves the cut along the same feature. The state is three numbers in
JSON: nothing is unpickled.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from snapfit.errors import SnapfitError
from snapfit.loaders.windows import WindowSet
from snapfit.models.base import Detector, TrainConfig
from snapfit.models.calibration import sweep_threshold


def peak_to_peak(z: np.ndarray) -> np.ndarray:
    """[N, T, C] -> [N]: the largest max-minus-min over the window among channels."""
    return np.ptp(z, axis=1).max(axis=1)


def max_abs_diff(z: np.ndarray) -> np.ndarray:
    """[N, T, C] -> [N]: the largest |x[t+1] - x[t]| over the window and channels."""
    return np.abs(np.diff(z, axis=1)).max(axis=(1, 2))


FEATURES: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "ptp": peak_to_peak,
    "max_diff": max_abs_diff,
}


class ThresholdDetector(Detector):
    name: ClassVar[str] = "threshold"
    defaults: ClassVar[dict[str, Any]] = {"features": ("ptp", "max_diff")}

    def __init__(self, **hparams: Any) -> None:
        super().__init__(**hparams)
        self.hparams["features"] = list(self.hparams["features"])
        unknown = sorted(set(self.hparams["features"]) - set(FEATURES))
        if unknown or not self.hparams["features"]:
            raise SnapfitError(
                f"model 'threshold': features must be a non-empty subset of {sorted(FEATURES)}, "
                f"got {self.hparams['features']}"
            )
        self.feature: str = ""
        self.cut: float = 0.0
        self.scale: float = 1.0

    def _fit_normed(
        self, train: WindowSet, val: WindowSet, cfg: TrainConfig, test: WindowSet | None
    ) -> list[dict]:
        t0 = time.perf_counter()
        z = np.asarray(train.windows(), np.float64)
        best: tuple[float, str, float, float] | None = None
        scores: dict[str, float] = {}
        for name in self.hparams["features"]:
            f = FEATURES[name](z)
            cut, f1 = sweep_threshold(train.labels, f)
            scores[name] = f1
            if best is None or f1 > best[0]:  # a tie keeps the earlier feature
                best = (f1, name, cut, float(f.std()))
        assert best is not None
        train_f1, self.feature, self.cut, spread = best
        # the feature's train spread sets the logistic's slope; a constant feature
        # (no spread) still gives a valid, if uninformative, score
        self.scale = max(spread, 1e-8)
        return [
            {
                "epoch": 1,
                "feature": self.feature,
                "cut": self.cut,
                "train_f1": train_f1,
                "train_f1_by_feature": scores,
                "train_s": time.perf_counter() - t0,
            }
        ]

    def score(self, z: np.ndarray) -> np.ndarray:
        """The chosen feature of normalised windows [N, T, C] -> [N]."""
        return FEATURES[self.feature](np.asarray(z, np.float64))

    def _proba_normed(self, z: np.ndarray) -> np.ndarray:
        u = (self.score(z) - self.cut) / self.scale
        return 0.5 * (1.0 + np.tanh(0.5 * u))  # the logistic, without exp overflow

    def _save_state(self, d: Path) -> None:
        state = {"feature": self.feature, "cut": self.cut, "scale": self.scale}
        (d / "threshold.json").write_text(json.dumps(state, indent=1))

    def _load_state(self, d: Path) -> None:
        try:
            state = json.loads((d / "threshold.json").read_text())
            self.feature, self.cut = str(state["feature"]), float(state["cut"])
            self.scale = float(state["scale"])
        except (OSError, KeyError, TypeError, ValueError) as e:
            raise SnapfitError(f"cannot load threshold state ({e})", d) from None
        if self.feature not in FEATURES:
            raise SnapfitError(f"threshold state names unknown feature {self.feature!r}", d)
