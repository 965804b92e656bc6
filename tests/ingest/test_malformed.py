"""Bad MCAP input: one sentence naming the file or topic, exit 2, nothing written."""

from __future__ import annotations

from pathlib import Path

import pytest
from ingest_helpers import make_cfg, snapfit
from mcap_ros2.writer import Writer

from snapfit.dataset import write_dataset
from snapfit.dataset.ingest import ingest
from snapfit.dataset.ingest_mcap import msgdef
from snapfit.errors import SnapfitError
from trialgen import channels, fixture_trials


def one_line_error(r) -> str:
    assert r.returncode == 2, (r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    return lines[0]


def small_mcap(path: Path, joint_schema: tuple[str, str] | None = None, imu: bool = True) -> Path:
    """0.5 s of every paper topic at 100 Hz; optionally a wrong joint schema or no IMU."""
    types = {
        "/joint_states": "sensor_msgs/msg/JointState",
        "/load_cell/wrench": "geometry_msgs/msg/WrenchStamped",
        "/imu/data": "sensor_msgs/msg/Imu",
        "/contact_mic/envelope": "std_msgs/msg/Float32MultiArray",
        "/tactile/fsr": "std_msgs/msg/Float32MultiArray",
    }
    if not imu:
        del types["/imu/data"]
    with open(path, "wb") as f, Writer(f) as w:
        schemas = {}
        for topic, t in types.items():
            if topic == "/joint_states" and joint_schema is not None:
                schemas[topic] = w.register_msgdef(*joint_schema)
            else:
                schemas[topic] = w.register_msgdef(t, msgdef(t))
        for i in range(50):
            ns = 1_700_000_000 * 10**9 + i * 10**7
            hdr = {"stamp": {"sec": ns // 10**9, "nanosec": ns % 10**9}}
            msgs = {
                "/joint_states": {"header": hdr, "name": ["fr3_joint1"], "position": [0.1 * i]},
                "/load_cell/wrench": {"header": hdr},
                "/imu/data": {"header": hdr},
                "/contact_mic/envelope": {"data": [1.0, 2.0]},
                "/tactile/fsr": {"data": [1.0, 2.0]},
            }
            if joint_schema is not None:
                msgs["/joint_states"] = {"a": 1.0}
            for topic in types:
                w.write_message(topic, schemas[topic], msgs[topic], log_time=ns)
    return path


def test_small_mcap_is_fine(tmp_path: Path) -> None:
    """The control: the same builder without a defect ingests (so the failures below are real)."""
    out = tmp_path / "ok"
    ingest(make_cfg("ingest", f"mcap={small_mcap(tmp_path / 'ok.mcap')}", f"out={out}"))
    assert (out / "meta" / "info.json").is_file()


def test_truncated(recording: Path, tmp_path: Path) -> None:
    bad = tmp_path / "cut.mcap"
    data = recording.read_bytes()
    bad.write_bytes(data[: len(data) // 2])
    out = tmp_path / "out"
    msg = one_line_error(snapfit("ingest", f"mcap={bad}", f"out={out}"))
    assert str(bad) in msg and "truncated or corrupt MCAP" in msg
    assert not out.exists()


def test_not_mcap_at_all(tmp_path: Path) -> None:
    bad = tmp_path / "notes.mcap"
    bad.write_text("this is not a recording\n")
    with pytest.raises(SnapfitError, match="notes.mcap: truncated or corrupt MCAP"):
        ingest(make_cfg("ingest", f"mcap={bad}", f"out={tmp_path / 'out'}"))
    assert not (tmp_path / "out").exists()


def test_unknown_schema(tmp_path: Path) -> None:
    bad = small_mcap(tmp_path / "odd.mcap", joint_schema=("custom_msgs/msg/Joints", "float64 a"))
    out = tmp_path / "out"
    msg = one_line_error(snapfit("ingest", f"mcap={bad}", f"out={out}"))
    assert "'/joint_states'" in msg and "custom_msgs/msg/Joints" in msg and str(bad) in msg
    assert "sensor_msgs/msg/JointState" in msg
    assert not out.exists()


def test_missing_mapped_topic(tmp_path: Path) -> None:
    bad = small_mcap(tmp_path / "no_imu.mcap", imu=False)
    out = tmp_path / "out"
    msg = one_line_error(snapfit("ingest", f"mcap={bad}", f"out={out}"))
    assert "mapped topic(s) not in the recording: '/imu/data' (stream 'imu'" in msg
    assert str(bad) in msg
    assert not out.exists()


def test_failed_append_leaves_dataset_unchanged(recording: Path, tmp_path: Path) -> None:
    ds = tmp_path / "ds"
    write_dataset(ds, fixture_trials(3), channels())
    before = {p.relative_to(ds): p.read_bytes() for p in ds.rglob("*") if p.is_file()}
    bad = tmp_path / "cut.mcap"
    bad.write_bytes(recording.read_bytes()[:5000])
    with pytest.raises(SnapfitError, match="truncated"):
        ingest(make_cfg("ingest", f"mcap={bad}", f"out={ds}"))
    after = {p.relative_to(ds): p.read_bytes() for p in ds.rglob("*") if p.is_file()}
    assert after == before
