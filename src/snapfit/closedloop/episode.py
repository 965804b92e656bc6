"""Closed-loop episode log: what the viewer replays and the tables aggregate.

On disk an episode is a directory (written to a hidden temp dir, then renamed)::

    episode.json          format, body names, geoms per body, detections, snap times, meta
    timeseries.parquet    t, contact_force, stiffness, z_1, z_2, body poses, extra series

Body pose columns are ``pos/<body>/{x,y,z}`` and ``quat/<body>/{w,x,y,z}`` (wxyz, world
frame); extra series (detector probability, tracking errors, x_ref ...) are
``series/<name>``. Everything is readable with pandas/pyarrow without snapfit.
"""

from __future__ import annotations

import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from snapfit.dataset.atomic import read_json, replace_dir, to_json
from snapfit.errors import SnapfitError

EPISODE_FORMAT = "snapfit-episode/1"


@dataclass
class Episode:
    """One closed-loop run.

    ``geoms[b]`` lists the shapes of body ``body_names[b]`` as dicts with ``type``
    ("capsule" | "box" | "sphere" | "cylinder"), ``size`` (MuJoCo convention:
    capsule/cylinder [radius, half-length], box half-extents, sphere [radius]),
    ``pos`` and ``quat`` (wxyz) in the body frame, and ``rgba``.
    """

    t: np.ndarray  # [T] s
    body_names: list[str]
    body_pos: np.ndarray  # [T, B, 3] m, world
    body_quat: np.ndarray  # [T, B, 4] wxyz, world
    geoms: list[list[dict[str, Any]]]
    contact_force: np.ndarray  # [T] N, axial force between the parts
    stiffness: np.ndarray  # [T] N/m, insertion-axis K of the holding arm
    phases: np.ndarray  # [T, 2] z_1, z_2
    detections: list[float] = field(default_factory=list)  # s, detector events
    snap_times: list[float] = field(default_factory=list)  # s, true snap-through onsets
    meta: dict[str, Any] = field(default_factory=dict)
    series: dict[str, np.ndarray] = field(default_factory=dict)  # extra [T] channels

    def __post_init__(self) -> None:
        n = len(self.t)
        b = len(self.body_names)
        shapes = {
            "body_pos": (self.body_pos, (n, b, 3)),
            "body_quat": (self.body_quat, (n, b, 4)),
            "contact_force": (self.contact_force, (n,)),
            "stiffness": (self.stiffness, (n,)),
            "phases": (self.phases, (n, 2)),
        }
        for name, (arr, shape) in shapes.items():
            if np.shape(arr) != shape:
                raise ValueError(f"episode {name} has shape {np.shape(arr)}, expected {shape}")
        if len(self.geoms) != b:
            raise ValueError("episode needs one geom list per body")
        for k, v in self.series.items():
            if np.shape(v) != (n,):
                raise ValueError(f"episode series {k!r} has shape {np.shape(v)}, expected ({n},)")


def _table(ep: Episode) -> pa.Table:
    cols: dict[str, np.ndarray] = {"t": np.asarray(ep.t, np.float64)}
    cols["contact_force"] = np.asarray(ep.contact_force, np.float32)
    cols["stiffness"] = np.asarray(ep.stiffness, np.float32)
    cols["z_1"] = np.asarray(ep.phases[:, 0], np.float32)
    cols["z_2"] = np.asarray(ep.phases[:, 1], np.float32)
    for b, name in enumerate(ep.body_names):
        for k, ax in enumerate("xyz"):
            cols[f"pos/{name}/{ax}"] = np.asarray(ep.body_pos[:, b, k], np.float32)
        for k, ax in enumerate("wxyz"):
            cols[f"quat/{name}/{ax}"] = np.asarray(ep.body_quat[:, b, k], np.float32)
    for k in sorted(ep.series):
        cols[f"series/{k}"] = np.asarray(ep.series[k], np.float32)
    return pa.table(cols)


def _jsonable(x: Any) -> Any:
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, float) and not np.isfinite(x):
        return None  # JSON has no NaN/inf; absent value
    return x


def save_episode(ep: Episode, path: str | Path) -> Path:
    """Write ``ep`` as a directory at ``path`` atomically (temp dir + rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.partial")
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir()
    # No write statistics or created_by timestamps vary: same episode -> same bytes.
    pq.write_table(_table(ep), tmp / "timeseries.parquet", compression="zstd")
    doc = {
        "format": EPISODE_FORMAT,
        "n_samples": len(ep.t),
        "body_names": list(ep.body_names),
        "geoms": ep.geoms,
        "detections": [float(x) for x in ep.detections],
        "snap_times": [float(x) for x in ep.snap_times],
        "series": sorted(ep.series),
        "meta": ep.meta,
    }
    (tmp / "episode.json").write_text(to_json(_jsonable(doc)))
    replace_dir(tmp, path)
    return path


def load_episode(path: str | Path) -> Episode:
    """Read an episode directory written by :func:`save_episode`."""
    path = Path(path)
    doc = read_json(path / "episode.json", "closed-loop episode", EPISODE_FORMAT)
    try:
        tab = pq.read_table(path / "timeseries.parquet")
    except (OSError, pa.ArrowInvalid) as e:
        raise SnapfitError(f"unreadable timeseries.parquet ({e})", path) from None
    col = {n: tab.column(n).to_numpy() for n in tab.column_names}
    names = list(doc["body_names"])
    n = len(col["t"])
    pos = np.empty((n, len(names), 3), np.float32)
    quat = np.empty((n, len(names), 4), np.float32)
    for b, name in enumerate(names):
        for k, ax in enumerate("xyz"):
            pos[:, b, k] = col[f"pos/{name}/{ax}"]
        for k, ax in enumerate("wxyz"):
            quat[:, b, k] = col[f"quat/{name}/{ax}"]
    return Episode(
        t=col["t"],
        body_names=names,
        body_pos=pos,
        body_quat=quat,
        geoms=doc["geoms"],
        contact_force=col["contact_force"],
        stiffness=col["stiffness"],
        phases=np.stack([col["z_1"], col["z_2"]], axis=1),
        detections=list(doc["detections"]),
        snap_times=list(doc["snap_times"]),
        meta=doc["meta"],
        series={k: col[f"series/{k}"] for k in doc.get("series", [])},
    )
