"""Acceptance: a real-CDR ROS 2 MCAP (1 kHz joints with jitter, 500 Hz wrench, 400 Hz IMU,
a dropped-message gap, clock offsets) ingests to the known 100 Hz signals.

Stated tolerance: outside 50 ms around the bridged 30 ms joint dropout, every
channel's worst error is <= 3 % and its RMS error <= 1 % of the channel's
peak-to-peak range; snap label times are exact to 1 us.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from ingest_helpers import OFFSETS, make_cfg
from ingest_recording import BASE_NS, JOINT_DROP, SNAP_TAU, WRENCH_GAP, truth

from snapfit.dataset import open_dataset, validate
from snapfit.dataset.ingest import ingest

MAX_REL, RMS_REL = 0.03, 0.01


def errors(
    ds_path: Path,
) -> tuple[dict[str, tuple[float, float]], np.ndarray, list[str], np.ndarray]:
    ds = open_dataset(ds_path)
    meta = ds.meta(int(ds.trials.index[0]))
    t, x, names = ds.read_arrays(meta.trial_id)
    tau = (meta.extra["ingest"]["start_ns"] - BASE_NS) / 1e9 + t  # grid in true time
    tr = truth(tau)
    keep = ~((tau > JOINT_DROP[0] - 0.05) & (tau < JOINT_DROP[1] + 0.05))
    out = {}
    for k, n in enumerate(names):
        e = (x[:, k] - tr[n])[keep]
        ptp = np.ptp(tr[n])
        out[n] = (np.nanmax(np.abs(e)) / ptp, np.sqrt(np.nanmean(e**2)) / ptp)
    return out, x, names, tau


@pytest.fixture(scope="module")
def ingested(recording: Path, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("ing") / "ds"
    ingest(make_cfg("ingest", f"mcap={recording}", f"out={out}", OFFSETS, "meta.part=usb_c"))
    return out


def test_recovers_known_signals(ingested: Path) -> None:
    validate(ingested)
    err, x, names, tau = errors(ingested)
    assert len(names) == 30 and x.shape[0] == 400  # 4 s at 100 Hz, every paper channel
    for n, (worst, rms) in err.items():
        assert worst <= MAX_REL and rms <= RMS_REL, (n, worst, rms)


def test_gap_is_null_and_flagged(ingested: Path) -> None:
    ds = open_dataset(ingested)
    meta = ds.meta(0)
    _, x, names, tau = errors(ingested)
    load = x[:, names.index("load_axial")]
    in_gap = (tau > WRENCH_GAP[0] + 0.005) & (tau < WRENCH_GAP[1] - 0.005)
    assert np.isnan(load[in_gap]).all()  # stored as null (read back as NaN)
    assert np.isfinite(load[~in_gap]).sum() >= 400 - 31
    # null in Parquet, not NaN
    table = ds.read_table(0, ["load_axial"])
    assert table.column("load_axial").null_count == int(np.isnan(load).sum())
    ((g0, g1),) = meta.extra["ingest"]["gaps_s"]["load_cell"]
    tau0 = tau[0]
    assert abs(g0 + tau0 - WRENCH_GAP[0]) <= 0.011 and abs(g1 + tau0 - WRENCH_GAP[1]) <= 0.011
    # the 30 ms joint dropout is shorter than max_gap_s: bridged, not flagged
    assert "joints" not in meta.extra["ingest"]["gaps_s"]
    assert np.isfinite(x[:, names.index("joint_vel_0")]).all()


def test_label_time_right(ingested: Path) -> None:
    ds = open_dataset(ingested)
    meta = ds.meta(0)
    tau0 = (meta.extra["ingest"]["start_ns"] - BASE_NS) / 1e9
    assert len(meta.snap_times) == 1
    assert abs(meta.snap_times[0] + tau0 - SNAP_TAU) < 1e-6
    assert meta.annotation_source == "manual" and meta.outcome == "success"
    assert meta.part == "usb_c" and meta.robot == "fr3"


def test_native_rates_reported(ingested: Path) -> None:
    rates = open_dataset(ingested).meta(0).extra["ingest"]["native_rate_hz"]
    assert rates["joints"] == pytest.approx(1000, rel=0.01)
    assert rates["load_cell"] == pytest.approx(500, rel=0.01)
    assert rates["imu"] == pytest.approx(400, rel=0.01)
    assert rates["tactile"] == pytest.approx(50, rel=0.01)


def test_tolerance_fails_without_antialiasing_or_offsets(recording: Path, tmp_path: Path) -> None:
    """The tolerance is tight enough to catch naive decimation and ignored clock offsets."""
    naive = tmp_path / "naive"
    ingest(
        make_cfg(
            "ingest", f"mcap={recording}", f"out={naive}", OFFSETS, "resample.decimate_above=1000"
        )
    )
    err, *_ = errors(naive)
    assert max(err["joint_vel_0"]) > 5 * MAX_REL  # the 180 Hz tone aliased to 20 Hz
    no_off = tmp_path / "no_offsets"
    ingest(make_cfg("ingest", f"mcap={recording}", f"out={no_off}"))
    err, *_ = errors(no_off)
    assert err["load_axial"][0] > 3 * MAX_REL  # the 12 ms shifted pulse


def test_appending_a_second_recording(recording: Path, tmp_path: Path) -> None:
    out = tmp_path / "ds"
    for part in ("usb_c", "marker_cap"):
        ingest(make_cfg("ingest", f"mcap={recording}", f"out={out}", OFFSETS, f"meta.part={part}"))
    validate(out)
    ds = open_dataset(out)
    assert list(ds.trials.index) == [0, 1] and list(ds.trials["part"]) == ["usb_c", "marker_cap"]
    assert ds.info["generation"] == 2
