"""``snapfit validate path=DIR``: check a dataset against snapfit/1, read-only.

The first problem found is raised as a ValidationError naming the file; the
checks run cheapest first (format, checksums) so a corrupt file is reported as
corrupt before its contents are parsed.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from snapfit.dataset.atomic import sha256_file
from snapfit.dataset.layout import dataset_arg
from snapfit.dataset.schema import (
    FORMAT_VERSION,
    OUTCOMES,
    TRIAL_SCHEMA,
    channels_from_table,
    data_schema,
)
from snapfit.errors import ValidationError

TIME_TOLERANCE = 1e-6  # s; t is float64 k/rate, so any jitter means a broken grid


def read_info(root: Path) -> dict[str, Any]:
    path = root / "meta" / "info.json"
    if not root.is_dir():
        raise ValidationError("no such dataset directory", root)
    if not path.is_file():
        raise ValidationError("missing (not a snapfit dataset, or a write never finished)", path)
    try:
        info = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ValidationError(f"not valid JSON ({e.__class__.__name__})", path) from None
    if not isinstance(info, dict) or info.get("format") != FORMAT_VERSION:
        got = info.get("format") if isinstance(info, dict) else None
        raise ValidationError(f"unknown format version {got!r}, expected {FORMAT_VERSION!r}", path)
    for key in ("sample_rate_hz", "channels", "files", "counts", "split"):
        if key not in info:
            raise ValidationError(f"lacks the key {key!r}", path)
    try:
        channels_from_table(info["channels"])
    except (TypeError, ValueError) as e:
        raise ValidationError(f"bad channel table ({e})", path) from None
    return info


def _check_files(root: Path, info: dict[str, Any]) -> None:
    for rel, entry in info["files"].items():
        p = root / rel
        if not p.is_file():
            raise ValidationError("listed in meta/info.json but missing", p)
        size = p.stat().st_size
        if size != entry.get("bytes"):
            raise ValidationError(
                f"has {size} bytes, meta/info.json says {entry.get('bytes')} (truncated?)", p
            )
        if sha256_file(p) != entry.get("sha256"):
            raise ValidationError("sha256 does not match meta/info.json (corrupted)", p)


def _read_parquet(path: Path) -> pq.ParquetFile:
    try:
        return pq.ParquetFile(path)
    except (OSError, pa.ArrowException) as e:
        raise ValidationError(f"not a readable Parquet file ({e})", path) from None


def _check_schema(path: Path, got: pa.Schema, want: pa.Schema) -> None:
    got_names, want_names = got.names, want.names
    missing = [n for n in want_names if n not in got_names]
    if missing:
        raise ValidationError(f"missing column(s) {missing}", path)
    extra = [n for n in got_names if n not in want_names]
    if extra:
        raise ValidationError(f"unknown column(s) {extra} not in the channel table", path)
    if got_names != want_names:
        raise ValidationError("columns are not in channel-table order", path)
    for f in want:
        g = got.field(f.name)
        if g.type != f.type:
            raise ValidationError(f"column {f.name!r} has type {g.type}, expected {f.type}", path)


def _check_trials_table(root: Path, info: dict[str, Any]) -> pa.Table:
    path = root / "meta" / "trials.parquet"
    pf = _read_parquet(path)
    _check_schema(path, pf.schema_arrow, TRIAL_SCHEMA)
    trials = pf.read()
    ids = trials.column("trial_id").to_numpy()
    if len(np.unique(ids)) != len(ids):
        raise ValidationError("duplicate trial_id", path)
    if trials.num_rows != info["counts"]["trials"]:
        raise ValidationError(
            f"has {trials.num_rows} trials, meta/info.json says {info['counts']['trials']}", path
        )
    bad = set(trials.column("outcome").to_pylist()) - set(OUTCOMES)
    if bad:
        raise ValidationError(f"unknown outcome(s) {sorted(bad)}", path)
    listed = {f for f in info["files"] if f.startswith("data/")}
    used = set(trials.column("file").to_pylist())
    if used - listed:
        raise ValidationError(f"refers to unlisted data files {sorted(used - listed)}", path)
    return trials


def _check_ranges(path: Path, rows: list[dict[str, Any]], n_rows: int) -> None:
    rows = sorted(rows, key=lambda r: r["row_start"])
    end = 0
    for r in rows:
        if r["row_stop"] - r["row_start"] != r["n_samples"] or r["n_samples"] <= 0:
            raise ValidationError(
                f"trial {r['trial_id']}: row range disagrees with n_samples", path
            )
        if r["row_start"] < end:
            raise ValidationError(f"trial {r['trial_id']}: row range overlaps another trial", path)
        end = r["row_stop"]
    if end != n_rows:
        raise ValidationError(f"trial row ranges cover {end} rows of {n_rows}", path)


def _check_samples(path: Path, table: pa.Table, rows: list[dict[str, Any]], info, channels) -> None:
    tid = table.column("trial_id").to_numpy()
    t = table.column("t").to_numpy()
    step = 1.0 / float(info["sample_rate_hz"])
    for r in rows:
        s, e = r["row_start"], r["row_stop"]
        if not (tid[s:e] == r["trial_id"]).all():
            raise ValidationError(f"rows {s}:{e} do not all belong to trial {r['trial_id']}", path)
        tt = t[s:e]
        if np.any(np.diff(tt) <= 0):
            raise ValidationError(f"trial {r['trial_id']}: time is not monotonic", path)
        if np.abs(tt - tt[0] - step * np.arange(len(tt))).max() > TIME_TOLERANCE:
            raise ValidationError(
                f"trial {r['trial_id']}: time is not on the {info['sample_rate_hz']} Hz grid", path
            )
        for st in r["snap_times"] or []:
            if not (tt[0] <= st <= tt[-1]):
                raise ValidationError(
                    f"trial {r['trial_id']}: snap time {st} s outside the trial", path
                )
    if np.any(np.diff(tid) < 0):
        raise ValidationError("rows are not sorted by trial_id", path)
    for ch in channels:
        col = table.column(ch.name)
        if col.null_count and not ch.nullable:
            raise ValidationError(f"channel {ch.name!r} holds nulls but is not nullable", path)
        if pc.any(pc.is_nan(col)).as_py():
            raise ValidationError(
                f"channel {ch.name!r} holds NaN (missing data must be null)", path
            )


def extra_files(root: Path, info: dict[str, Any]) -> tuple[list[str], list[str]]:
    """Files under ``data/`` that info.json does not list: (errors, warnings).

    An unlisted ``*.parquet`` is an error (``data/**/*.parquet`` readers such as
    duckdb would count it); one an unfinished write left (named in the writer's
    journal) and anything else is a warning. A running writer's hidden staging
    files are not reported."""
    from snapfit.dataset.journal import is_staging_name, journal_files

    data = root / "data"
    if not data.is_dir():
        return [], []
    listed = set(info["files"])
    unfinished = journal_files(root)
    errors, warns = [], []
    for p in sorted(data.rglob("*")):
        rel = p.relative_to(root).as_posix()
        if p.is_dir() or rel in listed or is_staging_name(p.name):
            continue
        if rel in unfinished:
            warns.append(f"{rel}: left by an unfinished write (the next write removes it)")
        elif p.name.endswith(".parquet"):
            errors.append(f"{rel}: a Parquet file under data/ that meta/info.json does not list")
        else:
            warns.append(f"{rel}: not part of the dataset (not listed in meta/info.json)")
    return errors, warns


def validate(
    path: str | Path, *, warnings: list[str] | None = None, locked: bool = False
) -> dict[str, Any]:
    """Check everything; return the info dict, or raise ValidationError.

    Problems that do not make the dataset wrong (stray files) are appended to
    ``warnings``. ``locked``: the caller already holds the dataset's lock (a writer)."""
    from snapfit.dataset.lock import reader_lock

    if locked:
        return _validate(Path(path), warnings)
    with reader_lock(Path(path)):
        return _validate(Path(path), warnings)


