"""Short closed-loop episodes (a faster DS lookahead keeps each to ~10 s of sim time)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_module

from snapfit.closedloop.config import trial_cfg
from snapfit.closedloop.episode import load_episode, save_episode
from snapfit.closedloop.report import summarise
from snapfit.closedloop.trial import TrialResult, run_trial
from snapfit.sim.robots import load_robot
from snapfit.sim.vic import VICParams, stiffness

FAST = ["ds.lookahead_s=0.05", "episode.settle_s=0.5"]


def _run(*overrides: str, fast: bool = True) -> TrialResult:
    with initialize_config_module("snapfit.conf", version_base="1.3"):
        cfg = compose("closedloop", overrides=[*overrides, *(FAST if fast else [])])
    return run_trial(trial_cfg(cfg), 0)


@pytest.fixture(scope="module")
def runs() -> dict[str, TrialResult]:
    return {
        "impedance": _run("controller=impedance"),
        "vic": _run("controller=vic"),
        "printed": _run("controller=vic", "vic.schedule=printed"),
    }


def test_fixed_impedance_episode(runs: dict[str, TrialResult]) -> None:
    r = runs["impedance"]
    m, ep = r.metrics, r.episode
    assert m["outcome"] == "success" and m["trigger_s"] is None
    phases = ep.series["phase"]
    assert list(dict.fromkeys(phases.astype(int))) == [1, 2, 3, 4]
    assert np.all(np.diff(phases) >= 0)
    assert np.all(ep.stiffness == 2000.0)
    # the oracle fires its configured 20 ms after the snap-through (at the next 10 ms tick)
    assert 20.0 <= m["latency_ms"] <= 30.0 and m["false_triggers"] == 0
    assert ep.snap_times == [m["snap_s"]] and m["onset_label_s"] <= m["snap_s"]
    # latency from the label onset = from the drop end + the drop itself
    drop_ms = (m["snap_s"] - m["onset_label_s"]) * 1e3
    assert m["latency_onset_ms"] == pytest.approx(m["latency_ms"] + drop_ms)
    s = summarise([m, runs["vic"].metrics])
    assert s["latency_median_ms"] == pytest.approx(
        np.median([m["latency_onset_ms"], runs["vic"].metrics["latency_onset_ms"]])
    )
    assert s["latency_p95_ms"] >= s["latency_median_ms"]
    assert m["F_max_N"] >= m["F_pre_snap_N"] > 5.0  # the latch really was pushed through
    assert m["eps_sync_mm"] > 0 and m["eps_dec_mm"] > 0


def test_vic_softens_the_holding_arm_and_stops_the_inserter(
    runs: dict[str, TrialResult],
) -> None:
    imp, vic = runs["impedance"], runs["vic"]
    m, ep = vic.metrics, vic.episode
    assert m["outcome"] == "success"
    t_s = m["trigger_s"]
    assert t_s is not None and ep.detections[0] == t_s and t_s > m["snap_s"]
    # logged K follows the intended schedule from K0 towards Kf
    want = stiffness(ep.t, t_s, VICParams())
    np.testing.assert_allclose(ep.stiffness, want, rtol=0.02, atol=1.0)
    assert ep.stiffness[-1] < 150.0
    # after the trigger the inserting arm's reference is frozen (motion terminated) ...
    after = ep.t >= t_s
    assert np.ptp(ep.series["xref_insert_mm"][after]) == 0.0
    assert np.ptp(imp.episode.series["xref_insert_mm"][imp.episode.t >= t_s]) > 0.01
    # the sustained squeeze after the snap is far lower than with fixed impedance
    assert vic.episode.contact_force[-1] < 0.5 * imp.episode.contact_force[-1]


def test_aligned_position_control_seats_the_lens_and_its_force_guard_stops_the_push() -> None:
    # perfectly aligned, at the paper's DS pace: the stiff servo passes the latch, drives on
    # towards p2^(4) and the robots' collision reflex halts it at collision_force_N, below
    # the lens's break force (the same commanded pose as the compliant schemes)
    aligned = ("misalignment_mm=0", "depth_error_mm=0", "tilt_error_mrad=0")
    pos = _run("controller=position", *aligned, fast=False).metrics
    guard = load_robot("heal").collision_force_N
    assert pos["outcome"] == "success" and pos["jam"] is None
    assert pos["guard_halt_s"] is not None and pos["guard_halt_s"] > pos["snap_s"]
    assert guard <= pos["F_max_N"] < min(guard + 3.0, pos["break_N"])


def test_printed_schedule_jumps_down_and_climbs_back(runs: dict[str, TrialResult]) -> None:
    ep, t_s = runs["printed"].episode, runs["printed"].metrics["trigger_s"]
    k = ep.stiffness[ep.t > t_s]
    assert k.min() < 0.2 * 2000.0 and k[-1] > 0.9 * 2000.0
    assert np.all(np.diff(k) >= -1e-6)  # printed: monotone *increase* after the jump


def test_real_episode_round_trip(runs: dict[str, TrialResult], tmp_path: Path) -> None:
    ep = runs["vic"].episode
    back = load_episode(save_episode(ep, tmp_path / "ep"))
    assert {"fr3/link0", "heal/link0", "part", "mate"} <= set(back.body_names)
    assert all(len(g) > 0 for g in back.geoms)
    assert back.body_pos.shape == ep.body_pos.shape and back.meta["controller"] == "vic"
    np.testing.assert_allclose(back.stiffness, ep.stiffness, rtol=1e-6)


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "snapfit.cli", "closedloop", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=240,
        env={"OMP_NUM_THREADS": "1", "PATH": "/usr/bin:/bin"},
    )


def test_cli_sweep_writes_one_table(tmp_path: Path) -> None:
    # plumbing only: 2 s episodes (they end in the transport phase, before any snap)
    args = ["controller=impedance,vic", "layout.overtravel_mm=6,10", "trials=1"]
    args += ["save_episodes=false", "episode.max_s=2"]
    res = _cli("-m", *args, cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    (sweep,) = (tmp_path / "multirun").glob("*/*")
    table = (sweep / "table.md").read_text()
    for ot in ("6", "10"):
        assert f"| impedance | oracle | - | {ot} | 0/1 (0%) |" in table
        assert f"| vic | oracle | intended | {ot} | 0/1 (0%) |" in table
    assert "11/15 (73%)" in table  # the paper's numbers beside ours
    rows = (sweep / "table.csv").read_text().splitlines()
    assert len(rows) == 5
    for job in ("0", "1", "2", "3"):
        doc = json.loads((sweep / job / "summary.json").read_text())
        assert doc["summary"]["trials"] == 1
        assert (sweep / job / "contact_force.png").stat().st_size > 5000
    assert (sweep / "contact_force.png").is_file()
    assert (sweep / "fmax_vs_overtravel.png").stat().st_size > 5000  # more than one overtravel


def test_bad_schedule_is_a_user_error() -> None:
    from snapfit.errors import SnapfitError

    with initialize_config_module("snapfit.conf", version_base="1.3"):
        cfg = compose("closedloop", overrides=["vic.schedule=linear"])
    with pytest.raises(SnapfitError, match="vic.schedule"):
        trial_cfg(cfg)


@pytest.mark.parametrize(
    "args, msg",
    [
        (["detector=checkpoint", "detector.path=/nonexistent"], "no model checkpoint"),
        (["part=nope"], "part/nope"),
    ],
)
def test_cli_bad_input_is_one_line(tmp_path: Path, args: list[str], msg: str) -> None:
    res = _cli(*args, "trials=1", cwd=tmp_path)
    assert res.returncode == 2
    err = res.stderr.strip()
    assert msg in err and len(err.splitlines()) == 1 and "Traceback" not in err
    assert not (tmp_path / "closedloop-out").exists()
