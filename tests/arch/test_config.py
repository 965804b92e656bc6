"""One source of config values: typed and range-checked at compose time (exit 2, one line,
before any work), and ``part.*`` overrides reach the simulation."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest


def snapfit(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "snapfit.cli", *args], capture_output=True, text=True, cwd=cwd
    )


BAD = [
    (["synth", "n_trials=abc"], "'abc'"),
    (["synth", "speeds_mm_s=fast"], "speeds_mm_s=fast"),
    (["synth", "+n_trails=3"], "n_trails"),
    (["synth", "hard_negative_frac=2.5"], "hard_negative_frac must be in [0, 1], got 2.5"),
    (["synth", "misalign_sd_mm=-3"], "misalign_sd_mm must be >= 0"),
    (["synth", "shards=0"], "shards must be >= 1, got 0"),
    (["synth", "n_trials=2", "shards=3"], "shards (3) must be <= n_trials (2)"),
    (["merge", "out=m", "sources=[a]", "mode=copy"], "mode must be move or link, not 'copy'"),
    (["merge", "out=m", "sources=[a]", "splits=mine"], "splits must be reassign or keep"),
    (["train", "train.epochs=abc"], "'abc'"),
    (["train", "train.epochs=-3"], "train.epochs must be >= 1, got -3"),
    (["train", "model.d_h=big"], "'big'"),
    (["train", "split.val_fraction=2"], "val_fraction"),
    (["eval", "checkpoint=c", "dataset=d", "subset=bogus"], "'bogus'"),
    (["closedloop", "trials=abc"], "'abc'"),
    (["closedloop", "trials=0"], "trials must be >= 1"),
    (["closedloop", "misalignment_mm=-3"], "misalignment_mm must be >= 0"),
    (["closedloop", "part.break_N=abc"], "'abc'"),
    (["closedloop", "part.brake_N=30"], "brake_N"),  # an unknown part key is refused
    (["closedloop", "part.lip.strength_MPa=-40"], "lip values must be > 0"),
    (["closedloop", "+foo=1"], "foo"),
]


@pytest.mark.parametrize("args, msg", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_value_is_one_line_exit_2(tmp_path: Path, args: list[str], msg: str) -> None:
    if args[0] in ("synth", "train"):
        args = [*args, f"out={tmp_path / 'out'}"]
    if args[0] == "train":
        args.append(f"dataset={tmp_path / 'nothing-here'}")
    r = snapfit(*args, cwd=tmp_path)
    err = r.stderr.strip()
    assert r.returncode == 2, err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert msg in err
    assert not (tmp_path / "out").exists() and not (tmp_path / "closedloop-out").exists()


def test_train_type_error_comes_before_any_loading(tmp_path: Path) -> None:
    """No dataset, no torch: the typed config fails as it is composed."""
    t0 = time.perf_counter()
    r = snapfit("train", "train.epochs=abc", "dataset=/nonexistent", f"out={tmp_path}")
    assert r.returncode == 2 and "train.epochs=abc" in r.stderr
    assert "dataset" not in r.stderr.split("train.epochs=abc")[1]  # not the missing dataset
    assert time.perf_counter() - t0 < 60


def test_part_override_reaches_the_simulation(tmp_path: Path) -> None:
    """part.break_N=5: the lens breaks in every insertion (catalog: 34 N), and the trial
    record (summary.json: the part the job simulated) says 5 N."""
    r = snapfit(
        "closedloop",
        "part.break_N=5",
        "trials=1",
        "controller=impedance",
        "ds.lookahead_s=0.05",
        "episode.settle_s=0.5",
        "save_episodes=false",
        "plots=false",
        f"out={tmp_path / 'cl'}",
    )
    assert r.returncode == 0, r.stderr[-2000:]
    doc = json.loads((tmp_path / "cl" / "summary.json").read_text())
    assert doc["config"]["part_spec"]["break_N"] == 5.0
    trial = doc["trials"][0]
    assert trial["outcome"] == "fracture" and trial["fractured"], trial


def test_part_geometry_and_lip_overrides_reach_the_simulated_part() -> None:
    """part.lip.* and part.geometry.* change the PartSpec the world's snap law runs: the
    derived break force, clearance and capture follow, and so do the drawn lens's."""
    from hydra import compose, initialize_config_module

    from snapfit.closedloop.config import trial_cfg
    from snapfit.closedloop.trial import run_trial

    short = ["episode.max_s=0.5", "controller=impedance"]
    with initialize_config_module("snapfit.conf", version_base="1.3"):
        base = trial_cfg(compose("closedloop", overrides=short))
        over = ["part.lip.strength_MPa=80", "part.geometry.bore_mm=41.0"]
        mine = trial_cfg(compose("closedloop", overrides=[*short, *over]))
    assert mine.part_spec.break_N == pytest.approx(2 * base.part_spec.break_N)
    assert mine.part_spec.clearance_mm == pytest.approx(0.5)
    assert mine.part_spec.capture_mm == pytest.approx(base.part_spec.capture_mm + 0.2)
    # the trial's own lens (drawn around the spec, same seed) carries the override
    b0, b1 = (run_trial(c, 0).metrics["break_N"] for c in (base, mine))
    assert b1 == pytest.approx(2 * b0)
