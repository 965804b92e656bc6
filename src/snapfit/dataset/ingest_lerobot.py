"""``snapfit ingest lerobot=DIR out=DIR2``: a LeRobot v3.0 dataset -> a snapfit/1 dataset.

The reverse of ``snapfit export format=lerobot`` (layout: ``dataset/export_lerobot.py``):
one trial per episode, one sample per frame. A directory that export wrote carries
``meta/snapfit.json`` (the channel table) and the episode columns ``snapfit/<field>``
(every trial field), and comes back as the same dataset. Any other LeRobot v3.0 dataset
on a 100 Hz grid is read too: each float vector feature ``observation.<modality>`` whose
modality snapfit knows becomes that modality's channels (named by the feature's
``names``), the ``snap`` flag's frames become the snap onsets, the task text the part.

This module is the ``snapfit ingest`` command's entry: ``lerobot=`` is read here and
every other input is handed to ``snapfit.dataset.ingest`` unchanged.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from omegaconf import DictConfig, OmegaConf

from snapfit.dataset.atomic import sha256_file
from snapfit.dataset.export_lerobot import (
    CODEBASE_VERSION,
    INFO_PATH,
    SIDECAR_FORMAT,
    SIDECAR_PATH,
    SNAP,
    TASKS_PATH,
    TRIAL_FIELDS,
)
from snapfit.dataset.guard import check_out_dir
from snapfit.dataset.schema import (
    MODALITIES,
    SAMPLE_RATE_HZ,
    Channel,
    Trial,
    TrialMeta,
    channels_from_table,
)
from snapfit.dataset.store import DatasetWriter, check_new_dataset_dir
from snapfit.errors import SnapfitError

OTHER_INPUTS = ("mcap", "csv", "parquet")
PREFIX = "observation."


def _read_json(path: Path, what: str) -> Any:
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise SnapfitError(f"not a LeRobot dataset (no {what})", path.parent.parent) from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise SnapfitError(f"is not valid JSON ({e.__class__.__name__})", path) from None


def _read_parquet(path: Path) -> pa.Table:
    try:
        return pq.read_table(path)
    except (OSError, pa.ArrowException) as e:
        raise SnapfitError(f"unreadable Parquet ({str(e).splitlines()[0]})", path) from None


def read_info(root: Path) -> dict[str, Any]:
    info = _read_json(root / INFO_PATH, INFO_PATH)
    if not isinstance(info, dict) or info.get("codebase_version") != CODEBASE_VERSION:
        got = info.get("codebase_version") if isinstance(info, dict) else None
        raise SnapfitError(
            f"codebase_version {got!r}: only LeRobot {CODEBASE_VERSION} datasets are read",
            root / INFO_PATH,
        )
    for key in ("fps", "features", "data_path"):
        if key not in info:
            raise SnapfitError(f"lacks the key {key!r}", root / INFO_PATH)
    if float(info["fps"]) != SAMPLE_RATE_HZ:
        raise SnapfitError(
            f"fps {info['fps']}: snapfit datasets are on a {SAMPLE_RATE_HZ:g} Hz grid "
            "(resampling LeRobot frames is not supported)",
            root / INFO_PATH,
        )
    return info


def channels_of_features(root: Path, info: dict[str, Any]) -> tuple[list[Channel], list[str]]:
    """The channel table (from meta/snapfit.json, or built from the features) and the
    vector features it was not built from (skipped: a modality snapfit does not know)."""
    sidecar = root / SIDECAR_PATH
    if sidecar.is_file():
        doc = _read_json(sidecar, SIDECAR_PATH)
        if not isinstance(doc, dict) or doc.get("format") != SIDECAR_FORMAT:
            raise SnapfitError(f"unknown format (expected {SIDECAR_FORMAT!r})", sidecar)
        try:
            return channels_from_table(doc["channels"]), []
        except (KeyError, TypeError, ValueError) as e:
            raise SnapfitError(f"bad channel table ({e})", sidecar) from None
    channels: list[Channel] = []
    skipped = []
    for key, ft in info["features"].items():
        if not key.startswith(PREFIX) or not _is_float_vector(ft):
            continue
        modality = key[len(PREFIX) :]
        if modality not in MODALITIES:
            skipped.append(key)
            continue
        # a LeRobot feature states no semantics; joint effort there is the driver's
        # torque reading, which includes gravity (the convention's ``measured``), as the
        # channel tables written before the conventions are read (schema.channels_from_table)
        sem = "measured" if modality == "joint_effort" else ""
        channels += [
            Channel(str(n), modality, "", "lerobot", "", nullable=True, semantics=sem)
            for n in ft["names"]
        ]
    if not channels:
        raise SnapfitError(
            f"no feature observation.<modality> of a modality snapfit knows "
            f"({', '.join(MODALITIES)})",
            root / INFO_PATH,
        )
    return channels, skipped


def _is_float_vector(ft: Any) -> bool:
    return (
        isinstance(ft, dict)
        and ft.get("dtype") in ("float32", "float64")
        and isinstance(ft.get("names"), list)
        and len(ft.get("shape", [])) == 1
    )


def _feature_columns(info: dict[str, Any], channels: list[Channel]) -> dict[str, list[str]]:
    """observation.<modality> -> the channel names it holds, in the feature's order."""
    wanted = {c.name for c in channels}
    out = {}
    for key, ft in info["features"].items():
        if key.startswith(PREFIX) and _is_float_vector(ft):
            names = [str(n) for n in ft["names"]]
            if set(names) & wanted:
                out[key] = names
    missing = wanted - {n for names in out.values() for n in names}
    if missing:
        raise SnapfitError(
            f"channels {sorted(missing)} of the channel table are in no feature", INFO_PATH
        )
    return out


