"""SnapNet specifics: architecture, exact incremental streaming at the paper's T=50."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from numpy.lib.stride_tricks import sliding_window_view

import snapfit.models as M
from snapfit.loaders.normalize import Normalizer
from snapfit.models import gru_kernel
from snapfit.models.base import Detector, TorchDetector
from snapfit.models.snapnet import SnapNet, SnapNetModule, SnapNetRowStreamer, SnapNetStreamer

HP = SnapNet.defaults  # the authors' defaults (models/config.py SnapNetParams)


def random_snapnet(name: str, T: int = 50, J: int = 7, seed: int = 0) -> M.Detector:
    """A SnapNet with random weights of the authors' default size, ready to score."""
    torch.manual_seed(seed)
    det = M.get(name)
    det.channels, det.window = [f"joint_vel_{j}" for j in range(J)], T
    det.normalizer = Normalizer(det.channels, np.zeros(J, np.float32), np.ones(J, np.float32))
    det.module = det.build().eval()
    return det


@pytest.mark.parametrize("incremental", [True, False], ids=["incremental", "deployed"])
@pytest.mark.parametrize(
    "name", ["snapnet", "snapnet_no_attention", "snapnet_no_gru", "snapnet_no_cnn"]
)
def test_incremental_stream_is_the_window_computation(name: str, incremental: bool) -> None:
    """The incremental streamer, and the one ``streamer()`` deploys (the row streamer
    where the fused kernel runs), both give the batch model's numbers."""
    det = random_snapnet(name)
    if incremental:
        det.streamer = lambda: SnapNetStreamer(det)
    rng = np.random.default_rng(1)
    x = rng.normal(0, 1, (170, 7)).astype(np.float32)  # > 3 windows: the state ring wraps
    x[90:95] += 4.0  # a transient, so windows differ
    p_stream, _ = M.StreamingDetector(det).run(x)
    windows = sliding_window_view(x, 50, axis=0).transpose(0, 2, 1)
    p_batch = det.predict_proba(windows)
    assert np.isnan(p_stream[:49]).all()
    np.testing.assert_allclose(p_stream[49:], p_batch, rtol=0, atol=2e-6)
    assert p_batch.std() > 1e-4  # the comparison is not between constants


@pytest.mark.parametrize("name", ["snapnet", "snapnet_no_gru"])
def test_the_row_streamer_runs_only_where_the_kernel_runs(
    name: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    det = random_snapnet(name)
    rows = det.module.gru is not None and gru_kernel.library() is not None
    assert type(det.streamer()) is (SnapNetRowStreamer if rows else SnapNetStreamer)
    monkeypatch.setattr(gru_kernel, "library", lambda: None)  # as SNAPFIT_FUSED_GRU=0
    assert type(det.streamer()) is SnapNetStreamer


@pytest.mark.parametrize(
    "name", ["snapnet", "snapnet_no_attention", "snapnet_no_gru", "snapnet_no_cnn"]
)
def test_a_stream_shares_rows_and_gives_the_windows_numbers(name: str) -> None:
    """_proba_rows (the conv and input projection once per row where the kernel runs)
    equals scoring every stride-1 window on its own, over several chunks of rows."""
    det = random_snapnet(name)
    z = np.random.default_rng(2).normal(0, 1, (170, 7)).astype(np.float32)
    z[90:95] += 4.0
    shared = det._proba_rows(z, batch=4)  # in chunks of 32 windows
    single = Detector._proba_rows(det, z, batch=32)
    assert len(shared) == 170 - 50 + 1
    np.testing.assert_allclose(shared, single, rtol=0, atol=1e-6)
    assert single.std() > 1e-4


def test_a_dense_set_is_scored_through_its_streams(
    window_sets: dict, monkeypatch: pytest.MonkeyPatch
) -> None:
    import snapfit.models.snapnet as S

    val = window_sets["val"]
    det = random_snapnet("snapnet", T=val.window, J=len(val.channels))
    det.channels = list(val.channels)
    z = val.with_data(det.normalizer(val.data))
    one_by_one = TorchDetector._proba_normed_set(det, z, 64)
    calls: list[int] = []
    real = S.normed_stream
    monkeypatch.setattr(S, "normed_stream", lambda d, x, b: calls.append(len(x)) or real(d, x, b))
    monkeypatch.setattr(S, "STREAM_SHARE", 0.0)  # every set counts as dense
    np.testing.assert_allclose(det._proba_normed_set(z, 64), one_by_one, rtol=0, atol=1e-6)
    assert len(calls) == len(set(z.trial_ids.tolist())) > 0
    monkeypatch.setattr(S, "STREAM_SHARE", 2.0)  # none does
    np.testing.assert_array_equal(det._proba_normed_set(z, 64), one_by_one)
    assert len(calls) == len(set(z.trial_ids.tolist()))


def test_default_architecture_matches_the_authors() -> None:
    m = SnapNetModule(**HP)
    assert m.conv.in_channels == 1 and m.conv.out_channels == 32 and m.conv.kernel_size == (3,)
    assert m.gru.input_size == 32 and m.gru.hidden_size == 32
    assert [layer.out_features for layer in m.head if hasattr(layer, "out_features")] == [64, 1]
    x = torch.randn(5, 50, 7)
    assert m(x).shape == (5,)
    # attention pooling is permutation-invariant across joints
    m.eval()
    perm = torch.randperm(7)
    torch.testing.assert_close(m(x), m(x[:, :, perm]), rtol=1e-5, atol=1e-6)


def test_ablations_remove_what_they_say() -> None:
    assert not hasattr(SnapNetModule(**HP, attention=False), "att_w")
    assert SnapNetModule(**HP, gru=False).gru is None
    assert SnapNetModule(**HP, cnn=False).conv is None


def test_training_is_deterministic(window_sets: dict) -> None:
    cfg = M.TrainConfig(epochs=3, lr=1e-2, progress=False, seed=5)
    runs = []
    for _ in range(2):
        det = M.get("snapnet_no_gru", d_c=8, d_att=8, head=8)
        det.fit(window_sets["train"], window_sets["val"], cfg)
        runs.append(det.predict_set(window_sets["test"]))
    np.testing.assert_array_equal(runs[0], runs[1])
