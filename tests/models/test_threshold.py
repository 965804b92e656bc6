"""The floor model: it finds a feature it can see and cannot find one it cannot."""

from __future__ import annotations

import numpy as np
import pytest

import snapfit.models as M
from snapfit.errors import SnapfitError
from snapfit.loaders.windows import WindowSet
from snapfit.models.metrics import window_metrics

T, C = 20, 3


def window_set(labels: np.ndarray, seed: int, *, step: float, offset: float) -> WindowSet:
    """Disjoint windows of noise; positives carry a step of ``step`` halfway through
    and a constant ``offset`` (which neither a window's peak-to-peak nor its first
    differences can see), both on every channel: the features take the max over
    z-scored channels, so a step on one channel alone competes with the others' noise."""
    rng = np.random.default_rng(seed)
    x = rng.normal(0.0, 1.0, (len(labels), T, C)).astype(np.float32)
    pos = labels == 1
    x[pos, T // 2 :] += step
    x[pos] += offset
    n = len(labels)
    return WindowSet(
        data=x.reshape(n * T, C),
        starts=np.arange(n, dtype=np.int64) * T,
        labels=labels.astype(np.int8),
        trial_ids=np.arange(n, dtype=np.int64),
        window=T,
        channels=[f"c{i}" for i in range(C)],
    )


def splits(**kw) -> dict[str, WindowSet]:
    out = {}
    for k, seed, n in (("train", 0, 600), ("val", 1, 300), ("test", 2, 300)):
        labels = (np.random.default_rng([seed, 9]).random(n) < 0.3).astype(np.int8)
        out[k] = window_set(labels, seed, **kw)
    return out


def fit_test(sets: dict[str, WindowSet]) -> tuple[M.Detector, dict]:
    det = M.get("threshold")
    det.fit(sets["train"], sets["val"], M.TrainConfig(progress=False))
    test = sets["test"]
    return det, window_metrics(test.labels, det.predict_set(test), det.threshold)


def test_learns_a_step_it_can_see() -> None:
    det, m = fit_test(splits(step=8.0, offset=0.0))
    assert m["f1"] > 0.95 and m["auroc"] > 0.99, m
    assert det.feature in ("ptp", "max_diff")


def test_fails_on_an_offset_it_cannot_see() -> None:
    sets = splits(step=0.0, offset=3.0)  # a 3-sigma level shift: trivial for a learned model
    _, m = fit_test(sets)
    prior = sets["test"].labels.mean()
    chance_f1 = 2 * prior / (1 + prior)  # F1 of calling everything a snap
    assert abs(m["auroc"] - 0.5) < 0.1, m
    assert m["f1"] < chance_f1 + 0.08, (m, chance_f1)


def test_score_is_monotone_in_the_feature() -> None:
    det, _ = fit_test(splits(step=8.0, offset=0.0))
    z = np.zeros((5, T, C), np.float32)
    z[:, -1, 0] = np.array([0.0, 1.0, 2.0, 4.0, 8.0]) * det.scale
    p = det._proba_normed(z)
    assert np.all(np.diff(p) > 0) and np.all((p > 0) & (p < 1))


def test_unknown_feature_is_refused() -> None:
    with pytest.raises(SnapfitError, match="features must be a non-empty subset"):
        M.get("threshold", features=["energy"])