def _episodes(root: Path) -> pa.Table:
    paths = sorted((root / "meta" / "episodes").glob("*/*.parquet"))
    if not paths:
        raise SnapfitError("not a LeRobot dataset (no meta/episodes/*/*.parquet)", root)
    tables = [_read_parquet(p) for p in paths]
    keep = [c for c in tables[0].column_names if not c.startswith("stats/")]
    try:
        table = pa.concat_tables([t.select(keep) for t in tables])
    except (KeyError, pa.ArrowException) as e:
        raise SnapfitError(f"episode files disagree ({e})", root / "meta" / "episodes") from None
    for col in ("episode_index", "length"):
        if col not in table.column_names:
            raise SnapfitError(f"episodes lack the column {col!r}", paths[0])
    return table.sort_by("episode_index")


def _tasks(root: Path) -> dict[int, str]:
    path = root / TASKS_PATH
    if not path.is_file():
        return {}
    t = _read_parquet(path)
    if "task_index" not in t.column_names or "task" not in t.column_names:
        raise SnapfitError("lacks the columns task, task_index", path)
    return dict(zip(t.column("task_index").to_pylist(), t.column("task").to_pylist(), strict=True))


def _part_of(task: str) -> str:
    """The part a task text names ("insert the <part> until it snaps"), else the text."""
    head, tail = "insert the ", " until it snaps"
    return task[len(head) : -len(tail)] if task.startswith(head) and task.endswith(tail) else task


def _frames_by_episode(root: Path, columns: list[str]) -> dict[int, dict[str, np.ndarray]]:
    """Every data file's frames, split by episode and ordered by frame_index (checked to
    run 0..n-1 with timestamps on the frame grid)."""
    out: dict[int, dict[str, np.ndarray]] = {}
    paths = sorted((root / "data").glob("*/*.parquet"))
    if not paths:
        raise SnapfitError("not a LeRobot dataset (no data/*/*.parquet)", root)
    need = ["episode_index", "frame_index", "timestamp", *columns]
    for path in paths:
        table = _read_parquet(path)
        absent = [c for c in need if c not in table.column_names]
        if absent:
            raise SnapfitError(f"lacks the column(s) {absent}", path)
        table = table.sort_by([("episode_index", "ascending"), ("frame_index", "ascending")])
        ep = table.column("episode_index").to_numpy()
        bounds = np.flatnonzero(np.diff(ep)) + 1
        for lo, hi in zip([0, *bounds], [*bounds, len(ep)], strict=True):
            part = table.slice(lo, hi - lo)
            e = int(ep[lo])
            if e in out:
                raise SnapfitError(f"episode {e} is split across data files", path)
            frames = part.column("frame_index").to_numpy()
            if not np.array_equal(frames, np.arange(len(frames))):
                raise SnapfitError(f"episode {e}: frame_index is not 0..{len(frames) - 1}", path)
            ts = part.column("timestamp").to_numpy().astype(np.float64)
            if not np.allclose(ts, frames / SAMPLE_RATE_HZ, atol=0.5 / SAMPLE_RATE_HZ, rtol=0):
                raise SnapfitError(f"episode {e}: timestamps are off the frame grid", path)
            out[e] = {c: _column_values(part.column(c), path, c) for c in columns}
    return out


def _column_values(col: pa.ChunkedArray, path: Path, name: str) -> np.ndarray:
    col = col.combine_chunks()
    if pa.types.is_fixed_size_list(col.type) or pa.types.is_list(col.type):
        if col.null_count:
            raise SnapfitError(f"column {name!r} holds null frames", path)
        flat = col.flatten().to_numpy(zero_copy_only=False)
        width = len(flat) // max(len(col), 1)
        return np.asarray(flat, np.float32).reshape(len(col), width)
    return col.to_numpy(zero_copy_only=False)


