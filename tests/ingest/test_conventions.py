"""Issue 18, item 4: the ROS conventions are written into the channel table and followed
(the synthetic accelerometer's +g at rest is tested in tests/sim/test_physics.py)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from bag_recording import write_bag
from ingest_helpers import make_cfg
from ingest_recording import truth

from snapfit.dataset import open_dataset
from snapfit.dataset.ingest import ingest
from snapfit.dataset.schema import channels_from_table, standard_channels
from snapfit.errors import SnapfitError

BASE = 1_700_000_000_000_000_000


def test_channel_table_states_frame_axis_and_semantics() -> None:
    ch = {c.name: c for c in standard_channels()}
    assert all(c.axis for c in ch.values() if c.modality != "microphone")
    assert ch["acc_z"].semantics == "specific_force" and ch["acc_z"].axis == "+z"
    assert "z up" in ch["acc_z"].frame
    assert {ch[f"joint_effort_{j}"].semantics for j in range(7)} == {"measured"}
    assert ch["joint_pos_3"].frame == "joint_3"
    # a channel table written before the conventions still loads (its effort is measured)
    old = [{"name": "joint_effort_0", "modality": "joint_effort", "unit": "N*m",
            "sensor": "s", "mounting": "joint_0", "nullable": False}]  # fmt: skip
    assert channels_from_table(old)[0].semantics == "measured"


def _mapping_file(tmp_path: Path, edit) -> Path:
    raw = yaml.safe_load(_paper_text())
    edit(raw)
    f = tmp_path / "m.yaml"
    f.write_text(yaml.safe_dump(raw))
    return f


def _paper_text() -> str:
    from importlib import resources

    return resources.files("snapfit.conf").joinpath("mapping", "paper_fr3.yaml").read_text()


@pytest.fixture(scope="module")
def bag(tmp_path_factory) -> Path:
    return write_bag(tmp_path_factory.mktemp("conv") / "one.bag", "bag", BASE, seed=7)


def test_effort_semantics_flip_and_scale_by_mapping(bag: Path, tmp_path: Path) -> None:
    def edit(raw):
        raw["streams"]["joints"]["effort"] = "external"  # a driver publishing tau_ext
        raw["streams"]["imu"]["channels"]["acc_z"] = {
            "expr": "linear_acceleration.z",
            "scale": -1.0,  # an IMU mounted upside down
        }
        raw["channel_info"] = {"acc_z": {"frame": "imu_link (mounted z down, flipped)"}}

    out = tmp_path / "ds"
    ingest(
        make_cfg(
            "ingest", f"bag={bag}", f"out={out}", f"mapping_file={_mapping_file(tmp_path, edit)}"
        )
    )
    ds = open_dataset(out)
    table = {c["name"]: c for c in ds.info["channels"]}
    assert table["joint_effort_0"]["semantics"] == "external"
    assert table["acc_z"]["frame"].startswith("imu_link") and table["acc_z"]["axis"] == "+z"
    meta = ds.meta(0)
    t, x, names = ds.read_arrays(0)
    tau = (meta.extra["ingest"]["start_ns"] - BASE) / 1e9 + t
    acc_z = x[:, names.index("acc_z")]
    assert np.abs(acc_z + truth(tau)["acc_z"]).max() < 0.03 * 9.81  # flipped: -9.81 at rest


def test_bad_effort_semantics_is_one_sentence(bag: Path, tmp_path: Path) -> None:
    def edit(raw):
        raw["streams"]["joints"]["effort"] = "gravity_free"

    f = _mapping_file(tmp_path, edit)
    with pytest.raises(SnapfitError, match="effort semantics must be one of"):
        ingest(make_cfg("ingest", f"bag={bag}", f"out={tmp_path / 'o'}", f"mapping_file={f}"))
    assert not (tmp_path / "o").exists()
