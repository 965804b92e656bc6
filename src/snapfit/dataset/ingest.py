"""``snapfit ingest bag=PATH|DIR|csv=FILE|parquet=FILE out=DIR``: recordings -> a snapfit/1 dataset.

``bag=`` takes ROS 1 ``.bag``, rosbag2 (``.db3``/``.mcap`` or a bag directory) and MCAP
files, one or a folder of them (``mcap=`` is the same option under its old name).
Ingest plans before it works: every recording's topics are checked against the
mapping first, and every problem of every file is reported in one message with a
suggested mapping (``plan.py``). Then every input is read completely into trials
in memory, so any problem (truncated file, unknown schema, bad label file or
manifest) is raised before the dataset writer exists: a failed ingest writes
nothing, and ``dry_run=true`` prints the plan and stops there. The writer then
commits atomically (see ``dataset/store.py``).

Per-file facts (part, outcome, speed, split, free columns) come from a manifest
(``manifest.py``); snap labels from the mapping's label topic or a labels file keyed
by trial or by file, whose onsets count from a stated time base (``label_time``):
``recording`` (s since the recording's first message), ``absolute`` (ROS time, s)
or ``trial`` (s since the cropped trial start, which moves if a stream starts late).
"""

from __future__ import annotations

import glob
import json
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from omegaconf import DictConfig, ListConfig, OmegaConf

from snapfit.dataset.atomic import sha256_file
from snapfit.dataset.bags import Recording, inventory, read_recording, recording_paths
from snapfit.dataset.guard import check_out_dir
from snapfit.dataset.labels import LabelSet, read_label_file
from snapfit.dataset.manifest import ManifestRow, match, read_manifest
from snapfit.dataset.mapping import Mapping, mapping_from_cfg
from snapfit.dataset.plan import check, describe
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
from snapfit.dataset.trial_windows import Window, attach_exported_meta, split_windows
from snapfit.errors import SnapfitError

# -- building trials -----------------------------------------------------------------


LABEL_TIMES = ("recording", "absolute", "trial")


