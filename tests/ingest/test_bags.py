"""Acceptance (issue 18): a folder of ROS 1 .bag, rosbag2 .db3 and rosbag2 .mcap recordings,
written with rosbags' writers, ingests with one command, one manifest and one labels file.

Stated tolerance (as for the MCAP ingest): outside 50 ms around the bridged 30 ms joint
dropout and the edges of the 0.3 s wrench gap, every channel's worst error is <= 3 % and
its RMS error <= 1 % of the channel's peak-to-peak range; label times exact to 1 us.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from bag_recording import write_bag
from ingest_helpers import make_cfg, snapfit
from ingest_recording import JOINT_DROP, PULSE_TAU, SNAP_TAU, WRENCH_GAP, truth

from snapfit.dataset import open_dataset, validate
from snapfit.dataset.ingest import ingest
from snapfit.errors import SnapfitError

MAX_REL, RMS_REL = 0.03, 0.01
BASES = {  # each recording at its own ROS time
    "trial_a.bag": 1_700_000_000_000_000_000,
    "trial_b": 1_700_000_100_000_000_000,
    "trial_c": 1_700_000_200_000_000_000,
}
LATE = {"trial_b": {"load_cell": 0.5}, "trial_c": {"imu": 1.0}}
MANIFEST = """file,part,outcome,speed_mm_s,robot,split,operator
trial_a.bag,usb_c,,40,fr3,,anna
trial_b,marker_cap,,,fr3,test,ben
trial_c,lens_frame,,,,,
"""
LABELS = f"""file,onset_s,source,outcome
trial_a.bag,{SNAP_TAU},manual,
trial_b,,manual,jam
trial_c,{SNAP_TAU},manual,
"""


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("bags")
    rec = d / "recordings"
    rec.mkdir()
    write_bag(rec / "trial_a.bag", "bag", BASES["trial_a.bag"], seed=1)
    write_bag(rec / "trial_b", "db3", BASES["trial_b"], seed=2, late=LATE["trial_b"])
    write_bag(rec / "trial_c", "mcap", BASES["trial_c"], seed=3, late=LATE["trial_c"])
    (d / "manifest.csv").write_text(MANIFEST)
    (d / "labels.csv").write_text(LABELS)
    return d


def ingest_folder(folder: Path, out: Path, *more: str):
    """The one command of the walk-through: the folder's bags, its manifest and labels."""
    return snapfit(
        "ingest",
        f"bag={folder / 'recordings'}",
        f"manifest={folder / 'manifest.csv'}",
        f"labels={folder / 'labels.csv'}",
        f"out={out}",
        *more,
    )


@pytest.fixture(scope="module")
def ingested(folder: Path) -> Path:
    out = folder / "ds"
    r = ingest_folder(folder, out)
    assert r.returncode == 0, r.stderr
    assert "ingested 3 trial(s)" in r.stdout
    return out


def _by_source(ds) -> dict[str, int]:
    return {ds.meta(int(t)).extra["ingest"]["source"]: int(t) for t in ds.trials.index}


def test_values_rates_and_gaps_exact(ingested: Path) -> None:
    validate(ingested)
    ds = open_dataset(ingested)
    for name, tid in _by_source(ds).items():
        meta = ds.meta(tid)
        t, x, names = ds.read_arrays(tid)
        assert len(names) == 30
        tau = (meta.extra["ingest"]["start_ns"] - BASES[name]) / 1e9 + t  # true time
        keep = ~((tau > JOINT_DROP[0] - 0.05) & (tau < JOINT_DROP[1] + 0.05))
        keep &= ~((tau > WRENCH_GAP[0] - 0.05) & (tau < WRENCH_GAP[1] + 0.05))
        tr = truth(tau)
        for k, n in enumerate(names):
            e = (x[:, k] - tr[n])[keep]
            ptp = np.ptp(tr[n])
            assert np.isfinite(e).all(), (name, n)
            assert np.abs(e).max() <= MAX_REL * ptp, (name, n, np.abs(e).max() / ptp)
            assert np.sqrt(np.mean(e**2)) <= RMS_REL * ptp, (name, n)
        load = x[:, names.index("load_axial")]
        in_gap = (tau > WRENCH_GAP[0] + 0.005) & (tau < WRENCH_GAP[1] - 0.005)
        assert np.isnan(load[in_gap]).all() and in_gap.sum() >= 28  # null, not invented
        ((g0, g1),) = meta.extra["ingest"]["gaps_s"]["load_cell"]
        tau0 = tau[0]
        assert abs(g0 + tau0 - WRENCH_GAP[0]) <= 0.011 and abs(g1 + tau0 - WRENCH_GAP[1]) <= 0.011
        rates = meta.extra["ingest"]["native_rate_hz"]
        want = {"joints": 1000, "load_cell": 500, "imu": 400, "microphones": 100, "tactile": 50}
        for s, hz in want.items():
            assert rates[s] == pytest.approx(hz, rel=0.01), (name, s)


