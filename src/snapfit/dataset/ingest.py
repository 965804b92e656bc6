"""``snapfit ingest mcap=FILE|csv=FILE|parquet=FILE out=DIR``: recordings -> a snapfit/1 dataset.

Every input is first read completely into trials in memory, so any problem
(truncated file, unknown schema, missing topic, bad label file) is raised
before the dataset writer exists: a failed ingest writes nothing. The writer
then commits atomically (see ``dataset/store.py``).
"""

from __future__ import annotations

import glob
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from omegaconf import DictConfig, ListConfig, OmegaConf

from snapfit.dataset.atomic import sha256_file
from snapfit.dataset.guard import check_out_dir
from snapfit.dataset.ingest_mcap import Recording, StreamData, read_mcap
from snapfit.dataset.labels import LabelSet, read_label_file
from snapfit.dataset.mapping import Mapping, mapping_from_cfg
from snapfit.dataset.resample import ResampleConfig, grid_for, null_runs, resample_stream
from snapfit.dataset.schema import (
    META_FIELDS,
    OUTCOMES,
    ROLES,
    SAMPLE_RATE_HZ,
    Channel,
    Trial,
    TrialMeta,
)
from snapfit.dataset.store import DatasetWriter, check_new_dataset_dir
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


def _attach_exported_meta(rec: Recording, windows: list[Window]) -> None:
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


# -- building trials -----------------------------------------------------------------


