from __future__ import annotations

import numpy as np
from sklearn.svm import SVC

from snapfit.models.svm import N_FEATURES, stratified_subset, window_features


def test_numpy_rbf_expansion_equals_sklearn() -> None:
    # the checkpoint stores plain arrays; scoring from them must be sklearn's decision
    rng = np.random.default_rng(0)
    x = rng.normal(size=(200, 6))
    y = (x[:, 0] + 0.5 * x[:, 1] ** 2 > 0.5).astype(int)
    svc = SVC(kernel="rbf", gamma="scale", class_weight="balanced").fit(x, y)
    sv, dual, b, g = svc.support_vectors_, svc.dual_coef_[0], svc.intercept_[0], svc._gamma
    d2 = ((x[:, None, :] - sv[None]) ** 2).sum(-1)
    ours = np.exp(-g * d2) @ dual + b
    np.testing.assert_allclose(ours, svc.decision_function(x), rtol=1e-9, atol=1e-9)


def test_features_per_channel() -> None:
    z = np.zeros((3, 50, 2))
    z[1, 20, 0] = 5.0  # a spike in channel 0 of window 1
    f = window_features(z).reshape(3, 2, N_FEATURES)
    assert f.shape == (3, 2, N_FEATURES) and np.isfinite(f).all()
    assert f[1, 0, 4] == 5.0 and f[1, 1, 4] == 0.0  # peak-to-peak
    assert f[0].max() == 0.0  # a flat window has all-zero features


def test_stratified_subset_keeps_both_classes() -> None:
    y = np.r_[np.ones(5000, np.int8), np.zeros(20000, np.int8)]
    keep = stratified_subset(y, 6000, seed=0)
    assert len(keep) == 6000 and y[keep].sum() == 1200
    np.testing.assert_array_equal(keep, stratified_subset(y, 6000, seed=0))
    assert len(stratified_subset(y[:100], 6000, 0)) == 100
