"""The integrity check readers run first: sha256 on first open and after a change only."""

from __future__ import annotations

import importlib
import os
from pathlib import Path

import pytest

from snapfit.dataset.guard import check_integrity, check_out_dir, check_out_file
from snapfit.errors import SnapfitError, ValidationError

FIRST = "data/chunk-000/file-000.parquet"
# the package re-exports the function `validate`, which hides the module of that name
validate_mod = importlib.import_module("snapfit.dataset.validate")


def test_sha256_only_when_new_or_changed(
    tiny_dataset: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("SNAPFIT_CACHE", str(tmp_path / "cache"))
    hashed: list[str] = []
    real = validate_mod.sha256_file
    monkeypatch.setattr(validate_mod, "sha256_file", lambda p: hashed.append(p) or real(p))
    check_integrity(tiny_dataset)
    assert hashed  # first open: the full check
    hashed.clear()
    check_integrity(tiny_dataset)
    assert not hashed  # unchanged: sizes and times only
    # one byte changed, size and mtime put back: ctime still tells
    p = tiny_dataset / FIRST
    st = p.stat()
    b = bytearray(p.read_bytes())
    b[len(b) // 2] ^= 0xFF
    p.write_bytes(bytes(b))
    os.utime(p, ns=(st.st_atime_ns, st.st_mtime_ns))
    with pytest.raises(ValidationError, match="sha256"):
        check_integrity(tiny_dataset)


def test_cheap_check_catches_truncation_without_hashing(
    tiny_dataset: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("SNAPFIT_CACHE", str(tmp_path / "cache"))
    check_integrity(tiny_dataset)
    p = tiny_dataset / FIRST
    p.write_bytes(p.read_bytes()[:-10])
    monkeypatch.setattr(validate_mod, "sha256_file", lambda p: pytest.fail("hashed"))
    with pytest.raises(ValidationError, match="bytes"):
        check_integrity(tiny_dataset)


def test_out_checks_create_nothing(tmp_path: Path) -> None:
    check_out_dir(tmp_path / "a" / "b")
    check_out_file(tmp_path / "c" / "x.rrd")
    assert sorted(p.name for p in tmp_path.iterdir()) == []
    (tmp_path / "f").write_text("x")
    with pytest.raises(SnapfitError, match="is a file"):
        check_out_dir(tmp_path / "f")
    with pytest.raises(SnapfitError, match="Not a directory"):
        check_out_file(tmp_path / "f" / "x.rrd")
    with pytest.raises(SnapfitError, match="is a directory"):
        check_out_file(tmp_path)


def test_reading_inside_own_write_does_not_wait(tiny_dataset: Path) -> None:
    from snapfit.dataset import Dataset, DatasetWriter, validate

    w = DatasetWriter(tiny_dataset)
    try:
        assert validate(tiny_dataset)["counts"]["trials"] == 12  # no self-deadlock
        assert len(Dataset(tiny_dataset).trials) == 12
        with pytest.raises(SnapfitError, match="already writing"):
            DatasetWriter(tiny_dataset)
    finally:
        w.discard()
    DatasetWriter(tiny_dataset).discard()  # the lock was released
