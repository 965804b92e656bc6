from __future__ import annotations

from pathlib import Path

import numpy as np

from snapfit.dataset import open_dataset, write_dataset
from snapfit.loaders import Normalizer, Protocol, SplitSpec, build_windows, split_trials
from snapfit.models.train import prepare
from trialgen import channels, fixture_trials


def test_fit_apply_roundtrip_and_nan(tmp_path: Path) -> None:
    rows = np.array([[1.0, 10.0, np.nan], [3.0, 10.0, np.nan], [5.0, 10.0, np.nan]], np.float32)
    n = Normalizer.fit(rows, ["a", "b", "c"])
    assert np.allclose(n.mean, [3.0, 10.0, 0.0]) and np.isclose(n.std[0], np.sqrt(8 / 3))
    z = n(rows)
    assert np.isfinite(z).all()  # constant channel: no division by zero; absent -> 0
    assert np.allclose(z[:, 2], 0.0) and np.allclose(z[:, 1], 0.0)
    n.save(tmp_path / "n.json")
    m = Normalizer.load(tmp_path / "n.json")
    np.testing.assert_array_equal(m(rows), z)


def test_statistics_come_from_the_training_trials_only(tmp_path: Path) -> None:
    write_dataset(tmp_path / "ds", fixture_trials(20), channels(), trials_per_file=10)
    cfg = {
        "dataset": str(tmp_path / "ds"),
        "modality": {"name": "joint_velocity"},
        "protocol": {"name": "segmented", "window": 20, "transient_s": 0.1, "pre_s": 0.02},
        "split": {"name": "random"},
        "train": {},
    }
    prep = prepare(cfg)
    ds = open_dataset(tmp_path / "ds")
    train_rows = np.concatenate(
        [ds.read_arrays(int(t), "joint_velocity")[1] for t in prep["ids"]["train"]]
    )
    n = Normalizer.fit(prep["sets"]["train"].data, prep["channels"])
    np.testing.assert_allclose(n.mean, np.nanmean(train_rows, 0), rtol=1e-5, atol=1e-7)
    ids = split_trials(ds.trials, SplitSpec())
    every = build_windows(
        ds, ds.trials, prep["channels"], Protocol(window=20, transient_s=0.1, pre_s=0.02)
    )
    assert len(every.data) > len(train_rows) and len(ids["test"]) > 0
