"""export -> ingest recovers the trials: values, nulls, labels and metadata."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from ingest_helpers import make_cfg, snapfit
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from snapfit.dataset import open_dataset, validate, write_dataset
from snapfit.dataset.export import export_trials
from snapfit.dataset.ingest import ingest
from snapfit.dataset.mapping import load_mapping
from trialgen import channels, fixture_trial

META = ("robot", "part", "role", "speed_mm_s", "outcome", "annotation_source", "n_samples")


@pytest.fixture(scope="module")
def source(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("src") / "ds"
    # a 7-DoF FR3 trial with a snap, and a 6-DoF trial without one (7th joint null)
    write_dataset(path, [fixture_trial(1), fixture_trial(5, robot="heal")], channels())
    return path


def assert_same_trials(src: Path, back: Path) -> None:
    a, b = open_dataset(src), open_dataset(back)
    assert sorted(a.trials.index) == sorted(b.trials.index)
    for tid in a.trials.index:
        ra, rb = a.trials.loc[tid], b.trials.loc[tid]
        for k in META:
            assert ra[k] == rb[k], (tid, k)
        np.testing.assert_allclose(ra["snap_times"], rb["snap_times"], atol=1e-6)
        _, xa, na = a.read_arrays(tid)
        _, xb, nb = b.read_arrays(tid, na)
        assert nb == na
        np.testing.assert_array_equal(np.isnan(xa), np.isnan(xb))
        np.testing.assert_allclose(xa, xb, rtol=1e-6, atol=1e-7, equal_nan=True)


def test_cli_roundtrip(source: Path, tmp_path: Path) -> None:
    mcap = tmp_path / "trials.mcap"
    r = snapfit("export", f"dataset={source}", "trial=all", f"out={mcap}")
    assert r.returncode == 0, r.stderr
    assert "exported 2 trial(s)" in r.stdout
    back = tmp_path / "back"
    ingest(make_cfg("ingest", f"mcap={mcap}", f"out={back}", "split.by=topic"))
    validate(back)
    assert_same_trials(source, back)


def test_export_is_standard_ros2(source: Path, tmp_path: Path) -> None:
    """Any ROS 2 / Foxglove reader decodes it: check with mcap_ros2's own decoder."""
    out = tmp_path / "one.mcap"
    export_trials(open_dataset(source), [1], out, load_mapping("paper_fr3"))
    with open(out, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        schemas = {
            c.topic: reader.get_summary().schemas[c.schema_id].name
            for c in reader.get_summary().channels.values()
        }
        first = {}
        for _, channel, _, msg in reader.iter_decoded_messages():
            first.setdefault(channel.topic, msg)
    assert schemas["/joint_states"] == "sensor_msgs/msg/JointState"
    assert schemas["/load_cell/wrench"] == "geometry_msgs/msg/WrenchStamped"
    assert schemas["/imu/data"] == "sensor_msgs/msg/Imu"
    assert schemas["/snap"] == "std_msgs/msg/Bool"
    js = first["/joint_states"]
    assert list(js.name) == [f"fr3_joint{j}" for j in range(1, 8)] and len(js.velocity) == 7
    ds = open_dataset(source)
    assert js.velocity[3] == pytest.approx(float(ds.read_trial(1)["joint_vel_3"].iloc[0]))


def test_json_channels_roundtrip(source: Path, tmp_path: Path) -> None:
    """A mapping with JSON-encoded MCAP channels works both ways."""
    from importlib import resources

    raw = yaml.safe_load(
        resources.files("snapfit.conf").joinpath("mapping/paper_fr3.yaml").read_text()
    )
    for name in ("tactile", "microphones", "imu"):
        raw["streams"][name]["encoding"] = "json"
        raw["streams"][name]["type"] = f"snapfit/{name}"
    mapping_file = tmp_path / "json_mapping.yaml"
    mapping_file.write_text(yaml.safe_dump(raw))
    mcap = tmp_path / "json.mcap"
    export_trials(open_dataset(source), [1, 5], mcap, load_mapping(mapping_file))
    with open(mcap, "rb") as f:
        encodings = {
            c.topic: c.message_encoding for c in make_reader(f).get_summary().channels.values()
        }
    assert encodings["/tactile/fsr"] == "json" and encodings["/joint_states"] == "cdr"
    back = tmp_path / "back"
    ingest(
        make_cfg(
            "ingest",
            f"mcap={mcap}",
            f"out={back}",
            f"mapping_file={mapping_file}",
            "split.by=topic",
        )
    )
    assert_same_trials(source, back)
