"""CSV / Parquet ingest, sidecar labels, and splitting one MCAP into several trials."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from ingest_helpers import OFFSETS, make_cfg

from snapfit.dataset import open_dataset, validate, write_dataset
from snapfit.dataset.export import export_trials
from snapfit.dataset.ingest import ingest
from snapfit.dataset.mapping import load_mapping
from snapfit.errors import SnapfitError
from trialgen import channels, fixture_trials


def signal(t: np.ndarray, trial: int) -> dict[str, np.ndarray]:
    out = {f"joint_vel_{j}": 0.1 * np.sin(2 * np.pi * (0.5 + trial) * t + j) for j in range(7)}
    out["load_axial"] = 2.0 + np.cos(2 * np.pi * 1.5 * t)
    return out


def test_long_csv_with_trial_column_and_labels(tmp_path: Path) -> None:
    rows = []
    for trial in (4, 9):
        t = np.arange(0, 3.0, 1 / 200.0)  # 200 Hz: decimated with the anti-alias filter
        df = pd.DataFrame(
            {"trial": trial, "t": 1000.0 + t, "part": "marker_cap", **signal(t, trial)}
        )
        rows.append(df)
    csv = tmp_path / "long.csv"
    pd.concat(rows).to_csv(csv, index=False)
    labels = tmp_path / "labels.csv"
    labels.write_text("trial,onset_s,source\n4,1.25,manual\n9,,manual\n")
    out = tmp_path / "ds"
    ingest(make_cfg("ingest", f"csv={csv}", f"out={out}", f"labels={labels}"))
    validate(out)
    ds = open_dataset(out)
    assert list(ds.trials.index) == [4, 9]
    assert ds.channel_names == [f"joint_vel_{j}" for j in range(7)] + ["load_axial"]
    assert (
        list(ds.trials.loc[4, "snap_times"]) == [1.25] and ds.trials.loc[4, "outcome"] == "success"
    )
    assert (
        len(ds.trials.loc[9, "snap_times"]) == 0 and ds.trials.loc[9, "outcome"] == "no_engagement"
    )
    assert set(ds.trials["part"]) == {"marker_cap"} and set(ds.trials["annotation_source"]) == {
        "manual"
    }
    for trial in (4, 9):
        t, x, names = ds.read_arrays(trial)
        want = signal(t, trial)
        for k, n in enumerate(names):
            assert np.abs(x[:, k] - want[n]).max() < 0.01 * np.ptp(want[n]) + 1e-4, (trial, n)


def test_parquet_one_file_per_trial_with_a_hole(tmp_path: Path) -> None:
    d = tmp_path / "pq"
    d.mkdir()
    for i in range(2):
        t = np.arange(0, 2.0, 0.01)
        df = pd.DataFrame({"t": t, **signal(t, i)})
        if i == 1:
            df.loc[(t > 0.8) & (t < 1.2), "load_axial"] = np.nan  # 0.4 s dropout of one sensor
        df.to_parquet(d / f"trial-{i}.parquet")
    out = tmp_path / "ds"
    ingest(make_cfg("ingest", f"parquet={d}", f"out={out}", "meta.part=usb_c"))
    ds = open_dataset(out)
    assert list(ds.trials.index) == [0, 1]
    load = ds.read_table(1, ["load_axial"]).column("load_axial")
    assert 35 <= load.null_count <= 41
    assert ds.read_table(0, ["load_axial"]).column("load_axial").null_count == 0
    assert ds.meta(1).extra["ingest"]["null_samples"] == {"load_axial": load.null_count}


def test_table_errors_name_the_file(tmp_path: Path) -> None:
    f = tmp_path / "x.csv"
    f.write_text("time,joint_vel_0\n0,1\n0.01,2\n")
    with pytest.raises(SnapfitError, match=r"x.csv: no time column 't'"):
        ingest(make_cfg("ingest", f"csv={f}", f"out={tmp_path / 'o'}"))
    ingest(make_cfg("ingest", f"csv={f}", f"out={tmp_path / 'o'}", "table.time=time"))
    g = tmp_path / "y.csv"
    g.write_text("t,speed\n0,1\n0.01,2\n")
    with pytest.raises(SnapfitError, match="y.csv: no channel columns"):
        ingest(make_cfg("ingest", f"csv={g}", f"out={tmp_path / 'p'}"))


def test_split_by_gaps_recovers_exported_trials(tmp_path: Path) -> None:
    src = tmp_path / "src"
    write_dataset(src, fixture_trials(3), channels())
    mcap = tmp_path / "three.mcap"
    export_trials(open_dataset(src), [0, 1, 2], mcap, load_mapping("paper_fr3"), gap_s=3.0)
    out = tmp_path / "ds"
    ingest(make_cfg("ingest", f"mcap={mcap}", f"out={out}", "split.by=gaps", "split.gap_s=2.0"))
    a, b = open_dataset(src), open_dataset(out)
    assert list(b.trials.index) == [0, 1, 2]
    assert list(a.trials["n_samples"]) == list(b.trials["n_samples"])


def test_split_by_sidecar_table(recording: Path, tmp_path: Path) -> None:
    # times in s since the recording's first log time (tau = 0 here)
    table = tmp_path / "trials.csv"
    table.write_text("trial,start_s,stop_s,part\n10,0.5,1.5,usb_c\n11,1.6,2.6,lens_frame\n")
    out = tmp_path / "ds"
    result = ingest(
        make_cfg(
            "ingest",
            f"mcap={recording}",
            f"out={out}",
            OFFSETS,
            "split.by=table",
            f"split.table={table}",
        )
    )
    ds = open_dataset(out)
    assert list(ds.trials.index) == [10, 11]
    assert list(ds.trials["part"]) == ["usb_c", "lens_frame"]
    assert list(ds.trials["n_samples"]) == [101, 101]
    assert result["dropped_labels"] == 0
    assert len(ds.trials.loc[10, "snap_times"]) == 0  # the snap (tau 2.0037) is in trial 11
    assert ds.trials.loc[11, "snap_times"][0] == pytest.approx(2.0037 - 1.6, abs=1e-6)


def test_resample_phase_options() -> None:
    """Zero-phase keeps a step centred (tiny pre-ringing); causal never acts before it."""
    from snapfit.dataset.resample import ResampleConfig, resample_column

    t = np.arange(0, 2.0, 0.001)
    x = (t >= 1.0).astype(float)
    grid = np.arange(0, 1.99, 0.01)
    zero = resample_column(t, x, grid, ResampleConfig())
    causal = resample_column(t, x, grid, ResampleConfig(phase="causal"))
    before = grid < 0.995
    assert np.abs(causal[before]).max() < 1e-9  # nothing before the step
    assert np.abs(zero[grid < 0.97]).max() < 0.02  # pre-ringing stays within 3 samples
    assert abs(zero[np.searchsorted(grid, 1.0)] - 0.5) < 0.1  # centred on the step
    half = grid[np.argmax(causal > 0.5)]
    assert 1.005 < half < 1.05  # the causal filter's group delay
