"""Each corruption is rejected with one line naming the file, exit 2, nothing modified."""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq
import pytest

FIRST = "data/chunk-000/file-000.parquet"


def resign(root: Path, rel: str) -> None:
    """Update info.json's checksum of ``rel`` so the check reaches the contents."""
    info_path = root / "meta/info.json"
    info = json.loads(info_path.read_text())
    p = root / rel
    info["files"][rel].update(
        sha256=hashlib.sha256(p.read_bytes()).hexdigest(), bytes=p.stat().st_size
    )
    info_path.write_text(json.dumps(info))


def rewrite(root: Path, fn: Callable[[pa.Table], pa.Table], rel: str = FIRST) -> None:
    table = fn(pq.read_table(root / rel))
    pq.write_table(table, root / rel, row_group_size=10_000)
    resign(root, rel)


def truncate(root: Path) -> None:
    p = root / FIRST
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])


def truncate_resigned(root: Path) -> None:
    truncate(root)
    resign(root, FIRST)


def flip_bytes(root: Path) -> None:
    p = root / FIRST
    b = bytearray(p.read_bytes())
    b[len(b) // 2] ^= 0xFF
    p.write_bytes(bytes(b))


def missing_column(root: Path) -> None:
    rewrite(root, lambda t: t.drop_columns(["load_axial"]))


def extra_column(root: Path) -> None:
    rewrite(root, lambda t: t.append_column("bogus", pa.array([0.0] * t.num_rows, pa.float32())))


def wrong_dtype(root: Path) -> None:
    def cast(t: pa.Table) -> pa.Table:
        i = t.schema.get_field_index("acc_x")
        return t.set_column(i, "acc_x", pc.cast(t.column("acc_x"), pa.float64()))

    rewrite(root, cast)


def non_monotonic_time(root: Path) -> None:
    def swap(t: pa.Table) -> pa.Table:
        tt = t.column("t").to_pylist()
        tt[5], tt[6] = tt[6], tt[5]
        return t.set_column(1, "t", pa.array(tt, pa.float64()))

    rewrite(root, swap)


def off_grid_time(root: Path) -> None:
    rewrite(root, lambda t: t.set_column(1, "t", pc.multiply(t.column("t"), 1.01)))


def overlapping_ranges(root: Path) -> None:
    rel = "meta/trials.parquet"
    t = pq.read_table(root / rel)
    starts = t.column("row_start").to_pylist()
    stops = t.column("row_stop").to_pylist()
    starts[1] -= 10
    stops[1] -= 10
    t = t.set_column(t.schema.get_field_index("row_start"), "row_start", pa.array(starts))
    t = t.set_column(t.schema.get_field_index("row_stop"), "row_stop", pa.array(stops))
    pq.write_table(t, root / rel)
    resign(root, rel)


def unknown_version(root: Path) -> None:
    p = root / "meta/info.json"
    info = json.loads(p.read_text())
    info["format"] = "snapfit/9"
    p.write_text(json.dumps(info))


def nan_value(root: Path) -> None:
    def poke(t: pa.Table) -> pa.Table:
        i = t.schema.get_field_index("load_axial")
        v = t.column("load_axial").to_pylist()
        v[3] = float("nan")
        return t.set_column(i, "load_axial", pa.array(v, pa.float32()))

    rewrite(root, poke)


def null_in_required(root: Path) -> None:
    def poke(t: pa.Table) -> pa.Table:
        i = t.schema.get_field_index("load_shear")
        v = t.column("load_shear").to_pylist()
        v[3] = None
        return t.set_column(i, "load_shear", pa.array(v, pa.float32()))

    rewrite(root, poke)


def deleted_file(root: Path) -> None:
    (root / FIRST).unlink()


def corrupt_info_json(root: Path) -> None:
    (root / "meta/info.json").write_text("{ not json")


CORRUPTIONS = {
    truncate: ("file-000.parquet", "truncated"),
    truncate_resigned: ("file-000.parquet", "not a readable Parquet"),
    flip_bytes: ("file-000.parquet", "sha256"),
    missing_column: ("file-000.parquet", "missing column"),
    extra_column: ("file-000.parquet", "unknown column"),
    wrong_dtype: ("file-000.parquet", "type double"),
    non_monotonic_time: ("file-000.parquet", "not monotonic"),
    off_grid_time: ("file-000.parquet", "100.0 Hz grid"),
    overlapping_ranges: ("file-000.parquet", "overlaps"),
    unknown_version: ("info.json", "unknown format version"),
    nan_value: ("file-000.parquet", "NaN"),
    null_in_required: ("file-000.parquet", "nulls"),
    deleted_file: ("file-000.parquet", "missing"),
    corrupt_info_json: ("info.json", "not valid JSON"),
}


def snapshot(root: Path) -> dict[str, bytes]:
    return {str(p): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def run_validate(path: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "snapfit.cli", "validate", f"dataset={path}"],
        capture_output=True,
        text=True,
        env={**os.environ, "HYDRA_FULL_ERROR": ""},
    )


def test_valid_dataset_passes(tiny_dataset: Path) -> None:
    r = run_validate(tiny_dataset)
    assert r.returncode == 0, r.stderr
    assert "valid snapfit/1 dataset — 12 trials" in r.stdout


@pytest.mark.parametrize("corrupt", list(CORRUPTIONS), ids=lambda f: f.__name__)
def test_corruption_rejected(tiny_dataset: Path, corrupt) -> None:
    corrupt(tiny_dataset)
    before = snapshot(tiny_dataset)
    r = run_validate(tiny_dataset)
    names_file, problem = CORRUPTIONS[corrupt]
    assert r.returncode == 2, (r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert names_file in lines[0] and problem in lines[0], lines[0]
    assert "Traceback" not in r.stderr
    assert snapshot(tiny_dataset) == before
