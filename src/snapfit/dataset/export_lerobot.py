"""``snapfit export format=lerobot dataset=DIR out=DIR2``: a snapfit/1 dataset as a LeRobot
v3.0 dataset (written with pyarrow; LeRobot itself is not needed).

The layout and every name below follow LeRobot's own code (huggingface/lerobot,
``src/lerobot/datasets/utils.py``: ``INFO_PATH``, ``STATS_PATH``, ``DEFAULT_DATA_PATH``,
``DEFAULT_EPISODES_PATH``, ``DEFAULT_TASKS_PATH``, ``DatasetInfo``;
``src/lerobot/utils/constants.py``: ``DEFAULT_FEATURES``;
``src/lerobot/datasets/dataset_writer.py``: the episodes' ``data/*`` and
``dataset_*_index`` columns; ``src/lerobot/datasets/compute_stats.py``: the statistics)::

    meta/info.json                               codebase_version v3.0, fps, features ...
    meta/stats.json                              per feature: min max mean std count q01..q99
    meta/tasks.parquet                           task (index) -> task_index
    meta/episodes/chunk-000/file-000.parquet     one row per episode (trial)
    data/chunk-000/file-000.parquet              one row per frame (100 Hz sample)
    meta/snapfit.json                            what LeRobot has no field for (see below)

One episode per trial, one frame per sample. Each modality of the channel table is one
float32 vector feature ``observation.<modality>`` whose ``names`` are its channels; a
null (absent sensor) is NaN there. Snap onsets are a per-frame ``snap`` flag (true on
the frame nearest each onset) and, exactly, the episode column ``snapfit/snap_times``,
next to every other trial field (``snapfit/<field>``). The task of an episode is its
part ("insert the <part> until it snaps"). ``meta/snapfit.json`` keeps the channel table
(units, sensors, mountings, nullability) and the source dataset's fingerprint, so
``snapfit ingest lerobot=DIR`` gives back the same dataset (float32 samples bit for bit).
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import os
import shutil
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from snapfit.dataset.atomic import fsync_dir, to_json
from snapfit.dataset.reader import Dataset
from snapfit.dataset.schema import (
    SAMPLE_RATE_HZ,
    TRIAL_SCHEMA,
    Channel,
    TrialMeta,
    channel_table,
)
from snapfit.errors import SnapfitError

CODEBASE_VERSION = "v3.0"  # lerobot/datasets/dataset_metadata.py
INFO_PATH = "meta/info.json"
STATS_PATH = "meta/stats.json"
TASKS_PATH = "meta/tasks.parquet"
SIDECAR_PATH = "meta/snapfit.json"
CHUNK_FILE_PATTERN = "chunk-{chunk_index:03d}/file-{file_index:03d}"
DATA_PATH = "data/" + CHUNK_FILE_PATTERN + ".parquet"
EPISODES_PATH = "meta/episodes/" + CHUNK_FILE_PATTERN + ".parquet"
CHUNKS_SIZE = 1000  # DEFAULT_CHUNK_SIZE: files per chunk directory
DATA_FILE_MB = 100  # DEFAULT_DATA_FILE_SIZE_IN_MB: a data file is closed past this
VIDEO_FILE_MB = 200  # DEFAULT_VIDEO_FILE_SIZE_IN_MB (no videos here; the key is required)
QUANTILES = (0.01, 0.10, 0.50, 0.90, 0.99)  # compute_stats.DEFAULT_QUANTILES
#: lerobot/utils/constants.py DEFAULT_FEATURES, in its order
INDEX_FEATURES: dict[str, dict[str, Any]] = {
    "timestamp": {"dtype": "float32", "shape": [1], "names": None},
    "frame_index": {"dtype": "int64", "shape": [1], "names": None},
    "episode_index": {"dtype": "int64", "shape": [1], "names": None},
    "index": {"dtype": "int64", "shape": [1], "names": None},
    "task_index": {"dtype": "int64", "shape": [1], "names": None},
}
SNAP = "snap"
FINITE = "_finite"  # internal: non-null frames per value (not written)
SIDECAR_FORMAT = "snapfit-lerobot/1"
#: trial fields carried as episode columns ``snapfit/<field>`` (all of TrialMeta's)
TRIAL_FIELDS = tuple(f.name for f in dataclasses.fields(TrialMeta))


def modality_feature(modality: str) -> str:
    return f"observation.{modality}"


def task_text(part: str) -> str:
    return f"insert the {part} until it snaps"


def features_of(channels: list[Channel]) -> dict[str, dict[str, Any]]:
    """LeRobot features: one float32 vector per modality (channel-table order), the snap
    flag, then the index features."""
    groups: dict[str, list[str]] = {}
    for c in channels:
        groups.setdefault(c.modality, []).append(c.name)
    feats = {
        modality_feature(m): {"dtype": "float32", "shape": [len(names)], "names": names}
        for m, names in groups.items()
    }
    feats[SNAP] = {"dtype": "bool", "shape": [1], "names": None}
    return {**feats, **INDEX_FEATURES}


def arrow_type(ft: dict[str, Any]) -> pa.DataType:
    """The Arrow type ``datasets`` gives a LeRobot feature (feature_utils.
    get_hf_features_from_features: shape (1,) -> Value(dtype); (n,) -> a length-n list)."""
    value = pa.from_numpy_dtype(np.dtype(ft["dtype"]))
    return value if list(ft["shape"]) == [1] else pa.list_(value, int(ft["shape"][0]))


def data_schema(features: dict[str, dict[str, Any]]) -> pa.Schema:
    return pa.schema([pa.field(k, arrow_type(ft)) for k, ft in features.items()])


def feature_stats(x: np.ndarray) -> dict[str, np.ndarray]:
    """compute_stats.get_feature_stats over frames (axis 0) of one episode, NaN-aware
    (a null channel stays NaN). ``x`` is [n, d]."""
    x = np.asarray(x, np.float64)
    with _quiet():
        out = {
            "min": np.nanmin(x, 0),
            "max": np.nanmax(x, 0),
            "mean": np.nanmean(x, 0),
            "std": np.nanstd(x, 0),
            "count": np.array([len(x)]),
            FINITE: np.isfinite(x).sum(0),  # per value: the weight when aggregating
        }
        for q in QUANTILES:
            out[f"q{int(round(q * 100)):02d}"] = np.nanquantile(x, q, axis=0)
    return out


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """All-NaN columns (an absent joint) give NaN statistics, without a warning each."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        yield


