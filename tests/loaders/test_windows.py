from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from snapfit.dataset import open_dataset
from snapfit.errors import SnapfitError
from snapfit.loaders import Protocol, build_windows
from snapfit.loaders.windows import label_trial, onset_rows


def test_windows_are_strided_views_not_copies(tiny_dataset: Path) -> None:
    ds = open_dataset(tiny_dataset)
    ws = build_windows(
        ds,
        ds.trials,
        ds.modality_channels("joint_velocity"),
        Protocol(window=20, transient_s=0.1, pre_s=0.02),
    )
    view = ws.view
    assert np.shares_memory(view, ws.data)
    assert view.shape == (len(ws.data) - 19, 20, 7)
    # window i of the set is rows [start, start+T) of its trial's samples
    i = len(ws) // 2
    np.testing.assert_array_equal(ws.batch([i])[0], ws.data[ws.starts[i] : ws.starts[i] + 20])


def test_windows_never_cross_trials(tiny_dataset: Path) -> None:
    ds = open_dataset(tiny_dataset)
    seg = Protocol(window=20, transient_s=0.1, pre_s=0.02)
    for proto in (seg, Protocol(name="streaming", window=20, lag_max_s=0.1)):
        ws = build_windows(ds, ds.trials, ["load_axial"], proto)
        for s, tid in zip(ws.starts, ws.trial_ids, strict=True):
            r0, n = ws.trial_rows[int(tid)]
            assert r0 <= s and s + 20 <= r0 + n


def test_segmented_positives_hold_the_whole_transient() -> None:
    proto = Protocol(
        window=50,
        pre_s=0.05,
        transient_s=0.25,
        pos_stride=1,
        neg_stride=1,
        guard_s=0.1,
        neg_per_trial=None,
    )
    onsets = np.array([120])
    starts, lab = label_trial(300, onsets, proto, 100.0, np.random.default_rng(0))
    pos, neg = starts[lab == 1], starts[lab == 0]
    # whole transient [115, 145) inside [a, a+50): a in [95, 115]
    assert pos.tolist() == list(range(95, 116))
    # negatives clear of [105, 155) by the guard: a + 50 <= 105 or a >= 155
    assert ((neg + 50 <= 105) | (neg >= 155)).all()
    assert len(set(pos) & set(neg)) == 0
    assert neg.min() == 0 and neg.max() == 250


def test_segmented_negative_thinning_is_seeded() -> None:
    proto = Protocol(window=50, neg_per_trial=10)
    a = label_trial(800, np.array([400]), proto, 100.0, np.random.default_rng(3))
    b = label_trial(800, np.array([400]), proto, 100.0, np.random.default_rng(3))
    np.testing.assert_array_equal(a[0], b[0])
    assert (a[1] == 0).sum() == 10


def test_streaming_rule_is_explicit() -> None:
    proto = Protocol(name="streaming", window=50, lag_min_s=0.03, lag_max_s=0.2)
    starts, lab = label_trial(200, np.array([100]), proto, 100.0, np.random.default_rng(0))
    assert np.array_equal(starts, np.arange(151))
    end = starts + 49
    expect = (end - 100 >= 3) & (end - 100 <= 20)
    np.testing.assert_array_equal(lab.astype(bool), expect)
    assert lab.sum() == 18


def test_no_snap_trial_has_only_negatives_and_short_trial_no_windows() -> None:
    proto = Protocol(window=50)
    _, lab = label_trial(400, np.array([], np.int64), proto, 100.0, np.random.default_rng(0))
    assert lab.sum() == 0 and len(lab) > 0
    starts, _ = label_trial(30, np.array([10]), proto, 100.0, np.random.default_rng(0))
    assert len(starts) == 0


def test_max_windows_keeps_every_positive(tiny_dataset: Path) -> None:
    ds = open_dataset(tiny_dataset)
    proto = Protocol(window=20, transient_s=0.1, pre_s=0.02)
    full = build_windows(ds, ds.trials, ["load_axial"], proto)
    cap = 2 * full.positives + 5
    cut = build_windows(ds, ds.trials, ["load_axial"], proto, max_windows=cap)
    assert len(cut) == cap and cut.positives == full.positives
    few = build_windows(ds, ds.trials, ["load_axial"], proto, max_windows=full.positives)
    assert len(few) == full.positives and 0 < few.positives < len(few)  # both classes stay


def test_bad_protocols() -> None:
    with pytest.raises(SnapfitError, match="unknown protocol"):
        Protocol(name="sliding")
    with pytest.raises(SnapfitError, match="exceed the window"):
        label_trial(300, np.array([100]), Protocol(window=20), 100.0, np.random.default_rng(0))
    with pytest.raises(SnapfitError, match="unknown protocol keys"):
        Protocol.from_config({"name": "segmented", "windw": 3})


def test_onset_rows_rounds_to_samples() -> None:
    assert onset_rows([1.234, 2.0], 100.0).tolist() == [123, 200]
    assert onset_rows(None, 100.0).tolist() == []