def test_labels_outcome_part_and_nulls_per_file(ingested: Path) -> None:
    ds = open_dataset(ingested)
    ids = _by_source(ds)
    tr = ds.trials
    a, b, c = (ids[k] for k in ("trial_a.bag", "trial_b", "trial_c"))
    assert [tr.loc[i, "part"] for i in (a, b, c)] == ["usb_c", "marker_cap", "lens_frame"]
    assert [tr.loc[i, "outcome"] for i in (a, b, c)] == ["success", "jam", "success"]
    assert tr.loc[a, "speed_mm_s"] == 40.0
    assert np.isnan(tr.loc[b, "speed_mm_s"]) and np.isnan(tr.loc[c, "speed_mm_s"])  # null
    assert ds.read_table(b, ["load_axial"]).num_rows > 0
    meta_b = ds.meta(b)
    assert meta_b.speed_mm_s is None and meta_b.misalignment_mm is None
    assert meta_b.extra["manifest"] == {"operator": "ben"}
    assert tr.loc[b, "split"] == "test"  # from the manifest
    assert (tr["split"] == "val").sum() >= 1 and (tr["split"] == "test").sum() >= 1
    for i, name in ((a, "trial_a.bag"), (c, "trial_c")):
        meta = ds.meta(i)
        (snap,) = meta.snap_times
        absolute = meta.extra["ingest"]["start_ns"] + snap * 1e9
        assert abs(absolute - (BASES[name] + SNAP_TAU * 1e9)) < 1e3  # 1 us
        assert meta.annotation_source == "manual"
    assert list(tr.loc[b, "snap_times"]) == []


def test_late_stream_does_not_move_labels(ingested: Path, folder: Path, tmp_path: Path) -> None:
    """trial_c's IMU starts 1 s late: the trial is cropped to 1 s later, and the label still
    sits where the transient is in the signals. Counting onsets from the cropped trial
    start (label_time=trial, the old behaviour) moves them by the crop."""
    ds = open_dataset(ingested)
    c = _by_source(ds)["trial_c"]
    meta = ds.meta(c)
    start = meta.extra["ingest"]["start_s"]
    assert start == pytest.approx(1.0, abs=0.01)
    assert meta.extra["ingest"]["stream_start_s"]["imu"] == pytest.approx(1.0, abs=0.01)
    t, x, names = ds.read_arrays(c)
    peak = t[np.nanargmax(x[:, names.index("load_axial")])]  # the pulse, in trial time
    (snap,) = meta.snap_times
    assert abs((snap - peak) - (SNAP_TAU - PULSE_TAU)) <= 0.011  # one grid sample
    # the same onsets keyed by trial id and counted from the cropped start: moved by 1 s
    labels = tmp_path / "by_trial.csv"
    labels.write_text(f"trial,onset_s,source\n2,{SNAP_TAU},manual\n")
    rec = folder / "recordings" / "trial_c"
    for label_time, shift in (("recording", 0.0), ("trial", start)):
        out = tmp_path / label_time
        ingest(
            make_cfg(
                "ingest",
                f"bag={rec}",
                f"out={out}",
                f"labels={labels}",
                "first_trial_id=2",
                f"label_time={label_time}",
            )
        )
        (got,) = open_dataset(out).meta(2).snap_times
        assert abs(got - (snap + shift)) < 1e-6  # trial: 1 s after the transient, silently


def test_absolute_label_time(folder: Path, tmp_path: Path) -> None:
    labels = tmp_path / "abs.csv"
    ros_s = (BASES["trial_a.bag"] + round(SNAP_TAU * 1e9)) / 1e9
    labels.write_text(f"file,onset_s,source\ntrial_a.bag,{ros_s!r},manual\n")
    out = tmp_path / "ds"
    bag = folder / "recordings" / "trial_a.bag"
    ingest(
        make_cfg("ingest", f"bag={bag}", f"out={out}", f"labels={labels}", "label_time=absolute")
    )
    meta = open_dataset(out).meta(0)
    absolute = meta.extra["ingest"]["start_ns"] + meta.snap_times[0] * 1e9
    assert abs(absolute - (BASES["trial_a.bag"] + SNAP_TAU * 1e9)) < 1e3


