"""protocol=causal with the zoo: the models only see windows + labels (issue 19)."""

from __future__ import annotations

from pathlib import Path

import pytest

from snapfit.dataset import open_dataset, write_dataset
from snapfit.models.train import run
from trialgen import channels, fixture_trials


@pytest.fixture(scope="module")
def contact_ds(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The fixture trials with a first contact 0.3 s before the snap (as synthetic data)."""
    trials = fixture_trials(24)
    for t in trials:
        s = t.meta.snap_times[0] if t.meta.snap_times else 0.8
        t.meta.extra = {"contact_time": max(s - 0.3, 0.05), "release_time": s + 0.4}
    path = tmp_path_factory.mktemp("causal") / "ds"
    write_dataset(path, trials, channels(), trials_per_file=8)
    return path


@pytest.mark.parametrize(
    "model", [{"name": "cnn1d", "width": 8, "head": 8}, {"name": "threshold"}], ids=str
)
def test_tiny_causal_train(contact_ds: Path, tmp_path: Path, model: dict) -> None:
    cfg = {
        "dataset": str(contact_ds),
        "model": model,
        "modality": {"name": "joint_velocity"},
        "protocol": {"name": "causal", "window": 24, "lag_min_s": 0.03, "lag_max_s": 0.05},
        "split": {"name": "kfold", "k": 4, "fold": 0, "seed": 0},
        "train": {"epochs": 2, "progress": False},
        "event": {"tolerance_s": 0.3},
    }
    r = run(cfg, tmp_path / "r")
    assert open_dataset(contact_ds).trials["extra"].notna().all()
    for k in ("train", "val", "test"):
        c = r["counts"][k]
        assert 0 < c["positives"] <= 3 * c["trials"] < c["windows"]
    assert r["event"]["onsets"] > 0 and r["window"]["positives"] > 0
    assert (tmp_path / "r/checkpoint/config.json").is_file()
