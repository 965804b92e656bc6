"""Where the trials of a recording are: one window per trial (``split.by`` of ingest).

``none``: the span every stream covers; ``gaps``: bursts between silences on every
stream; ``topic``: a Bool trial topic (true while a trial runs); ``table``: a sidecar
table of start/stop times. Times are s since the recording origin.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from snapfit.dataset.bags import Recording, StreamData
from snapfit.dataset.schema import META_FIELDS
from snapfit.errors import SnapfitError


@dataclass
class Window:
    """One trial's span in a recording (s since the recording origin) and what is known of it."""

    start: float
    stop: float
    meta: dict[str, Any] = field(default_factory=dict)


# -- splitting -------------------------------------------------------------------


def _coverage(streams: dict[str, StreamData], lo: float, hi: float) -> tuple[float, float] | None:
    """The span every stream with data in [lo, hi] covers (their intersection)."""
    starts, stops = [], []
    for s in streams.values():
        t = s.t[(s.t >= lo) & (s.t <= hi)]
        if len(t) >= 2:
            starts.append(t.min())
            stops.append(t.max())
    if not starts or max(starts) >= min(stops):
        return None
    return float(max(starts)), float(min(stops))


def split_windows(rec: Recording, split: DictConfig, path: Path) -> list[Window]:
    by = split.by
    if by == "none":
        span = _coverage(rec.streams, -np.inf, np.inf)
        if span is None:
            raise SnapfitError("the mapped streams do not overlap in time", path)
        return [Window(*span)]
    if by == "gaps":
        t = np.sort(np.concatenate([s.t for s in rec.streams.values()]))
        cuts = np.flatnonzero(np.diff(t) > float(split.gap_s))
        edges = [t[0], *[(t[i] + t[i + 1]) / 2 for i in cuts], t[-1]]
        out = []
        for lo, hi in zip(edges[:-1], edges[1:], strict=True):
            span = _coverage(rec.streams, lo, hi)
            if span is not None and span[1] - span[0] >= float(split.min_trial_s):
                out.append(Window(*span))
        if not out:
            raise SnapfitError(f"no trial found between gaps longer than {split.gap_s} s", path)
        return out
    if by == "topic":
        if not rec.trial_marks:
            raise SnapfitError(
                "split.by=topic, but the mapping's trial topic has no messages in the recording",
                path,
            )
        out, start = [], None
        for t, high in rec.trial_marks:
            if high and start is None:
                start = t
            elif not high and start is not None:
                out.append(Window(start, t))
                start = None
        if start is not None:  # recording ended inside a trial
            span = _coverage(rec.streams, start, np.inf)
            if span is not None:
                out.append(Window(start, span[1]))
        return out
    if by == "table":
        if not split.table:
            raise SnapfitError("split.by=table needs split.table=FILE (trial,start_s,stop_s,...)")
        return _table_windows(Path(split.table))
    raise SnapfitError(f"unknown split.by={by!r} (none | gaps | topic | table)")


def _table_windows(path: Path) -> list[Window]:
    """A sidecar table: one row per trial, times in s since the recording's first log time."""
    if not path.is_file():
        raise SnapfitError("split table not found", path)
    try:
        df = pd.read_json(path) if path.suffix == ".json" else pd.read_csv(path)
    except (ValueError, OSError) as e:
        raise SnapfitError(f"unreadable split table ({e})", path) from None
    missing = {"start_s", "stop_s"} - set(df.columns)
    if missing:
        raise SnapfitError(f"split table lacks column(s) {sorted(missing)}", path)
    out = []
    for _, row in df.iterrows():
        meta = {k: row[k] for k in (*META_FIELDS, "trial") if k in df.columns and pd.notna(row[k])}
        if "trial" in meta:
            meta["trial_id"] = int(meta.pop("trial"))
        out.append(Window(float(row["start_s"]), float(row["stop_s"]), meta))
    return out


def attach_exported_meta(rec: Recording, windows: list[Window]) -> None:
    """Trials exported by ``snapfit export`` carry their metadata: match it by start time."""
    for m in rec.trial_meta:
        try:
            start = (int(m["start_ns"]) - rec.origin_ns) / 1e9
        except (KeyError, ValueError):
            continue
        for w in windows:
            if abs(w.start - start) < 5e-3 and not w.meta:
                keys = (*META_FIELDS, "trial_id", "annotation_source", "extra")
                w.meta = {k: m[k] for k in keys if k in m}