def _typed_meta(raw: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in raw.items():
        if k in ("speed_mm_s", "misalignment_mm"):
            out[k] = float(v)
        elif k in ("seed", "trial_id"):
            out[k] = int(v)
        elif k != "extra":
            out[k] = str(v)
    return out


def build_trial(
    rec: Recording,
    window: Window,
    trial_id: int,
    channels: list[Channel],
    defaults: dict[str, Any],
    rcfg: ResampleConfig,
    labels: LabelSet | None,
) -> Trial:
    grid = grid_for(window.start, window.stop)
    if len(grid) < 2:
        raise SnapfitError(f"trial {trial_id}: shorter than two 100 Hz samples", rec.source)
    pad = 0.5  # s of context either side, so the anti-alias filter has no edge effect
    data: dict[str, np.ndarray] = {}
    gaps: dict[str, list[list[float]]] = {}
    rates: dict[str, float] = {}
    for s in rec.streams.values():
        sel = (s.t >= window.start - pad) & (s.t <= window.stop + pad)
        values, rate = resample_stream(s.t[sel], s.x[sel], grid, rcfg)
        rates[s.name] = round(rate, 3)
        runs = null_runs(values, grid - window.start)
        if runs:
            gaps[s.name] = runs
        for k, name in enumerate(s.channels):
            data[name] = values[:, k].astype(np.float32)
    names = {c.name for c in channels}
    data = {k: v for k, v in data.items() if k in names}
    nulls = {k: int(np.isnan(v).sum()) for k, v in data.items() if np.isnan(v).any()}

    meta = {**defaults, **_typed_meta(window.meta)}
    tid = int(meta.pop("trial_id", trial_id))
    t_end = (len(grid) - 1) / SAMPLE_RATE_HZ
    if labels is not None and labels.has(tid):
        snaps, source = labels.onsets(tid), labels.source(tid)
    else:
        on = rec.label_onsets
        snaps = [float(x) for x in on[(on >= window.start) & (on <= window.start + t_end)]]
        snaps = [round(x - window.start, 6) for x in snaps]
        source = meta.pop("annotation_source", None) or (rec.label_source if snaps else "ingest")
    meta.pop("annotation_source", None)
    outside = [x for x in snaps if not 0.0 <= x <= t_end]
    if outside:
        raise SnapfitError(
            f"trial {tid}: label onset(s) {outside} s lie outside the trial (0..{t_end:.2f} s)",
            labels.path if labels is not None else rec.source,
        )
    if "outcome" not in meta:
        meta["outcome"] = (
            "success" if snaps else defaults.get("outcome_without_snap", "no_engagement")
        )
    meta.pop("outcome_without_snap", None)
    if meta["outcome"] not in OUTCOMES or meta.get("role", "insert") not in ROLES:
        raise SnapfitError(
            f"trial {tid}: outcome {meta['outcome']!r} / role {meta.get('role')!r} not in "
            f"{OUTCOMES} / {ROLES}",
            rec.source,
        )
    extra = json.loads(window.meta["extra"]) if "extra" in window.meta else {}
    extra["ingest"] = {
        "source": Path(rec.source).name,
        "start_s": round(window.start, 6),  # since the recording origin
        "start_ns": int(rec.origin_ns + round(window.start * 1e9)),  # absolute (ROS) time
        "native_rate_hz": rates,
        "gaps_s": gaps,
        "null_samples": nulls,
    }
    tm = TrialMeta(
        trial_id=tid,
        snap_times=sorted(snaps),
        annotation_source=source,
        extra=extra,
        **{k: v for k, v in meta.items() if k in META_FIELDS},
    )
    return Trial(tm, data)


def recording_trials(
    rec: Recording,
    windows: list[Window],
    channels: list[Channel],
    defaults: dict[str, Any],
    rcfg: ResampleConfig,
    labels: LabelSet | None,
    next_id: int,
) -> list[Trial]:
    out = []
    for w in windows:
        out.append(build_trial(rec, w, next_id, channels, defaults, rcfg, labels))
        next_id = max(next_id, out[-1].meta.trial_id) + 1
    return out


# -- the command -----------------------------------------------------------------------


def _paths(value: Any, what: str) -> list[Path]:
    items = list(value) if isinstance(value, list | tuple | ListConfig) else [value]
    out: list[Path] = []
    for item in items:
        p = Path(str(item))
        if p.is_dir():
            out += sorted(p.glob(f"*.{what}"))
        elif any(ch in str(item) for ch in "*?["):
            out += sorted(Path(x) for x in glob.glob(str(item)))
        else:
            out.append(p)
    if not out:
        raise SnapfitError(f"no {what} files match {value!r}")
    for p in out:
        if not p.is_file():
            raise SnapfitError("input file not found", p)
    return out


def _next_trial_id(out: Path, cfg: DictConfig) -> int:
    if cfg.first_trial_id is not None:
        return int(cfg.first_trial_id)
    info = out / "meta" / "trials.parquet"
    if info.is_file():
        ids = pd.read_parquet(info, columns=["trial_id"])["trial_id"]
        return int(ids.max()) + 1 if len(ids) else 0
    return 0


def ingest(cfg: DictConfig) -> dict[str, Any]:
    """Run an ingest described by the ``ingest`` config; return the new info.json."""
    inputs = [k for k in ("mcap", "csv", "parquet") if cfg.get(k)]
    if len(inputs) != 1:
        raise SnapfitError("give exactly one input: mcap=FILE, csv=FILE or parquet=FILE")
    kind = inputs[0]
    out = Path(cfg.out)
    check_out_dir(out)
    check_new_dataset_dir(out)  # appending to a dataset is fine; to a user's folder is not
    rcfg = ResampleConfig(**OmegaConf.to_container(cfg.resample, resolve=True))
    labels = read_label_file(Path(cfg.labels)) if cfg.labels else None
    next_id = _next_trial_id(out, cfg)
    offsets = OmegaConf.to_container(cfg.clock_offsets, resolve=True) if cfg.clock_offsets else {}
    trials: list[Trial] = []
    sources: list[dict[str, Any]] = []
    dropped = 0
    if kind == "mcap":
        mapping = mapping_from_cfg(cfg).with_offsets(offsets)
        channels = mapping.channels()
        defaults = _defaults(cfg, mapping)
        for path in _paths(cfg.mcap, "mcap"):
            rec = read_mcap(path, mapping)
            windows = split_windows(rec, cfg.split, path)
            _attach_exported_meta(rec, windows)
            new = recording_trials(rec, windows, channels, defaults, rcfg, labels, next_id)
            on = rec.label_onsets
            inside = sum(int(((on >= w.start) & (on <= w.stop)).sum()) for w in windows)
            dropped += len(on) - inside  # presses between trials: reported, not invented
            trials += new
            next_id = max([next_id, *(t.meta.trial_id + 1 for t in new)])
            sources.append({"file": str(path), "sha256": sha256_file(path), "trials": len(new)})
        mapping_name = mapping.name
    else:
        from snapfit.dataset.ingest_table import read_tables

        paths = _paths(cfg[kind], kind)
        recs, channels = read_tables(paths, kind, cfg.table, offsets)
        defaults = _defaults(cfg, None)
        for key, rec, meta in recs:
            t = rec.streams["table"].t
            w = Window(float(t.min()), float(t.max()), dict(meta))
            if key is not None:
                w.meta["trial_id"] = key
            trials += recording_trials(rec, [w], channels, defaults, rcfg, labels, next_id)
            next_id = max(next_id, trials[-1].meta.trial_id + 1)
        sources = [{"file": str(p), "sha256": sha256_file(p)} for p in paths]
        mapping_name = None
    if not trials:
        raise SnapfitError("no trials found in the input")
    if labels is not None:
        unknown = sorted(set(labels.trials) - {t.meta.trial_id for t in trials})
        if unknown:
            raise SnapfitError(
                f"labels for trial(s) {unknown} that the input does not hold", labels.path
            )
    provenance = {
        "command": "ingest",
        "inputs": sources,
        "mapping": mapping_name,
        "config": OmegaConf.to_container(cfg, resolve=True),
    }
    with DatasetWriter(out, channels, provenance=provenance) as w:
        for tr in trials:
            w.add(tr)
    return {"trials": trials, "out": out, "dropped_labels": dropped}


def _defaults(cfg: DictConfig, mapping: Mapping | None) -> dict[str, Any]:
    d: dict[str, Any] = {
        "robot": cfg.meta.robot or (mapping.robot if mapping else "unknown"),
        "part": cfg.meta.part or (mapping.part if mapping else "unknown"),
        "role": cfg.meta.role,
        "outcome_without_snap": cfg.meta.outcome_without_snap,
    }
    return d


def main(cfg: DictConfig) -> None:
    result = ingest(cfg)
    trials: list[Trial] = result["trials"]
    n = sum(t.n_samples for t in trials)
    snaps = sum(len(t.meta.snap_times) for t in trials)
    print(
        f"ingested {len(trials)} trial(s), {n} samples at 100 Hz, {snaps} snap label(s) "
        f"-> {result['out']}"
    )
    if result["dropped_labels"]:
        print(f"  note: {result['dropped_labels']} snap label(s) fell outside every trial")
    for t in trials:
        ing = t.meta.extra["ingest"]
        gaps = {k: len(v) for k, v in ing["gaps_s"].items()}
        print(
            f"  trial {t.meta.trial_id}: {t.n_samples / SAMPLE_RATE_HZ:.2f} s, part {t.meta.part}, "
            f"snaps {t.meta.snap_times} ({t.meta.annotation_source}), "
            f"rates {ing['native_rate_hz']} Hz, gaps {gaps or 'none'}"
        )