def read_trials(root: Path, cfg: DictConfig) -> tuple[list[Channel], list[Trial], list[str]]:
    info = read_info(root)
    channels, skipped = channels_of_features(root, info)
    feats = _feature_columns(info, channels)
    episodes = _episodes(root).to_pylist()
    tasks = _tasks(root)
    has_snap = SNAP in info["features"]
    frames = _frames_by_episode(root, [*feats, *([SNAP] if has_snap else []), "task_index"])
    first_id = int(cfg.first_trial_id) if cfg.get("first_trial_id") is not None else 0
    trials = []
    for ep in episodes:
        e = int(ep["episode_index"])
        if e not in frames:
            raise SnapfitError(f"episode {e} has no frames", root / "data")
        fr = frames[e]
        n = int(ep["length"])
        if len(fr["task_index"]) != n:
            raise SnapfitError(f"episode {e}: length {n} but {len(fr['task_index'])} frames", root)
        data: dict[str, np.ndarray] = {}
        for key, names in feats.items():
            values = fr[key].reshape(n, -1)  # a one-channel feature is a scalar column
            if values.shape[1] != len(names):
                raise SnapfitError(
                    f"feature {key!r} has {values.shape[1]} values a frame, {len(names)} names",
                    root / INFO_PATH,
                )
            for k, name in enumerate(names):
                data[name] = np.ascontiguousarray(values[:, k], np.float32)
        meta = _trial_meta(ep, fr, tasks, info, cfg, first_id + e, has_snap)
        trials.append(Trial(meta, {c.name: data[c.name] for c in channels}))
    return channels, trials, skipped


def _trial_meta(
    ep: dict[str, Any],
    fr: dict[str, np.ndarray],
    tasks: dict[int, str],
    info: dict[str, Any],
    cfg: DictConfig,
    trial_id: int,
    has_snap: bool,
) -> TrialMeta:
    if all(f"snapfit/{k}" in ep for k in TRIAL_FIELDS):  # written by snapfit export
        return TrialMeta.from_row({k: ep[f"snapfit/{k}"] for k in TRIAL_FIELDS})
    snaps = np.flatnonzero(fr[SNAP]) / SAMPLE_RATE_HZ if has_snap else np.empty(0)
    task = tasks.get(int(fr["task_index"][0]), (ep.get("tasks") or ["unknown"])[0])
    meta_cfg = cfg.get("meta") or {}
    return TrialMeta(
        trial_id=trial_id,
        robot=meta_cfg.get("robot") or info.get("robot_type") or "unknown",
        part=meta_cfg.get("part") or _part_of(str(task)),
        role=meta_cfg.get("role") or "insert",
        outcome="success" if len(snaps) else meta_cfg.get("outcome_without_snap", "no_engagement"),
        snap_times=[float(s) for s in snaps],
        annotation_source="ingest",
        extra={"lerobot": {"episode_index": int(ep["episode_index"]), "task": str(task)}},
    )


def ingest_lerobot(cfg: DictConfig) -> dict[str, Any]:
    root = Path(str(cfg.lerobot))
    if not root.is_dir():
        raise SnapfitError("no such LeRobot dataset directory", root)
    out = Path(str(cfg.out))
    check_out_dir(out)
    check_new_dataset_dir(out)
    try:
        channels, trials, skipped = read_trials(root, cfg)
    except ValueError as e:  # a trial field outside the format's vocabulary (outcome ...)
        raise SnapfitError(f"cannot be read as snapfit/1 trials ({e})", root) from None
    if not trials:
        raise SnapfitError("no episodes in the input", root)
    provenance = {
        "command": "ingest",
        "inputs": [{"lerobot": str(root), "info_sha256": sha256_file(root / INFO_PATH)}],
        "config": OmegaConf.to_container(cfg, resolve=True),
    }
    with DatasetWriter(out, channels, provenance=provenance) as w:
        for tr in trials:
            w.add(tr)
    return {"trials": trials, "out": out, "skipped": skipped}


def main(cfg: DictConfig) -> Any:
    """``snapfit ingest``: lerobot= here, every other input by ``snapfit.dataset.ingest``."""
    if not cfg.get("lerobot"):
        from snapfit.dataset.ingest import main as ingest_main

        return ingest_main(cfg)
    others = [k for k in OTHER_INPUTS if cfg.get(k)]
    if others:
        raise SnapfitError(f"give exactly one input: lerobot= and {others[0]}= were both given")
    r = ingest_lerobot(cfg)
    trials = r["trials"]
    snaps = sum(len(t.meta.snap_times) for t in trials)
    n = sum(t.n_samples for t in trials)
    print(
        f"ingested {len(trials)} LeRobot episode(s), {n} samples at {SAMPLE_RATE_HZ:g} Hz, "
        f"{snaps} snap label(s) -> {r['out']}"
    )
    if r["skipped"]:
        print(f"  note: skipped features of modalities snapfit does not know: {r['skipped']}")