def _validate(root: Path, warnings: list[str] | None) -> dict[str, Any]:
    info = read_info(root)
    _check_files(root, info)
    errors, warns = extra_files(root, info)
    if errors:
        raise ValidationError(errors[0], root)
    if warnings is not None:
        warnings.extend(warns)
    channels = channels_from_table(info["channels"])
    want = data_schema(channels)
    trials = _check_trials_table(root, info)
    by_file: dict[str, list[dict[str, Any]]] = {}
    for r in trials.to_pylist():
        by_file.setdefault(r["file"], []).append(r)
    total = 0
    for rel in sorted(f for f in info["files"] if f.startswith("data/")):
        p = root / rel
        pf = _read_parquet(p)
        _check_schema(p, pf.schema_arrow, want)
        rows = by_file.get(rel, [])
        _check_ranges(p, rows, pf.metadata.num_rows)
        try:
            table = pf.read()
        except (OSError, pa.ArrowException) as e:
            raise ValidationError(f"unreadable Parquet data ({e})", p) from None
        _check_samples(p, table, rows, info, channels)
        total += table.num_rows
    if total != info["counts"]["samples"]:
        raise ValidationError(
            f"data files hold {total} samples, counts say {info['counts']['samples']}",
            root / "meta" / "info.json",
        )
    return info


def main(cfg) -> None:
    path = dataset_arg(cfg)
    warns: list[str] = []
    info = validate(path, warnings=warns)
    for w in warns:
        print(f"snapfit: warning: {path}/{w}", file=sys.stderr)
    c = info["counts"]
    print(
        f"{path}: valid {FORMAT_VERSION} dataset — {c['trials']} trials, "
        f"{c['samples']} samples, {c['files']} data files, outcomes {c['by_outcome']}"
    )