def aggregate_stats(per_episode: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """compute_stats.aggregate_feature_stats: weighted mean, parallel variance, min/max
    over episodes; quantiles as its envelope (min of the episodes' lower ones, max of the
    upper ones: bounds, since exact global quantiles are not recoverable). The weight of
    a value is its count of non-null frames, so an episode whose joint is absent (NaN)
    does not make the joint's statistics NaN."""
    with _quiet():
        w = np.stack([s[FINITE] for s in per_episode]).astype(np.float64)  # [E, d]
        means = np.nan_to_num(np.stack([s["mean"] for s in per_episode]))
        var = np.nan_to_num(np.stack([s["std"] ** 2 for s in per_episode]))
        total = w.sum(0)
        mean = np.where(total > 0, (means * w).sum(0) / np.maximum(total, 1), np.nan)
        variance = ((var + (means - mean) ** 2) * w).sum(0) / np.maximum(total, 1)
        out = {
            "min": np.nanmin(np.stack([s["min"] for s in per_episode]), 0),
            "max": np.nanmax(np.stack([s["max"] for s in per_episode]), 0),
            "mean": mean,
            "std": np.where(total > 0, np.sqrt(variance), np.nan),
            "count": np.sum([s["count"] for s in per_episode], 0).astype(np.int64),
        }
        for q in QUANTILES:
            key = f"q{int(round(q * 100)):02d}"
            stack = np.stack([s[key] for s in per_episode])
            out[key] = np.nanmin(stack, 0) if q <= 0.5 else np.nanmax(stack, 0)
    return out


def public(stats: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The stats LeRobot defines (without the internal weights)."""
    return {k: v for k, v in stats.items() if k != FINITE}


def _jsonable(stats: dict[str, dict[str, np.ndarray]]) -> dict[str, dict[str, list]]:
    return {f: {k: np.asarray(v).tolist() for k, v in s.items()} for f, s in stats.items()}


class _DataFiles:
    """Frames into data/chunk-XXX/file-XXX.parquet, a new file once one passes
    ``DATA_FILE_MB`` (as LeRobot's writer does; episodes never straddle two files)."""

    def __init__(self, root: Path, schema: pa.Schema) -> None:
        self.root, self.schema = root, schema
        self.index = -1
        self.writer: pq.ParquetWriter | None = None
        self.bytes = 0

    @property
    def location(self) -> tuple[int, int]:
        return self.index // CHUNKS_SIZE, self.index

    def write(self, table: pa.Table) -> tuple[int, int]:
        if self.writer is None or self.bytes >= DATA_FILE_MB * 1e6:
            self.close()
            self.index += 1
            chunk, file = self.location
            path = self.root / DATA_PATH.format(chunk_index=chunk, file_index=file)
            path.parent.mkdir(parents=True, exist_ok=True)
            self.writer = pq.ParquetWriter(path, self.schema, compression="zstd")
            self.bytes = 0
        self.writer.write_table(table, row_group_size=table.num_rows)
        self.bytes += table.nbytes
        return self.location

    def close(self) -> None:
        if self.writer is not None:
            self.writer.close()
            self.writer = None


def _frames(
    x: np.ndarray,
    col: dict[str, int],
    features: dict[str, dict[str, Any]],
    snap: np.ndarray,
    episode: int,
    start: int,
    task: int,
) -> pa.Table:
    n = len(x)
    arrays = []
    for key, ft in features.items():
        if ft["names"] is not None and key != SNAP:
            idx = [col[c] for c in ft["names"]]
            values = np.ascontiguousarray(x[:, idx], np.float32)
            if len(idx) == 1:  # shape (1,) is a scalar column in LeRobot's mapping
                arrays.append(pa.array(values[:, 0]))
            else:
                arrays.append(pa.FixedSizeListArray.from_arrays(values.reshape(-1), len(idx)))
    arrays += [
        pa.array(snap),
        pa.array((np.arange(n) / SAMPLE_RATE_HZ).astype(np.float32)),
        pa.array(np.arange(n, dtype=np.int64)),
        pa.array(np.full(n, episode, np.int64)),
        pa.array(np.arange(start, start + n, dtype=np.int64)),
        pa.array(np.full(n, task, np.int64)),
    ]
    return pa.Table.from_arrays(arrays, schema=data_schema(features))


def snap_flags(snap_times: list[float], n: int) -> np.ndarray:
    """True on the frame nearest each onset (onsets past the last frame are dropped)."""
    flags = np.zeros(n, bool)
    rows = np.round(np.asarray(snap_times, np.float64) * SAMPLE_RATE_HZ).astype(np.int64)
    flags[rows[(rows >= 0) & (rows < n)]] = True
    return flags


def _vector_values(x: np.ndarray, col: dict[str, int], ft: dict[str, Any]) -> np.ndarray:
    return x[:, [col[c] for c in ft["names"]]]


def write_lerobot(ds: Dataset, trial_ids: list[int], root: Path) -> dict[str, Any]:
    """Write the LeRobot dataset of ``trial_ids`` into the (new, empty) directory ``root``."""
    features = features_of(ds.channels)
    schema = data_schema(features)
    table = ds.trials  # one pandas conversion for every trial's metadata
    metas = {tid: TrialMeta.from_row(table.loc[tid].to_dict()) for tid in trial_ids}
    parts = sorted({m.part for m in metas.values()})
    task_index = {p: i for i, p in enumerate(parts)}
    files = _DataFiles(root, schema)
    episodes: list[dict[str, Any]] = []
    ep_stats: list[dict[str, dict[str, np.ndarray]]] = []
    frame = 0
    try:
        for ep, tid in enumerate(trial_ids):
            meta = metas[tid]
            _, x, names = ds.read_arrays(tid)
            col = {name: k for k, name in enumerate(names)}
            n = len(x)
            snap = snap_flags(meta.snap_times, n)
            task = task_index[meta.part]
            chunk, file = files.write(_frames(x, col, features, snap, ep, frame, task))
            stats = {
                k: feature_stats(_vector_values(x, col, ft))
                for k, ft in features.items()
                if ft["names"] is not None and k != SNAP
            }
            index_values = {
                SNAP: snap,
                "timestamp": (np.arange(n) / SAMPLE_RATE_HZ).astype(np.float32),
                "frame_index": np.arange(n),
                "episode_index": np.full(n, ep),
                "index": np.arange(frame, frame + n),
                "task_index": np.full(n, task),
            }
            stats.update({k: feature_stats(v[:, None]) for k, v in index_values.items()})
            ep_stats.append(stats)
            row = {
                "episode_index": ep,
                "tasks": [task_text(meta.part)],
                "length": n,
                "data/chunk_index": chunk,
                "data/file_index": file,
                "dataset_from_index": frame,
                "dataset_to_index": frame + n,
                "meta/episodes/chunk_index": 0,
                "meta/episodes/file_index": 0,
            }
            trial_row = meta.row(n, "", 0)
            row.update({f"snapfit/{k}": trial_row[k] for k in TRIAL_FIELDS})
            for f, st in stats.items():
                row.update(
                    {f"stats/{f}/{k}": np.asarray(v).tolist() for k, v in public(st).items()}
                )
            episodes.append(row)
            frame += n
    finally:
        files.close()
    stats = {f: public(aggregate_stats([s[f] for s in ep_stats])) for f in features}
    _write_meta(root, ds, features, episodes, stats, parts, frame)
    return {"episodes": len(episodes), "frames": frame, "tasks": len(parts)}


def _episodes_table(episodes: list[dict[str, Any]]) -> pa.Table:
    trial_types = {f"snapfit/{f.name}": f.type for f in TRIAL_SCHEMA if f.name in TRIAL_FIELDS}
    fields = [
        pa.field("episode_index", pa.int64()),
        pa.field("tasks", pa.list_(pa.string())),
        pa.field("length", pa.int64()),
        *(
            pa.field(k, pa.int64())
            for k in (
                "data/chunk_index",
                "data/file_index",
                "dataset_from_index",
                "dataset_to_index",
                "meta/episodes/chunk_index",
                "meta/episodes/file_index",
            )
        ),
        *(pa.field(k, t) for k, t in trial_types.items()),
    ]
    stat_keys = [k for k in episodes[0] if k.startswith("stats/")]
    fields += [
        pa.field(k, pa.list_(pa.int64() if k.endswith("/count") else pa.float64()))
        for k in stat_keys
    ]
    return pa.Table.from_pylist(episodes, schema=pa.schema(fields))


def _write_meta(
    root: Path,
    ds: Dataset,
    features: dict[str, dict[str, Any]],
    episodes: list[dict[str, Any]],
    stats: dict[str, dict[str, np.ndarray]],
    parts: list[str],
    frames: int,
) -> None:
    path = root / EPISODES_PATH.format(chunk_index=0, file_index=0)
    path.parent.mkdir(parents=True, exist_ok=True)
    pq.write_table(_episodes_table(episodes), path, compression="zstd")
    # meta/tasks.parquet as lerobot's io_utils.write_tasks writes it: a pandas frame whose
    # index "task" holds the text (load_tasks reads it back with pd.read_parquet)
    tasks = pd.DataFrame(
        {"task_index": np.arange(len(parts), dtype=np.int64)},
        index=pd.Index([task_text(p) for p in parts], name="task"),
    )
    tasks.to_parquet(root / TASKS_PATH)
    robots = sorted({e["snapfit/robot"] for e in episodes})
    info = {
        "codebase_version": CODEBASE_VERSION,
        "robot_type": robots[0] if len(robots) == 1 else ",".join(robots),
        "total_episodes": len(episodes),
        "total_frames": frames,
        "total_tasks": len(parts),
        "chunks_size": CHUNKS_SIZE,
        "data_files_size_in_mb": DATA_FILE_MB,
        "video_files_size_in_mb": VIDEO_FILE_MB,
        "fps": int(round(SAMPLE_RATE_HZ)),
        "splits": {"train": f"0:{len(episodes)}"},
        "data_path": DATA_PATH,
        "video_path": None,
        "features": features,
    }
    (root / STATS_PATH).write_text(json.dumps(_jsonable(stats), indent=2))
    sidecar = {
        "format": SIDECAR_FORMAT,
        "channels": channel_table(ds.channels),
        "source": ds.fingerprint(),
    }
    (root / SIDECAR_PATH).write_text(to_json(sidecar))
    (root / INFO_PATH).write_text(json.dumps(info, indent=4))


def export_lerobot(ds: Dataset, trial_ids: list[int], out: Path) -> dict[str, Any]:
    """Write into a hidden sibling of ``out``, then rename it into place: an interrupted
    export leaves no half dataset at ``out``."""
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise SnapfitError("exists and is not an empty directory; choose a new out=", out)
    if not trial_ids:
        raise SnapfitError("no trials to export", ds.path)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.{os.getpid()}.partial")
    shutil.rmtree(tmp, ignore_errors=True)
    try:
        tmp.mkdir()
        result = write_lerobot(ds, trial_ids, tmp)
        fsync_dir(tmp)
        if out.exists():
            out.rmdir()  # empty (checked above)
        os.replace(tmp, out)
        fsync_dir(out.parent)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return result