def test_mcap_file_and_bag_directory_decode_the_same(folder: Path, tmp_path: Path) -> None:
    """The rosbag2 directory (read by rosbags) and its .mcap storage file (walked by the mcap
    library, decoded by the same rosbags typestore) give the same dataset values."""
    d = folder / "recordings" / "trial_c"
    got = []
    for src in (d, d / "trial_c.mcap"):
        out = tmp_path / src.name.replace(".", "_")
        ingest(make_cfg("ingest", f"bag={src}", f"out={out}"))
        got.append(open_dataset(out).read_arrays(0)[1])
    np.testing.assert_array_equal(got[0], got[1])


def test_all_topics_differ_one_message_and_a_suggested_mapping(tmp_path: Path) -> None:
    renamed = {
        "/franka/joint_states": "/joint_states",
        "/ft_sensor/wrench": "/load_cell/wrench",
        "/xsens/imu": "/imu/data",
        "/audio/envelope": "/contact_mic/envelope",
        "/fingers/fsr": "/tactile/fsr",
    }
    rec = write_bag(tmp_path / "lab.bag", "bag", BASES["trial_a.bag"], topics=renamed)
    out = tmp_path / "ds"
    r = snapfit("ingest", f"bag={rec}", f"out={out}")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    (line,) = r.stderr.strip().splitlines()
    for wanted, recorded in renamed.items():
        assert repr(recorded) in line  # every missing mapped topic, in one message
        assert wanted in line  # every topic the recording has, with its type
    for typ in ("JointState", "WrenchStamped", "Imu", "Float32MultiArray"):
        assert typ in line
    assert "mapping.streams.joints.topic=/franka/joint_states" in line
    assert "mapping.streams.imu.topic=/xsens/imu" in line
    assert "mapping.streams.tactile.topic=/fingers/fsr" in line
    assert not out.exists()
    # the suggested mapping on stdout is a working mapping file
    suggested = yaml.safe_load(r.stdout)
    assert suggested["streams"]["microphones"]["topic"] == "/audio/envelope"
    f = tmp_path / "suggested.yaml"
    f.write_text(r.stdout)
    ingest(make_cfg("ingest", f"bag={rec}", f"out={out}", f"mapping_file={f}"))
    assert open_dataset(out).channel_names[:7] == [f"joint_pos_{j}" for j in range(7)]


def test_dry_run_writes_nothing(folder: Path, tmp_path: Path) -> None:
    before = sorted(str(p) for p in folder.rglob("*"))
    out = tmp_path / "never"
    r = ingest_folder(folder, out, "dry_run=true")
    assert r.returncode == 0, r.stderr
    assert "dry run: 3 trial(s) planned, nothing written" in r.stdout
    assert "trial_c: 4.00 s, 1 trial(s)" in r.stdout and "part lens_frame" in r.stdout
    assert "'imu': 1.0" in r.stdout  # the late stream's start is in the plan
    assert not out.exists()
    assert sorted(str(p) for p in folder.rglob("*")) == before


def test_manifest_must_cover_every_recording(folder: Path, tmp_path: Path) -> None:
    m = tmp_path / "m.csv"
    m.write_text("file,part\ntrial_a.bag,usb_c\ntrial_x.bag,usb_c\n")
    with pytest.raises(SnapfitError) as e:
        ingest(
            make_cfg(
                "ingest", f"bag={folder / 'recordings'}", f"manifest={m}", f"out={tmp_path / 'o'}"
            )
        )
    msg = str(e.value)
    assert "['trial_b', 'trial_c']" in msg and "['trial_x.bag']" in msg
    y = tmp_path / "m.yaml"
    y.write_text(
        yaml.safe_dump(
            {
                "defaults": {"part": "usb_c", "robot": "fr3"},
                "files": {"trial_a.bag": {"speed_mm_s": 25}, "trial_b": None, "trial_c": None},
            }
        )
    )
    out = tmp_path / "y"
    ingest(make_cfg("ingest", f"bag={folder / 'recordings'}", f"manifest={y}", f"out={out}"))
    ds = open_dataset(out)
    assert set(ds.trials["part"]) == {"usb_c"} and ds.trials["speed_mm_s"].iloc[0] == 25.0
    assert json.loads(json.dumps(ds.info["channels"]))[0]["frame"] == "joint_0"


def test_unreadable_bag_is_one_line(tmp_path: Path, folder: Path) -> None:
    bad = tmp_path / "cut.bag"
    data = (folder / "recordings" / "trial_a.bag").read_bytes()
    bad.write_bytes(data[: len(data) // 3])
    r = snapfit("ingest", f"bag={bad}", f"out={tmp_path / 'o'}")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert str(bad) in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "o").exists()
    shutil.rmtree(tmp_path / "o", ignore_errors=True)
