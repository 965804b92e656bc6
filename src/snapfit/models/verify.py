"""Assembly verification from the post-insertion state: is the part only partly latched?

A partial assembly ends with a hook unseated: the part is held off its ledge on one side,
so the arm's hold after the insertion differs from a seated part's. Per trial, over the
hold (the first ``HOLD_S`` of stillness after the insertion's peak axial load):

- the median axial load (a seated part presses on its ledge; a part stopped on a hook's
  ramp carries at most that hook's force),
- the median shear load and |tactile_0 - tactile_1| (the moment of a tilted part shifts
  load sideways and between the finger pads: ``sim/sensorize.py``),
- the latch count the counter heard, as a fraction of the part's latches.

A logistic regression (class-balanced: partial trials are a few per cent) on these four,
standardised, is fitted on the training split's multi-latch trials (label: outcome
``partial``) and predicts ``partial`` on the test split. Scored per part as precision and
recall of ``partial``, as ``latchcount.latch_metrics`` scores the count's own verdict.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

# the hold: still = the arm's summed joint speed under 0.03 rad/s (at rest the dataset's
# rows read ~0.003-0.007, encoder noise), for at most 0.5 s (the synthesis holds the part
# 0.5-2.5 s after the stop, conf/scenario/bench_cell.yaml; assumed for recorded data)
STILL_RAD_S = 0.03
HOLD_S = 0.5
FEATURES = ("hold_axial_N", "hold_shear_N", "hold_pad_moment", "heard_fraction")


def hold_features(x: Any, rate_hz: float) -> np.ndarray:
    """The hold's axial load, shear load and pad difference (NaN when the arm never
    comes to rest after its peak load). ``x``: a trial's rows (a DataFrame)."""
    joints = [c for c in x.columns if c.startswith("joint_vel_")]
    speed = np.abs(x[joints].to_numpy(np.float64)).sum(axis=1)
    axial = x["load_axial"].to_numpy(np.float64)
    still = speed < STILL_RAD_S
    still[: int(np.argmax(axial))] = False
    rows = np.flatnonzero(still)
    if not len(rows):
        return np.full(3, np.nan)
    a = b = int(rows[0])
    while b < len(still) and still[b] and b - a < int(HOLD_S * rate_hz):
        b += 1
    pads = np.abs(x["tactile_0"].to_numpy(np.float64) - x["tactile_1"].to_numpy(np.float64))
    shear = x["load_shear"].to_numpy(np.float64)
    return np.array([np.median(axial[a:b]), np.median(shear[a:b]), np.median(pads[a:b])])


NEEDS = ("load_axial", "load_shear", "tactile_0", "tactile_1")


@dataclass
class Verifier:
    """Logistic regression on ``FEATURES`` (module doc); ``fit`` then ``predict``."""

    model: Any = None
    only: bool = False  # the one class of a training set without both
    mean: np.ndarray = field(default_factory=lambda: np.zeros(len(FEATURES)))
    scale: np.ndarray = field(default_factory=lambda: np.ones(len(FEATURES)))

    def fit(self, X: np.ndarray, y: np.ndarray) -> Verifier:
        from sklearn.linear_model import LogisticRegression

        X = np.asarray(X, np.float64)
        self.mean = np.nanmean(X, axis=0)
        self.scale = np.nanstd(X, axis=0) + 1e-9
        if len(set(np.asarray(y).tolist())) < 2:
            self.model = None  # one class in training: no verifier (predicts the class)
            self.only = bool(np.asarray(y)[0]) if len(y) else False
            return self
        self.model = LogisticRegression(class_weight="balanced", max_iter=1000)
        self.model.fit(self._z(X), np.asarray(y, int))
        return self

    def _z(self, X: np.ndarray) -> np.ndarray:
        # a trial whose arm never came to rest takes the training mean (z = 0)
        return np.nan_to_num((np.asarray(X, np.float64) - self.mean) / self.scale)

    def predict(self, X: np.ndarray) -> np.ndarray:
        if self.model is None:
            return np.full(len(X), self.only)
        return self.model.predict(self._z(X)).astype(bool)


def verify_metrics(parts: list[str], truth: list[bool], pred: list[bool]) -> dict[str, Any]:
    """Precision/recall of ``partial`` per part and overall."""

    def pr(idx: list[int]) -> dict[str, Any]:
        tp = sum(truth[i] and pred[i] for i in idx)
        fp = sum(pred[i] and not truth[i] for i in idx)
        fn = sum(truth[i] and not pred[i] for i in idx)
        return {
            "trials": len(idx),
            "tp": tp,
            "fp": fp,
            "fn": fn,
            "partial_precision": tp / (tp + fp) if tp + fp else None,
            "partial_recall": tp / (tp + fn) if tp + fn else None,
        }

    out = pr(list(range(len(parts))))
    out["features"] = list(FEATURES)
    out["per_part"] = {
        p: pr([i for i, q in enumerate(parts) if q == p]) for p in sorted(set(parts))
    }
    return out


def verify(ds: Any, train: dict[int, int], test: dict[int, int]) -> dict[str, Any] | None:
    """Fit on the ``train`` trials, score on ``test`` ({trial id: latch events heard});
    only multi-latch trials (``latches_expected`` > 1). None without the channels."""
    from snapfit.models.latchcount import expected_latches

    if any(c not in ds.channel_names for c in NEEDS):
        return None
    meta = ds.trials.set_index("trial_id", drop=False)
    columns = [*NEEDS, *(c for c in ds.channel_names if c.startswith("joint_vel_"))]

    def rows(heard: dict[int, int]):
        X, y, parts = [], [], []
        for tid, n in sorted(heard.items()):
            row = meta.loc[tid]
            expected = expected_latches(row.get("extra"))
            if expected < 2:
                continue
            x = ds.read_trial(int(tid), columns)
            X.append([*hold_features(x, float(ds.sample_rate_hz)), n / expected])
            y.append(str(row["outcome"]) == "partial")
            parts.append(str(row["part"]))
        return np.asarray(X, np.float64).reshape(-1, len(FEATURES)), y, parts

    X, y, _ = rows(train)
    if not len(y):
        return None
    v = Verifier().fit(X, np.asarray(y))
    Xt, yt, parts = rows(test)
    out = verify_metrics(parts, yt, v.predict(Xt).tolist())
    out["train_trials"], out["train_partial"] = len(y), int(sum(y))
    return out
