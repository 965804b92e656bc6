"""The checks every registered model must pass (issue 4's first acceptance line)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from numpy.lib.stride_tricks import sliding_window_view

import snapfit.models as M
from models.conftest import SMALL, T
from snapfit.errors import SnapfitError
from snapfit.models.metrics import window_metrics

ALL = M.names()


def test_registry_has_every_paper_model() -> None:
    assert set(ALL) == {
        "cnn1d",
        "snapnet",
        "snapnet_no_attention",
        "snapnet_no_gru",
        "snapnet_no_cnn",
        "svm",
        "rrnn",
        "threshold",
        "minirocket",
    }
    assert set(SMALL) == set(ALL)


@pytest.fixture(scope="module", params=ALL)
def fitted(request: pytest.FixtureRequest, window_sets: dict) -> M.Detector:
    det = M.get(request.param, **SMALL[request.param])
    cfg = M.TrainConfig(epochs=40, lr=1e-2, patience=100, progress=False)
    det.fit(window_sets["train"], window_sets["val"], cfg)
    return det


def test_fits_tiny_data_above_chance(fitted: M.Detector, window_sets: dict) -> None:
    test = window_sets["test"]
    p = fitted.predict_set(test)
    m = window_metrics(test.labels, p, fitted.threshold)
    prior = test.labels.mean()
    chance_f1 = 2 * prior / (1 + prior)  # F1 of calling everything a snap
    assert m["auroc"] >= 0.8, m
    assert m["f1"] > chance_f1, (m, chance_f1)
    assert 0.0 < fitted.threshold < 1.0


def test_save_load_identical_probabilities(
    fitted: M.Detector, window_sets: dict, tmp_path: Path
) -> None:
    fitted.save(tmp_path / "ck")
    again = M.load(tmp_path / "ck")
    assert type(again) is type(fitted)
    assert again.channels == fitted.channels and again.window == fitted.window
    assert again.threshold == fitted.threshold
    np.testing.assert_array_equal(again.normalizer.mean, fitted.normalizer.mean)
    w = window_sets["test"].windows()
    np.testing.assert_array_equal(again.predict_proba(w), fitted.predict_proba(w))


def test_streaming_equals_batch(fitted: M.Detector, window_sets: dict) -> None:
    test = window_sets["test"]
    tid = int(test.trial_ids[0])
    x = test.trial(tid)  # raw rows of one whole trial
    sd = M.StreamingDetector(fitted)
    p_stream, _ = sd.run(x)
    assert np.isnan(p_stream[: T - 1]).all()
    windows = sliding_window_view(x, T, axis=0).transpose(0, 2, 1)
    p_batch = fitted.predict_proba(windows)
    np.testing.assert_allclose(p_stream[T - 1 :], p_batch, rtol=0, atol=2e-6)
    # a reset stream starts again from nothing
    sd.reset()
    assert np.isnan(sd.step(x[0]).p)


def test_window_probabilities_read_off_the_streams(
    fitted: M.Detector, window_sets: dict, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The window metrics read each window's p from its trial's stream: the same value as
    scoring the window alone, each trial streamed once while the parameters stand."""
    import snapfit.models.scores as S

    test = window_sets["test"]
    fitted.trial_scores.clear()
    calls: list[int] = []
    real = S.stream_probabilities
    monkeypatch.setattr(S, "stream_probabilities", lambda d, x: calls.append(len(x)) or real(d, x))
    p = S.window_probabilities(fitted, test)
    np.testing.assert_allclose(p, fitted.predict_set(test), rtol=0, atol=2e-6)
    tids = sorted(set(test.trial_ids.tolist()))
    assert calls == [test.trial_rows[t][1] for t in tids]
    for tid in tids:  # the event metrics' streams are the same arrays: nothing re-scored
        S.trial_probabilities(fitted, test, tid)
    S.window_probabilities(fitted, test)
    assert len(calls) == len(tids)
    # the same windows over other rows (normalised, say) are other streams
    other = test.with_data(test.data.copy())
    S.window_probabilities(fitted, other)
    assert len(calls) == 2 * len(tids)


def test_bad_shapes_get_a_clear_error(fitted: M.Detector) -> None:
    C = len(fitted.channels)
    for bad in (np.zeros((3, T + 1, C)), np.zeros((3, T, C + 1)), np.zeros((T, C))):
        with pytest.raises(SnapfitError, match=rf"expects windows \[N, {T}, {C}\]"):
            fitted.predict_proba(bad)
    with pytest.raises(SnapfitError, match="one sample of"):
        M.StreamingDetector(fitted).step(np.zeros(C + 2))


def test_unfitted_model_refuses(window_sets: dict) -> None:
    det = M.get("snapnet")
    with pytest.raises(SnapfitError, match="not fitted"):
        det.predict_proba(np.zeros((1, T, 7)))
    with pytest.raises(SnapfitError, match="unknown hyperparameters"):
        M.get("snapnet", widht=3)
    with pytest.raises(SnapfitError, match="unknown model"):
        M.get("transformer")
