"""Assembly verification from the post-insertion state (models/verify.py)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from snapfit.models.verify import FEATURES, Verifier, hold_features, verify_metrics


def _trial(hold_N: float, moment: float, rate: float = 100.0) -> pd.DataFrame:
    """1 s of approach (moving), a load peak, then 1 s at rest holding ``hold_N``."""
    n = int(2.0 * rate)
    moving = np.r_[np.full(n // 2 + 5, 0.4), np.full(n - n // 2 - 5, 0.004)]
    axial = np.r_[np.linspace(0.0, 12.0, n // 2), np.full(n - n // 2, hold_N)]
    axial[n // 2] = 30.0  # the insertion's peak
    df = {f"joint_vel_{j}": moving / 7 for j in range(7)}
    df.update(
        load_axial=axial,
        load_shear=np.full(n, 0.3),
        tactile_0=np.full(n, 2.0 + moment),
        tactile_1=np.full(n, 2.0),
    )
    return pd.DataFrame(df)


def test_hold_features_read_the_rest_after_the_peak():
    f = hold_features(_trial(25.0, 1.5), 100.0)
    assert f == pytest.approx([25.0, 0.3, 1.5])
    never_rests = _trial(25.0, 1.5)
    never_rests[[f"joint_vel_{j}" for j in range(7)]] = 0.1
    assert np.isnan(hold_features(never_rests, 100.0)).all()


def test_verifier_separates_a_seated_hold_from_a_part_left_on_a_hook():
    rng = np.random.default_rng(0)
    seated = np.c_[rng.normal(25, 3, 40), rng.normal(0, 0.3, 40), rng.normal(1, 0.5, 40)]
    partial = np.c_[rng.normal(2, 1, 8), rng.normal(1, 0.3, 8), rng.normal(4, 0.5, 8)]
    heard = np.r_[np.ones(40), np.full(8, 0.5)][:, None]
    X = np.c_[np.r_[seated, partial], heard]
    y = np.r_[np.zeros(40, bool), np.ones(8, bool)]
    assert X.shape[1] == len(FEATURES)
    v = Verifier().fit(X[::2], y[::2])
    pred = v.predict(X[1::2])
    assert (pred == y[1::2]).mean() >= 0.95
    # a trial without a hold (NaN) takes the training mean instead of failing
    assert v.predict(np.full((1, len(FEATURES)), np.nan)).shape == (1,)
    # one class only in training: it predicts that class
    assert not Verifier().fit(X[:10], y[:10]).predict(X).any()


def test_verify_metrics_per_part():
    m = verify_metrics(["a", "a", "b", "b"], [True, False, False, True], [True, True, False, False])
    assert (m["tp"], m["fp"], m["fn"]) == (1, 1, 1)
    assert m["per_part"]["a"]["partial_precision"] == 0.5
    assert m["per_part"]["b"]["partial_recall"] == 0.0
    assert m["per_part"]["b"]["partial_precision"] is None
