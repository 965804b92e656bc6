"""Trials -> .rrd, read back with rerun's own reader: paths, rows per channel, snap times."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from viz_rrdread import blueprint_count, marker_peak_ns, recordings

from snapfit.app import check_overrides
from snapfit.dataset import Dataset, write_dataset
from snapfit.errors import SnapfitError
from snapfit.viz.app import main
from trialgen import channels, fixture_trials


def run_viz(*overrides: str) -> None:
    main(check_overrides("viz", list(overrides)))


def test_one_trial_paths_rows_and_snap_time(tiny_dataset: Path, tmp_path: Path) -> None:
    ds = Dataset(tiny_dataset)
    trial = 1  # fixture trials with id % 5 != 0 succeed with one snap
    meta = ds.meta(trial)
    assert meta.snap_times
    out = tmp_path / "t.rrd"
    run_viz(f"dataset={tiny_dataset}", f"trial={trial}", f"out={out}")
    recs = recordings(out)
    assert list(recs) == [f"trial-{trial}"]
    ents = recs[f"trial-{trial}"]
    n = int(ds.trials.loc[trial, "n_samples"])
    t, x, names = ds.read_arrays(trial)

    # one entity per modality, one row per sample, one series per channel (named with its unit)
    for modality in {c.modality for c in ds.channels}:
        chans = [c for c in ds.channels if c.modality == modality]
        ent = ents[f"/signals/{modality}"]
        assert ent.rows == n
        assert all(len(v) == len(chans) for v in ent.columns["Scalars:scalars"])
        assert ent.static["SeriesLines:names"] == [f"{c.name} [{c.unit}]" for c in chans]
        np.testing.assert_allclose(ent.times_s(), t, atol=1e-9)
        got = np.array(ent.columns["Scalars:scalars"])
        want = x[:, [names.index(c.name) for c in chans]]
        np.testing.assert_allclose(got, want, rtol=1e-6)
        # the ground-truth onset marker of this modality's view sits at the snap time
        marker = ents[f"/signals/{modality}/snap_onset/0"]
        assert marker_peak_ns(marker) == round(meta.snap_times[0] * 1e9)

    # the snap annotation sits exactly at the ground-truth time (ns resolution)
    gt = ents["/events/ground_truth"]
    snap_rows = [i for i, txt in enumerate(gt.columns["TextLog:text"]) if "snap onset" in txt[0]]
    assert [gt.times_ns[i] for i in snap_rows] == [round(s * 1e9) for s in meta.snap_times]
    assert meta.outcome in gt.columns["TextLog:text"][0][0]
    doc = ents["/meta"].static["TextDocument:text"][0]
    assert f"# Trial {trial}" in doc and f"| outcome | {meta.outcome} |" in doc
    assert blueprint_count(out) == 1


def test_filter_gives_one_recording_per_trial(tiny_dataset: Path, tmp_path: Path) -> None:
    ds = Dataset(tiny_dataset)
    want = ds.select(part="usb_c").index.tolist()
    out = tmp_path / "viz" / "usb.rrd"
    run_viz(f"dataset={tiny_dataset}", "filter.part=usb_c", f"out={out}")
    recs = recordings(out)
    assert sorted(recs) == sorted(f"trial-{i}" for i in want)
    for i in want:
        ents = recs[f"trial-{i}"]
        assert ents["/signals/load_axial"].rows == int(ds.trials.loc[i, "n_samples"])
        # a jam (no snap) has no onset marker at all, a success has exactly its onsets
        snaps = ds.meta(i).snap_times
        assert ("/signals/load_axial/snap_onset/0" in ents) == bool(snaps)
    assert blueprint_count(out) == 1  # one layout shared by every trial
    assert [p.name for p in out.parent.iterdir()] == ["usb.rrd"]  # temp parts cleaned up


def test_six_dof_robot_drops_the_null_joint(tmp_path: Path) -> None:
    path = tmp_path / "heal"
    write_dataset(path, fixture_trials(3, robot="heal"), channels())
    out = tmp_path / "h.rrd"
    run_viz(f"dataset={path}", "trial=[0,2]", f"out={out}")
    recs = recordings(out)
    assert sorted(recs) == ["trial-0", "trial-2"]
    ent = recs["trial-2"]["/signals/joint_velocity"]
    assert ent.static["SeriesLines:names"] == [f"joint_vel_{j} [rad/s]" for j in range(6)]
    assert {len(v) for v in ent.columns["Scalars:scalars"]} == {6}
    assert "/signals/joint_velocity/snap_onset/0" in recs["trial-2"]


@pytest.mark.parametrize(
    ("overrides", "match"),
    [
        (["trial=99"], "no trial"),
        ([], "say which trials"),
        (["filter.part=nonexistent"], "no trial matches"),
        (["trial=x"], "trial must be"),
    ],
)
def test_bad_selection_is_one_sentence(
    tiny_dataset: Path, tmp_path: Path, overrides: list[str], match: str
) -> None:
    out = tmp_path / "x.rrd"
    with pytest.raises(SnapfitError, match=match):
        run_viz(f"dataset={tiny_dataset}", f"out={out}", *overrides)
    assert not out.exists()


def test_cli_writes_file_and_reports_errors(tiny_dataset: Path, tmp_path: Path) -> None:
    import subprocess

    out = tmp_path / "cli.rrd"
    ok = subprocess.run(
        [
            sys.executable,
            "-m",
            "snapfit.cli",
            "viz",
            f"dataset={tiny_dataset}",
            "trial=[3,4]",
            f"out={out}",
        ],
        capture_output=True,
        text=True,
    )
    assert ok.returncode == 0, ok.stderr
    assert "2 trial recording(s)" in ok.stdout and out.is_file()
    bad = subprocess.run(
        [sys.executable, "-m", "snapfit.cli", "viz", f"dataset={tmp_path}", "trial=1"],
        capture_output=True,
        text=True,
    )
    assert bad.returncode == 2
    assert bad.stderr.strip().count("\n") == 0 and "not a snapfit dataset" in bad.stderr


def test_partial_gap_stays_a_gap(tmp_path: Path) -> None:
    """An ingest gap (null samples of a nullable channel) is NaN in its series only."""
    trials = fixture_trials(2)
    vel6 = trials[1].data["joint_vel_6"]
    vel6[50:60] = np.nan
    path = tmp_path / "gap"
    write_dataset(path, trials, channels())
    out = tmp_path / "g.rrd"
    run_viz(f"dataset={path}", "trial=1", f"out={out}")
    ent = recordings(out)["trial-1"]["/signals/joint_velocity"]
    x = np.array(ent.columns["Scalars:scalars"])
    assert x.shape == (trials[1].n_samples, 7)
    assert np.isnan(x[50:60, 6]).all() and np.isfinite(np.delete(x, np.s_[50:60], 0)).all()
    assert np.isfinite(x[:, :6]).all()