def _typed_meta(raw: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in raw.items():
        if k in ("speed_mm_s", "misalignment_mm"):
            out[k] = None if v is None or v != v else float(v)  # unknown stays null
        elif k in ("seed", "trial_id"):
            out[k] = int(v)
        elif k != "extra":
            out[k] = str(v)
    return out


def _file_labels(
    labels: LabelSet, rec: Recording, window: Window, t_end: float, label_time: str
) -> tuple[list[float], set[float]]:
    """This window's onsets (trial time) from a file-keyed label set, and the recording-time
    onsets used (so onsets outside every trial can be reported)."""
    key = _label_key(labels, rec)
    on = labels.onsets(key)
    if label_time == "absolute":
        rec_t = [x - rec.origin_ns / 1e9 for x in on]
    elif label_time == "recording":
        rec_t = list(on)
    else:
        raise SnapfitError(
            "label_time=trial needs labels keyed by trial id; a file-keyed labels file "
            "counts from the recording start (label_time=recording) or in ROS time (absolute)",
            labels.path,
        )
    eps = 1e-9
    inside = [
        (o, r)
        for o, r in zip(on, rec_t, strict=True)
        if window.start - eps <= r <= window.start + t_end + eps
    ]
    return [round(r - window.start, 6) for _, r in inside], {o for o, _ in inside}


def _label_key(labels: LabelSet, rec: Recording) -> str | None:
    p = Path(rec.source)
    for key in (p.name, p.stem):
        if labels.has(key):
            return key
    return None


def build_trial(
    rec: Recording,
    window: Window,
    trial_id: int,
    channels: list[Channel],
    defaults: dict[str, Any],
    rcfg: ResampleConfig,
    labels: LabelSet | None,
    label_time: str = "recording",
    used: set[float] | None = None,
) -> Trial:
    grid = grid_for(window.start, window.stop)
    if len(grid) < 2:
        raise SnapfitError(f"trial {trial_id}: shorter than two 100 Hz samples", rec.source)
    pad = 0.5  # s of context either side, so the anti-alias filter has no edge effect
    data: dict[str, np.ndarray] = {}
    gaps: dict[str, list[list[float]]] = {}
    rates: dict[str, float] = {}
    starts: dict[str, float] = {}
    for s in rec.streams.values():
        sel = (s.t >= window.start - pad) & (s.t <= window.stop + pad)
        values, rate = resample_stream(s.t[sel], s.x[sel], grid, rcfg)
        rates[s.name] = round(rate, 3)
        if len(s.t):
            starts[s.name] = round(float(s.t.min()), 6)
        runs = null_runs(values, grid - window.start)
        if runs:
            gaps[s.name] = runs
        for k, name in enumerate(s.channels):
            data[name] = values[:, k].astype(np.float32)
    names = {c.name for c in channels}
    data = {k: v for k, v in data.items() if k in names}
    n = len(grid)
    for c in channels:  # an optional stream the recording lacks: null, not invented
        data.setdefault(c.name, np.full(n, np.nan, np.float32))
    nulls = {k: int(np.isnan(v).sum()) for k, v in data.items() if np.isnan(v).any()}

    meta = {**defaults, **_typed_meta(window.meta)}
    split = str(window.meta.get("split", "") or "")
    tid = int(meta.pop("trial_id", trial_id))
    t_end = (len(grid) - 1) / SAMPLE_RATE_HZ
    label_outcome = None
    if labels is not None and labels.key == "file" and _label_key(labels, rec) is not None:
        key = _label_key(labels, rec)
        snaps, hit = _file_labels(labels, rec, window, t_end, label_time)
        if used is not None:
            used |= hit
        source, label_outcome = labels.source(key), labels.outcomes.get(key)
    elif labels is not None and labels.key == "trial" and labels.has(tid):
        snaps, source = labels.onsets(tid), labels.source(tid)
        label_outcome = labels.outcomes.get(tid)
        if label_time != "trial":  # onsets in the recording's time base: shift into the trial
            base = window.start + (rec.origin_ns / 1e9 if label_time == "absolute" else 0.0)
            snaps = [round(x - base, 6) for x in snaps]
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
    if label_outcome is not None:  # the annotator saw the trial: their outcome wins
        meta["outcome"] = label_outcome
    if meta.get("outcome") is None:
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
    if window.meta.get("manifest"):
        extra["manifest"] = window.meta["manifest"]
    extra["ingest"] = {
        "source": Path(rec.source).name,
        "start_s": round(window.start, 6),  # since the recording origin
        "start_ns": int(rec.origin_ns + round(window.start * 1e9)),  # absolute (ROS) time
        "stream_start_s": starts,  # each stream's first sample in the recording, since its origin
        "native_rate_hz": rates,
        "gaps_s": gaps,
        "null_samples": nulls,
        "label_time": label_time if labels is not None else "topic",
    }
    tm = TrialMeta(
        trial_id=tid,
        snap_times=sorted(snaps),
        annotation_source=source,
        split=split,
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
    label_time: str = "recording",
) -> list[Trial]:
    out = []
    used: set[float] = set()
    for w in windows:
        out.append(build_trial(rec, w, next_id, channels, defaults, rcfg, labels, label_time, used))
        next_id = max(next_id, out[-1].meta.trial_id) + 1
    if labels is not None and labels.key == "file" and (key := _label_key(labels, rec)):
        left = sorted(set(labels.onsets(key)) - used)
        if left:
            spans = [(round(w.start, 3), round(w.stop, 3)) for w in windows]
            raise SnapfitError(
                f"{key}: label onset(s) {left} s ({label_time} time) lie outside every trial "
                f"of the recording (trials span {spans} s since its start; a stream that "
                "starts late crops the trial)",
                labels.path,
            )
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


def _manifest_meta(row: ManifestRow | None) -> dict[str, Any]:
    if row is None:
        return {}
    meta: dict[str, Any] = dict(row.meta)
    if row.split:
        meta["split"] = row.split
    if row.extra:
        meta["manifest"] = {
            k: (v if isinstance(v, int | float) else str(v)) for k, v in row.extra.items()
        }
    return meta


def _read_bags(
    cfg: DictConfig,
    offsets: dict[str, float],
    rcfg: ResampleConfig,
    labels: LabelSet | None,
    next_id: int,
    label_time: str,
):
    mapping = mapping_from_cfg(cfg).with_offsets(offsets)
    channels = mapping.channels()
    defaults = _defaults(cfg, mapping)
    paths = recording_paths(cfg.bag if cfg.get("bag") else cfg.mcap)
    rows = (
        match(read_manifest(Path(cfg.manifest)), paths, Path(cfg.manifest)) if cfg.manifest else {}
    )
    inventories = [inventory(p) for p in paths]
    # every problem of every file, in one message
    plan = check(mapping, inventories, labels_given=labels is not None)
    trials: list[Trial] = []
    sources: list[dict[str, Any]] = []
    by_file: dict[Path, list[Trial]] = {}
    dropped = 0
    for path, inv in zip(paths, inventories, strict=True):
        rec = read_recording(path, mapping, inv)
        windows = split_windows(rec, cfg.split, path)
        attach_exported_meta(rec, windows)
        file_meta = _manifest_meta(rows.get(path))
        for w in windows:
            w.meta = {**file_meta, **w.meta}
        new = recording_trials(rec, windows, channels, defaults, rcfg, labels, next_id, label_time)
        on = rec.label_onsets
        inside = sum(int(((on >= w.start) & (on <= w.stop)).sum()) for w in windows)
        dropped += len(on) - inside  # presses between trials: reported, not invented
        trials += new
        by_file[path] = new
        next_id = max([next_id, *(t.meta.trial_id + 1 for t in new)])
        files = [path] if path.is_file() else sorted(q for q in path.iterdir() if q.is_file())
        for f in files:
            sources.append({"file": str(f), "sha256": sha256_file(f), "trials": len(new)})
    return trials, channels, sources, mapping.name, plan, by_file, dropped


def ingest(cfg: DictConfig) -> dict[str, Any]:
    """Run an ingest described by the ``ingest`` config; return the new info.json."""
    inputs = [k for k in ("bag", "mcap", "csv", "parquet") if cfg.get(k)]
    if len(inputs) != 1:
        raise SnapfitError(
            "give exactly one input: bag=FILE|DIR (ROS 1 .bag, rosbag2 .db3/.mcap, MCAP), "
            "csv=FILE or parquet=FILE"
        )
    kind = inputs[0]
    label_time = str(cfg.label_time)
    if label_time not in LABEL_TIMES:
        raise SnapfitError(f"label_time must be one of {LABEL_TIMES}, got {label_time!r}")
    out = Path(cfg.out)
    check_out_dir(out)
    check_new_dataset_dir(out)  # appending to a dataset is fine; to a user's folder is not
    rcfg = ResampleConfig(**OmegaConf.to_container(cfg.resample, resolve=True))
    labels = read_label_file(Path(cfg.labels)) if cfg.labels else None
    next_id = _next_trial_id(out, cfg)
    offsets = OmegaConf.to_container(cfg.clock_offsets, resolve=True) if cfg.clock_offsets else {}
    plan, by_file, dropped = None, {}, 0
    if kind in ("bag", "mcap"):
        trials, channels, sources, mapping_name, plan, by_file, dropped = _read_bags(
            cfg, offsets, rcfg, labels, next_id, label_time
        )
    else:
        from snapfit.dataset.ingest_table import read_tables

        if cfg.manifest:
            raise SnapfitError(
                "manifest= describes recordings (bag=); tables carry their metadata in columns"
            )
        trials = []
        paths = _paths(cfg[kind], kind)
        recs, channels = read_tables(paths, kind, cfg.table, offsets)
        defaults = _defaults(cfg, None)
        for key, rec, meta in recs:
            t = rec.streams["table"].t
            w = Window(float(t.min()), float(t.max()), dict(meta))
            if key is not None:
                w.meta["trial_id"] = key
            trials += recording_trials(
                rec, [w], channels, defaults, rcfg, labels, next_id, label_time
            )
            next_id = max(next_id, trials[-1].meta.trial_id + 1)
        sources = [{"file": str(p), "sha256": sha256_file(p)} for p in paths]
        mapping_name = None
    if not trials:
        raise SnapfitError("no trials found in the input")
    if labels is not None:
        if labels.key == "trial":
            unknown = sorted(set(labels.trials) - {t.meta.trial_id for t in trials})
        else:
            names = {t.meta.extra["ingest"]["source"] for t in trials}
            names |= {Path(n).stem for n in names}
            unknown = sorted(set(labels.trials) - names)
        if unknown:
            raise SnapfitError(
                f"labels for {labels.key}(s) {unknown} that the input does not hold", labels.path
            )
    result = {
        "trials": trials,
        "out": out,
        "dropped_labels": dropped,
        "dry_run": False,
        "notes": plan.notes if plan is not None else [],
    }
    if cfg.dry_run:
        result["dry_run"] = True
        result["plan"] = describe(plan, by_file) if plan is not None else []
        return result
    provenance = {
        "command": "ingest",
        "inputs": sources,
        "mapping": mapping_name,
        "config": OmegaConf.to_container(cfg, resolve=True),
    }
    with DatasetWriter(out, channels, provenance=provenance, split_seed=int(cfg.split_seed)) as w:
        for tr in trials:
            w.add(tr)
    result["split_notes"] = w.split_notes
    return result


def _defaults(cfg: DictConfig, mapping: Mapping | None) -> dict[str, Any]:
    d: dict[str, Any] = {
        "robot": cfg.meta.robot or (mapping.robot if mapping else "unknown"),
        "part": cfg.meta.part or (mapping.part if mapping else "unknown"),
        "role": cfg.meta.role,
        "outcome_without_snap": cfg.meta.outcome_without_snap,
        # a recording does not know how fast or how misaligned the insertion was: null
        "speed_mm_s": cfg.meta.speed_mm_s,
        "misalignment_mm": cfg.meta.misalignment_mm,
    }
    return d


def main(cfg: DictConfig) -> None:
    result = ingest(cfg)
    trials: list[Trial] = result["trials"]
    for note in result["notes"]:
        print(f"  note: {note}")
    if result["dry_run"]:
        print(f"dry run: {len(trials)} trial(s) planned, nothing written (out={result['out']})")
        for line in result["plan"]:
            print(f"  {line}")
        if not result["plan"]:
            for t in trials:
                print(f"  trial {t.meta.trial_id}: {t.n_samples / SAMPLE_RATE_HZ:.2f} s")
        return
    n = sum(t.n_samples for t in trials)
    snaps = sum(len(t.meta.snap_times) for t in trials)
    print(
        f"ingested {len(trials)} trial(s), {n} samples at 100 Hz, {snaps} snap label(s) "
        f"-> {result['out']}"
    )
    if result["dropped_labels"]:
        print(f"  note: {result['dropped_labels']} snap label(s) fell outside every trial")
    for line in result.get("split_notes", []):
        print(f"  note: {line}")
    for t in trials:
        ing = t.meta.extra["ingest"]
        gaps = {k: len(v) for k, v in ing["gaps_s"].items()}
        print(
            f"  trial {t.meta.trial_id}: {t.n_samples / SAMPLE_RATE_HZ:.2f} s, part {t.meta.part}, "
            f"outcome {t.meta.outcome}, snaps {t.meta.snap_times} ({t.meta.annotation_source}), "
            f"rates {ing['native_rate_hz']} Hz, gaps {gaps or 'none'}"
        )
