from __future__ import annotations

import json
import shutil
from pathlib import Path

import duckdb
import numpy as np
import pyarrow.parquet as pq
import pytest

from snapfit.dataset import Dataset, DatasetWriter, validate, write_dataset
from snapfit.errors import SnapfitError
from trialgen import channels, fixture_trial, fixture_trials


def test_round_trip_values_dtypes_metadata(tiny_dataset: Path) -> None:
    ds = Dataset(tiny_dataset)
    assert len(ds) == 12
    for tr in fixture_trials(12):
        df = ds.read_trial(tr.meta.trial_id)
        assert len(df) == tr.n_samples
        np.testing.assert_allclose(df["t"].to_numpy(), np.arange(tr.n_samples) / 100.0)
        for name, values in tr.data.items():
            assert df[name].dtype == np.float32
            np.testing.assert_array_equal(df[name].to_numpy(), values)
        # the 7th joint of nothing here is absent: all fr3; nullable columns still float32
        m = ds.meta(tr.meta.trial_id)
        assert m.part == tr.meta.part and m.snap_times == tr.meta.snap_times
        assert m.outcome == tr.meta.outcome and m.speed_mm_s == tr.meta.speed_mm_s
        assert m.seed == tr.meta.seed and m.extra == tr.meta.extra


def test_absent_joint_is_null_not_nan(tmp_path: Path) -> None:
    path = tmp_path / "heal"
    write_dataset(path, fixture_trials(3, robot="heal"), channels())
    df = Dataset(path).read_trial(0)
    assert df["joint_vel_6"].isna().all() and not df["joint_vel_5"].isna().any()
    assert pq.read_table(path / "data/chunk-000/file-000.parquet").column("joint_vel_6").null_count
    validate(path)


def test_read_arrays_and_modality_selection(tiny_dataset: Path) -> None:
    ds = Dataset(tiny_dataset)
    t, x, names = ds.read_arrays(3, "joint_velocity")
    assert names == [f"joint_vel_{j}" for j in range(7)]
    assert x.dtype == np.float32 and x.shape == (len(t), 7)
    np.testing.assert_array_equal(x[:, 2], fixture_trial(3).data["joint_vel_2"])


def test_filters(tiny_dataset: Path) -> None:
    ds = Dataset(tiny_dataset)
    assert set(ds.select(part="usb_c")["part"]) == {"usb_c"}
    assert set(ds.select(outcome="jam").index) == {0, 5, 10}
    assert len(ds.select(part=["usb_c", "lens_frame"], robot="fr3")) == 8
    splits = ds.trials["split"].value_counts()
    assert set(splits.index) <= {"train", "val", "test"} and splits["train"] >= 6
    with pytest.raises(SnapfitError):
        ds.select(colour="red")


def test_same_inputs_byte_identical(tmp_path: Path) -> None:
    for name in ("a", "b"):
        write_dataset(tmp_path / name, fixture_trials(7), channels(), trials_per_file=3)
    files_a = sorted(
        p.relative_to(tmp_path / "a") for p in (tmp_path / "a").rglob("*") if p.is_file()
    )
    files_b = sorted(
        p.relative_to(tmp_path / "b") for p in (tmp_path / "b").rglob("*") if p.is_file()
    )
    assert files_a == files_b
    for rel in files_a:
        assert (tmp_path / "a" / rel).read_bytes() == (tmp_path / "b" / rel).read_bytes(), rel


def test_many_trials_per_file_row_group_per_trial(tiny_dataset: Path) -> None:
    pf = pq.ParquetFile(tiny_dataset / "data/chunk-000/file-000.parquet")
    assert pf.metadata.num_row_groups == 5
    assert pf.metadata.row_group(0).column(2).compression == "ZSTD"


def test_append_keeps_old_trials(tiny_dataset: Path) -> None:
    before = Dataset(tiny_dataset).read_trial(4)
    info = write_dataset(tiny_dataset, fixture_trials(4, start=12), channels())
    assert info["counts"]["trials"] == 16 and info["generation"] == 2
    ds = Dataset(tiny_dataset)
    assert ds.read_trial(4).equals(before)
    assert len(ds.read_trial(15)) == fixture_trial(15).n_samples
    validate(tiny_dataset)
    with pytest.raises(SnapfitError, match="already in the dataset"):
        DatasetWriter(tiny_dataset).add(fixture_trial(3))


def test_duckdb_reads_row_counts(tiny_dataset: Path) -> None:
    info = json.loads((tiny_dataset / "meta/info.json").read_text())
    con = duckdb.connect()
    got = dict(
        con.execute(
            f"SELECT trial_id, count(*) FROM read_parquet('{tiny_dataset}/data/**/*.parquet') "
            "GROUP BY trial_id ORDER BY trial_id"
        ).fetchall()
    )
    stated = dict(
        con.execute(
            f"SELECT trial_id, n_samples FROM read_parquet('{tiny_dataset}/meta/trials.parquet')"
        ).fetchall()
    )
    assert got == stated
    assert sum(got.values()) == info["counts"]["samples"]
    per_file = dict(
        con.execute(
            f"SELECT file, sum(n_samples) FROM read_parquet('{tiny_dataset}/meta/trials.parquet') "
            "GROUP BY file"
        ).fetchall()
    )
    assert per_file == {f: v["rows"] for f, v in info["files"].items() if f.startswith("data/")}


def test_plain_meta_copy_reads_and_appends(tiny_dataset: Path, tmp_path: Path) -> None:
    copy = tmp_path / "copy"
    shutil.copytree(tiny_dataset, copy, symlinks=False)  # meta/ becomes a real directory
    assert not (copy / "meta").is_symlink()
    validate(copy)
    write_dataset(copy, fixture_trials(2, start=40), channels())
    assert len(Dataset(copy)) == 14
    validate(copy)
