"""Issue 18, items 5 and 6: splits that work on small data, and ``snapfit eval subset=all``
of any checkpoint on any (here: an ingested, foreign) dataset."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pytest
from bag_recording import write_bag
from ingest_helpers import make_cfg, snapfit

from snapcli import TINY_TRAIN
from snapfit.dataset import open_dataset, write_dataset
from snapfit.dataset.ingest import ingest
from snapfit.dataset.splits import assign_splits, split_counts
from snapfit.loaders import SplitSpec, split_trials
from trialgen import channels, fixture_trial

PARTS5 = ("marker_cap", "usb_c", "lens_frame", "battery_cover", "clip")
FAST = [*TINY_TRAIN, "train.epochs=1"]


@pytest.fixture(scope="module")
def small(tmp_path_factory) -> Path:
    """20 trials over 5 parts (4 each): 80/10/10 per part rounds to 4/0/0 everywhere."""
    trials = []
    for i in range(20):
        tr = fixture_trial(i)
        tr.meta.part = PARTS5[i % 5]
        trials.append(tr)
    path = tmp_path_factory.mktemp("small") / "ds"
    write_dataset(path, trials, channels())
    return path


def test_small_data_split_has_val_and_test(small: Path) -> None:
    tr = open_dataset(small).trials
    counts = tr["split"].value_counts().to_dict()
    assert counts.get("val", 0) >= 1 and counts.get("test", 0) >= 1
    assert set(tr.loc[tr["split"] == "train", "part"]) == set(PARTS5)  # every part trains
    assert split_counts({p: 4 for p in PARTS5}, (0.8, 0.1, 0.1), {}) != {
        p: [4, 0, 0] for p in PARTS5
    }
    # enough data: nothing changes from plain per-part rounding (synthetic datasets keep bytes)
    assert split_counts({"a": 100}, (0.8, 0.1, 0.1), {}) == {"a": [80, 10, 10]}
    # the smallest dataset that can have all three splits: 3 trials of 3 parts
    t = pa.table({"trial_id": [0, 1, 2], "part": ["a", "b", "c"], "split": ["", "", ""]})
    assert sorted(assign_splits(t, 0)) == ["test", "train", "val"]


@pytest.mark.parametrize("fold", [0, 2])
def test_kfold_on_small_data(small: Path, fold: int) -> None:
    ids = split_trials(open_dataset(small).trials, SplitSpec(name="kfold", k=3, fold=fold))
    assert all(len(v) >= 1 for v in ids.values())
    assert sum(len(v) for v in ids.values()) == 20


@pytest.fixture(scope="module")
def trained(small: Path, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("run") / "default"
    r = snapfit("train", f"dataset={small}", f"out={out}", *FAST)
    assert r.returncode == 0, r.stderr
    assert "F1 " in r.stdout
    assert "too small for a trial in every split" in r.stdout  # the one line, not an error
    return out / "checkpoint"


def test_train_default_split_on_20_trials(trained: Path) -> None:
    assert (trained / "config.json").is_file()


def test_train_kfold3_on_20_trials(small: Path, tmp_path: Path) -> None:
    out = tmp_path / "kfold"
    r = snapfit("train", f"dataset={small}", f"out={out}", "split=kfold", "split.k=3", *FAST)
    assert r.returncode == 0, r.stderr
    assert "F1 " in r.stdout and (out / "checkpoint").is_dir()


@pytest.fixture(scope="module")
def foreign(tmp_path_factory) -> Path:
    """An ingested dataset of two recordings, one file each: its stored splits are all train
    (1 trial a part), so split=random cannot evaluate it; subset=all can."""
    d = tmp_path_factory.mktemp("foreign")
    write_bag(d / "a.bag", "bag", 1_700_000_000_000_000_000, seed=4)
    write_bag(d / "b.bag", "bag", 1_700_000_100_000_000_000, seed=5)
    (d / "labels.csv").write_text("file,onset_s,source\na.bag,2.0037,manual\nb.bag,2.0037,manual\n")
    (d / "m.csv").write_text("file,part,split\na.bag,usb_c,train\nb.bag,marker_cap,train\n")
    out = d / "ds"
    ingest(
        make_cfg(
            "ingest",
            f"bag={d}",
            f"out={out}",
            f"labels={d / 'labels.csv'}",
            f"manifest={d / 'm.csv'}",
        )
    )
    return out


def test_eval_subset_all_on_an_ingested_dataset(trained: Path, foreign: Path) -> None:
    r = snapfit("eval", f"checkpoint={trained}", f"dataset={foreign}")
    assert r.returncode == 2 and "leaves the val set empty" in r.stderr  # the reported failure
    assert "subset=all" in r.stderr  # ... which now says what to do
    r = snapfit("eval", f"checkpoint={trained}", f"dataset={foreign}", "subset=all")
    assert r.returncode == 0, r.stderr
    head = r.stdout.strip().splitlines()
    line = next(x for x in head if "(all, 2 trials)" in x)
    assert "F1 " in line and "TP " in line and "events " in line and "FA/min" in line
    assert any(x.strip().startswith("marker_cap:") for x in head)  # per part
    assert any(x.strip().startswith("usb_c:") for x in head)


def test_eval_bad_subset_and_channel_mismatch(trained: Path, foreign: Path, tmp_path: Path):
    r = snapfit("eval", f"checkpoint={trained}", f"dataset={foreign}", "subset=bogus")
    assert r.returncode == 2
    (line,) = r.stderr.strip().splitlines()
    assert "subset must be one of train, val, test, all" in line and "Traceback" not in r.stderr
    # a dataset without the model's channels: one line naming them
    ds = open_dataset(foreign)
    t, x, names = ds.read_arrays(0)
    cols = {n: x[:, k] for k, n in enumerate(names) if not n.startswith("joint_vel")}
    csv = tmp_path / "t.csv"
    pd.DataFrame({"t": t, **cols}).to_csv(csv, index=False)
    other = tmp_path / "other"
    ingest(make_cfg("ingest", f"csv={csv}", f"out={other}", "meta.part=usb_c"))
    r = snapfit("eval", f"checkpoint={trained}", f"dataset={other}", "subset=all")
    assert r.returncode == 2
    (line,) = r.stderr.strip().splitlines()
    assert "dataset lacks 7 of the checkpoint's 7 channels" in line and "joint_vel_0" in line
    assert np.isfinite(x).any()
