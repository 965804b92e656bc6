"""A recording manifest: what is known of each file in a folder of recordings.

One CSV or YAML for the folder, one row per recording::

    file,part,outcome,speed_mm_s,robot,role,split,operator
    insert_01.bag,usb_c,success,40,fr3,insert,,anna
    insert_02.bag,usb_c,jam,,fr3,insert,test,anna

``file`` is the recording's name (``insert_01.bag``, a rosbag2 directory's name, or the
name without its suffix). The known columns are trial metadata (``META_FIELDS`` and
``split``); every other column is free metadata, kept in the trial's
``extra.manifest``. An empty cell is unknown: a number becomes null, never 0.

YAML: a list of such rows, or ``{file: {column: value}}``, either optionally under
``files:`` with a ``defaults:`` row that every file starts from.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd
import yaml

from snapfit.dataset.schema import META_FIELDS, OUTCOMES, ROLES, SPLITS
from snapfit.errors import SnapfitError

_NUMERIC = ("speed_mm_s", "misalignment_mm")


def _missing(v: Any) -> bool:
    return v is None or (isinstance(v, float) and math.isnan(v)) or str(v).strip() == ""


@dataclass
class ManifestRow:
    file: str
    meta: dict[str, Any] = field(default_factory=dict)  # META_FIELDS present (None: unknown)
    split: str = ""
    extra: dict[str, Any] = field(default_factory=dict)


def _rows(path: Path) -> list[dict[str, Any]]:
    if not path.is_file():
        raise SnapfitError("manifest not found", path)
    try:
        if path.suffix.lower() in (".yaml", ".yml"):
            raw = yaml.safe_load(path.read_text())
            defaults: dict[str, Any] = {}
            if isinstance(raw, dict) and "files" in raw:
                defaults = dict(raw.get("defaults") or {})
                raw = raw["files"]
            if isinstance(raw, dict):
                raw = [{"file": k, **(v or {})} for k, v in raw.items()]
            if not isinstance(raw, list) or not all(isinstance(r, dict) for r in raw):
                raise ValueError("expected a list of rows or {file: {column: value}}")
            return [{**defaults, **r} for r in raw]
        df = pd.read_csv(path, dtype=str, keep_default_na=False)
        return df.to_dict("records")
    except (ValueError, OSError, yaml.YAMLError, pd.errors.ParserError) as e:
        raise SnapfitError(f"unreadable manifest ({e.__class__.__name__}: {e})", path) from None


def read_manifest(path: Path) -> dict[str, ManifestRow]:
    """{file key: row}; every problem of every row in one message."""
    path = Path(path)
    out: dict[str, ManifestRow] = {}
    problems: list[str] = []
    for i, r in enumerate(_rows(path), start=1):
        where = f"row {i}"
        if _missing(r.get("file")):
            problems.append(f"{where}: no file name")
            continue
        row = ManifestRow(str(r["file"]).strip())
        if row.file in out:
            problems.append(f"{where}: file {row.file!r} listed twice")
        for k, v in r.items():
            if k == "file":
                continue
            if k in _NUMERIC:
                if _missing(v):
                    row.meta[k] = None
                    continue
                try:
                    row.meta[k] = float(v)
                except (TypeError, ValueError):
                    problems.append(f"{where}: {k} {v!r} is not a number")
            elif k == "split":
                row.split = "" if _missing(v) else str(v).strip()
                if row.split not in ("", *SPLITS):
                    problems.append(f"{where}: split {v!r} not in {SPLITS}")
            elif k in META_FIELDS:
                if _missing(v):
                    continue
                row.meta[k] = int(v) if k == "seed" else str(v).strip()
            elif not _missing(v):
                row.extra[k] = v
        if row.meta.get("outcome") not in (None, *OUTCOMES):
            problems.append(f"{where}: outcome {row.meta['outcome']!r} not in {OUTCOMES}")
        if row.meta.get("role") not in (None, *ROLES):
            problems.append(f"{where}: role {row.meta['role']!r} not in {ROLES}")
        out[row.file] = row
    if problems:
        raise SnapfitError("; ".join(problems), path)
    if not out:
        raise SnapfitError("manifest lists no files", path)
    return out


def recording_key(p: Path) -> str:
    return p.name


def match(
    manifest: dict[str, ManifestRow], paths: list[Path], where: Path
) -> dict[Path, ManifestRow]:
    """Each recording's row (by name, or name without suffix); every recording must have
    one and every row a recording: both lists in one message otherwise."""
    by_name: dict[str, ManifestRow] = {}
    for key, row in manifest.items():
        by_name[key] = row
    out: dict[Path, ManifestRow] = {}
    used: set[str] = set()
    unlisted = []
    for p in paths:
        row = by_name.get(p.name) or by_name.get(p.stem)
        if row is None:
            unlisted.append(p.name)
            continue
        out[p] = row
        used.add(row.file)
    orphans = sorted(set(manifest) - used)
    if unlisted or orphans:
        parts = []
        if unlisted:
            parts.append(f"recording(s) without a manifest row: {unlisted}")
        if orphans:
            parts.append(f"row(s) naming no recording given: {orphans}")
        raise SnapfitError("; ".join(parts), where)
    return out
