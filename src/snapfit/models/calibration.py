"""Threshold tau swept on validation to maximise F1 (the paper's tau*)."""

from __future__ import annotations

import numpy as np


def f1_curve(y: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(thresholds, F1) for every distinct score used as ``p >= tau``, highest first."""
    y = np.asarray(y).astype(bool)
    p = np.asarray(p, np.float64)
    order = np.argsort(-p, kind="stable")
    ps, ys = p[order], y[order]
    # last index of each run of equal scores: predicting p >= score selects up to there
    last = np.r_[np.flatnonzero(np.diff(ps) != 0), len(ps) - 1]
    tp = np.cumsum(ys)[last]
    fp = (last + 1) - tp
    fn = ys.sum() - tp
    denom = 2 * tp + fp + fn
    f1 = np.where(denom > 0, 2 * tp / np.maximum(denom, 1), 0.0)
    return ps[last], f1


def sweep_threshold(y: np.ndarray, p: np.ndarray, default: float = 0.5) -> tuple[float, float]:
    """(tau*, F1 at tau*). tau* sits halfway between the best score cut and the next
    lower score, so it keeps a margin instead of lying exactly on a validation score."""
    y = np.asarray(y)
    if len(y) == 0 or y.sum() == 0:
        return default, 0.0
    thr, f1 = f1_curve(y, p)
    best = int(np.argmax(f1))
    lower = thr[best + 1] if best + 1 < len(thr) else 0.0
    return float((thr[best] + lower) / 2), float(f1[best])
