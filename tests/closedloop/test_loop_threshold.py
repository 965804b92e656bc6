"""The closed loop alarms at the checkpoint's stored threshold unless told otherwise."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hydra import compose, initialize_config_module

import snapfit.models as M
from snapfit.closedloop.config import load_conf
from snapfit.closedloop.detector import LoopDetector
from snapfit.dataset import open_dataset, write_dataset
from snapfit.loaders import Protocol, build_windows
from trialgen import channels, fixture_trials


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("loopthr")
    write_dataset(root / "ds", fixture_trials(6), channels(), trials_per_file=6)
    ds = open_dataset(root / "ds")
    ws = build_windows(
        ds,
        ds.trials,
        ds.modality_channels("joint_velocity"),
        Protocol(window=24, pre_s=0.02, transient_s=0.12),
    )
    det = M.get("threshold")
    det.fit(ws, ws)
    det.threshold = 0.37  # a known calibrated threshold
    return det.save(root / "ck")


def _loop_detector(*overrides: str) -> LoopDetector:
    with initialize_config_module("snapfit.conf", version_base="1.3"):
        cfg = compose("closedloop", overrides=["detector=checkpoint", *overrides])
    return LoopDetector(load_conf(cfg).detector, n_joints=7)


def test_default_is_the_checkpoints_threshold(checkpoint: Path) -> None:
    assert _loop_detector(f"detector.path={checkpoint}").threshold == pytest.approx(0.37)
    # the loop's stream fires at the same threshold
    loop = _loop_detector(f"detector.path={checkpoint}")
    assert loop.stream.threshold == pytest.approx(0.37)
    # an explicit detector.threshold= still wins
    assert _loop_detector(f"detector.path={checkpoint}", "detector.threshold=0.9").threshold == 0.9


def test_a_stored_operating_point_is_the_default(checkpoint: Path, tmp_path: Path) -> None:
    import shutil

    ck = Path(shutil.copytree(checkpoint, tmp_path / "ck"))
    cfg = json.loads((ck / "config.json").read_text())
    cfg["meta"]["operating_point"] = {"threshold": 0.61, "rule": "test"}
    (ck / "config.json").write_text(json.dumps(cfg))
    assert _loop_detector(f"detector.path={ck}").threshold == pytest.approx(0.61)
    assert _loop_detector(f"detector.path={ck}", "detector.threshold=0.2").threshold == 0.2
    # an operating point that chose nothing (no onsets in validation): the checkpoint's tau
    cfg["meta"]["operating_point"] = {"threshold": None, "rule": "test"}
    (ck / "config.json").write_text(json.dumps(cfg))
    assert _loop_detector(f"detector.path={ck}").threshold == pytest.approx(0.37)
