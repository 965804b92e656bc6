"""Label files, `snapfit label propose` and `snapfit label apply` (never silent overwrites)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from ingest_helpers import make_cfg, snapfit

from snapfit.dataset import (
    Trial,
    TrialMeta,
    open_dataset,
    standard_channels,
    validate,
    write_dataset,
)
from snapfit.dataset.labels import apply_labels, apply_main, propose, read_label_file
from snapfit.errors import SnapfitError
from trialgen import channels, fixture_trials

SNAPS = {0: 1.23, 1: 0.87, 2: 1.55}


def clear_trial(tid: int, snap: float | None, n: int = 250) -> Trial:
    """Noise, a slow approach ramp (a hard negative), and a sharp velocity jump at ``snap``."""
    rng = np.random.default_rng(tid)
    k = np.arange(n) / 100.0
    data = {}
    for c in standard_channels():
        v = rng.normal(0, 0.01, n) + 0.2 * np.clip(k - 0.3, 0, None)
        if snap is not None and c.modality == "joint_velocity":
            v += 0.3 * np.where(k >= snap, np.exp(-(k - snap) / 0.05), 0.0)
        data[c.name] = v.astype(np.float32)
    outcome = "success" if snap is not None else "no_engagement"
    snaps = [snap] if snap is not None else []
    return Trial(TrialMeta(tid, "fr3", "usb_c", outcome=outcome, snap_times=snaps), data)


@pytest.fixture
def labelled(tmp_path: Path) -> Path:
    path = tmp_path / "ds"
    trials = [clear_trial(t, s) for t, s in SNAPS.items()] + [clear_trial(3, None)]
    write_dataset(path, trials, standard_channels())
    return path


def files_of(ds: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in (ds / "data").rglob("*.parquet")}


def test_propose_finds_onsets(labelled: Path) -> None:
    df = propose(open_dataset(labelled), "joint_velocity", 8.0, 0.5, 1)
    got = dict(zip(df["trial"], df["onset_s"], strict=True))
    assert set(got) == set(SNAPS)  # none on the snap-free trial despite its ramp
    for tid, onset in SNAPS.items():
        assert abs(got[tid] - onset) <= 0.011  # within about one 100 Hz sample
    assert set(df["source"]) == {"proposed"}


def test_propose_cli_writes_editable_file(labelled: Path, tmp_path: Path) -> None:
    out = tmp_path / "proposed.csv"
    r = snapfit("label", "propose", f"dataset={labelled}", f"out={out}")
    assert r.returncode == 0, r.stderr
    assert "proposed 3 onset(s) in 3 of 4 trial(s)" in r.stdout
    df = pd.read_csv(out)
    assert list(df.columns[:3]) == ["trial", "onset_s", "source"]
    labels = read_label_file(out)
    assert labels.trials == [0, 1, 2] and labels.source(0) == "proposed"


def test_conflict_refused_then_forced(labelled: Path, tmp_path: Path) -> None:
    f = tmp_path / "fix.csv"
    f.write_text("trial,onset_s,source\n1,0.95,manual\n3,1.10,manual\n")
    gen0 = open_dataset(labelled).info["generation"]
    data0 = files_of(labelled)
    with pytest.raises(SnapfitError, match=r"trial\(s\) \[1\] differ .* force=true"):
        apply_labels(labelled, read_label_file(f))
    ds = open_dataset(labelled)
    assert (
        ds.info["generation"] == gen0 and ds.trials.loc[3, "snap_times"].size == 0
    )  # all or nothing
    s = apply_labels(labelled, read_label_file(f), force=True)
    assert s["changed"] == [1, 3]
    validate(labelled)
    ds = open_dataset(labelled)
    assert ds.info["generation"] == gen0 + 1
    assert files_of(labelled) == data0  # a metadata-only commit
    assert list(ds.trials.loc[1, "snap_times"]) == [0.95]
    assert ds.trials.loc[1, "annotation_source"] == "manual"
    hist = json.loads(ds.trials.loc[1, "extra"])["label_history"]
    assert hist == [
        {
            "snap_times": [0.87],
            "annotation_source": "sim",
            "outcome": "success",
            "replaced_in_generation": gen0 + 1,
            "label_file": "fix.csv",
            "forced": True,
        }
    ]
    assert ds.info["provenance"]["writes"][-1]["command"] == "label apply"


def test_confirming_and_unlabelled_need_no_force(labelled: Path, tmp_path: Path) -> None:
    f = tmp_path / "ok.json"
    f.write_text(
        json.dumps(
            [
                {"trial": 0, "onset_s": 1.232, "source": "manual"},
                {"trial": 3, "onset_s": 2.0, "source": "manual", "outcome": "success"},
            ]
        )
    )
    s = apply_labels(labelled, read_label_file(f))
    assert s["confirmed"] == [0] and s["changed"] == [3]
    ds = open_dataset(labelled)
    assert ds.trials.loc[0, "annotation_source"] == "manual"
    assert list(ds.trials.loc[0, "snap_times"]) == [1.232]
    assert ds.trials.loc[3, "outcome"] == "success"
    # applying the same file again changes nothing and commits nothing
    gen = ds.info["generation"]
    assert apply_labels(labelled, read_label_file(f))["generation"] is None
    assert open_dataset(labelled).info["generation"] == gen


def test_bad_label_files(labelled: Path, tmp_path: Path) -> None:
    cases = {
        "late.csv": ("trial,onset_s\n2,99.0\n", "after the trial's end"),
        "unknown.csv": (
            "trial,onset_s\n42,1.0\n",
            r"trial\(s\) \[42\] that the dataset does not hold",
        ),
        "source.csv": ("trial,onset_s,source\n1,1.0,guess\n", "unknown source 'guess'"),
        "neg.csv": ("trial,onset_s\n1,-1\n", "onset_s must be a time >= 0"),
    }
    for name, (text, match) in cases.items():
        f = tmp_path / name
        f.write_text(text)
        with pytest.raises(SnapfitError, match=match):
            apply_labels(labelled, read_label_file(f))


def test_apply_cli(tmp_path: Path, capsys) -> None:
    ds = tmp_path / "ds"
    write_dataset(ds, fixture_trials(5), channels())  # trial 0 is a jam without labels
    f = tmp_path / "l.csv"
    f.write_text("trial,onset_s,source\n0,0.5,manual\n1,0.6,manual\n")
    r = snapfit("label", "apply", f"dataset={ds}", f"labels={f}")
    assert r.returncode == 2 and "force=true" in r.stderr and len(r.stderr.splitlines()) == 1
    apply_main(make_cfg("label_apply", f"dataset={ds}", f"labels={f}", "force=true"))
    assert "relabelled trial(s) [0, 1]" in capsys.readouterr().out
