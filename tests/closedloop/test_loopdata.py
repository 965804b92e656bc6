"""Closed-loop episodes -> a snapfit/1 dataset the joint_velocity models train on."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_module

from snapfit.closedloop.app import main
from snapfit.closedloop.episode import load_episode
from snapfit.closedloop.loopdata import job_to_dataset
from snapfit.dataset import open_dataset
from snapfit.dataset.validate import validate
from snapfit.errors import SnapfitError
from snapfit.loaders import Protocol, build_windows

# two short episodes (the faster DS lookahead of test_closedloop: ~10 s of sim each)
FAST = ["ds.lookahead_s=0.05", "episode.settle_s=0.5", "plots=false"]


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    root = tmp_path_factory.mktemp("loopdata")
    job, ds = root / "job", root / "ds"
    with initialize_config_module("snapfit.conf", version_base="1.3"):
        cfg = compose(
            "closedloop",
            overrides=["controller=impedance", "trials=2", f"out={job}", f"save_dataset={ds}"]
            + FAST,
        )
    main(cfg)
    return job, ds


def test_loop_episodes_become_a_valid_hold_role_dataset(recorded: tuple[Path, Path]) -> None:
    job, ds = recorded
    validate(ds)
    d = open_dataset(ds)
    tr = d.trials
    assert list(tr["role"]) == ["hold", "hold"] and list(tr["robot"]) == ["fr3", "fr3"]
    assert list(tr["part"]) == ["lens_frame", "lens_frame"]
    names = d.modality_channels("joint_velocity")
    assert names == [f"joint_vel_{j}" for j in range(7)]
    snapped = 0
    for _, row in tr.iterrows():
        ep = load_episode(job / "episodes" / f"trial-{int(row['trial_id']):03d}")
        # the label onsets, on the dataset's clock (its first sample = the episode's first tick)
        want = [t - float(ep.t[0]) for t in ep.meta["onset_labels_s"]]
        assert list(row["snap_times"]) == pytest.approx(want)
        assert row["outcome"] == ep.meta["outcome"]
        data = d.read_trial(int(row["trial_id"]), names)
        # exactly what the loop fed its detector (float32 both sides)
        np.testing.assert_array_equal(data["joint_vel_3"].to_numpy(), ep.series["joint_vel_3"])
        snapped += bool(want)
        extra = json.loads(row["extra"]) if isinstance(row["extra"], str) else row["extra"]
        # hard negatives for the causal protocol: first contact before the snap, DS phases
        assert len(extra["events"]["phase_switch"]) >= 2
        if want:
            assert 0 < extra["contact_time"] < want[0] < extra["snap_through_s"]
    assert snapped >= 1  # a snap to learn from
    # the causal protocol's windows over it: positives right after each onset
    ws = build_windows(d, d.trials, names, Protocol(name="causal", window=30))
    assert ws.channels == names and ws.labels.sum() >= snapped and (ws.labels == 0).any()


def test_same_episodes_same_bytes_and_bad_input_is_one_line(
    recorded: tuple[Path, Path], tmp_path: Path
) -> None:
    job, ds = recorded
    job_to_dataset(job, tmp_path / "again")
    a = json.loads((ds / "meta" / "info.json").read_text())["files"]
    b = json.loads((tmp_path / "again" / "meta" / "info.json").read_text())["files"]
    assert a == b  # every data file and trials.parquet: same sha256
    # a broken episode: one sentence naming it, and no dataset half-written
    bad = Path(shutil.copytree(job, tmp_path / "bad"))
    (bad / "episodes" / "trial-001" / "episode.json").write_text("{not json")
    with pytest.raises(SnapfitError) as e:
        job_to_dataset(bad, tmp_path / "out")
    assert "trial-001" in str(e.value) and "\n" not in str(e.value)
    assert not (tmp_path / "out" / "meta").exists()
    with pytest.raises(SnapfitError, match="no summary.json"):
        job_to_dataset(bad / "episodes", tmp_path / "out")
    with pytest.raises(SnapfitError, match="save_dataset_onsets"):
        job_to_dataset(job, tmp_path / "out", onsets="drop")


def test_snap_through_onsets_are_the_end_of_the_drop(
    recorded: tuple[Path, Path], tmp_path: Path
) -> None:
    job, ds = recorded
    job_to_dataset(job, tmp_path / "through", onsets="snap_through")
    label, through = open_dataset(ds).trials, open_dataset(tmp_path / "through").trials
    for (_, a), (_, b) in zip(label.iterrows(), through.iterrows(), strict=True):
        extra = json.loads(b["extra"]) if isinstance(b["extra"], str) else b["extra"]
        assert extra["snap_times_are"] == "snap_through"
        if len(a["snap_times"]):
            # each latch's seated time (the law's step) vs snap_s (the loop's, after it): 1 ms
            assert list(b["snap_times"]) == pytest.approx([extra["snap_through_s"]], abs=2e-3)
            assert b["snap_times"][0] > a["snap_times"][0]  # the drop lies between them
            assert list(a["snap_times"]) == pytest.approx(extra["label_onsets_s"])


def test_cli_refuses_a_taken_dataset_dir_before_running(tmp_path: Path) -> None:
    (tmp_path / "taken").mkdir()
    (tmp_path / "taken" / "x.txt").write_text("mine")
    env = {"OMP_NUM_THREADS": "1", "PATH": "/usr/bin:/bin"}
    if "PYTHONPATH" in os.environ:
        env["PYTHONPATH"] = os.environ["PYTHONPATH"]
    res = subprocess.run(
        [sys.executable, "-m", "snapfit.cli", "closedloop", "trials=1", "save_dataset=taken"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )
    err = res.stderr.strip()
    assert res.returncode == 2 and len(err.splitlines()) == 1 and "Traceback" not in err
    assert "taken" in err
    assert not (tmp_path / "closedloop-out" / "episodes").exists()
