"""``snapfit export format=lerobot`` and ``snapfit ingest lerobot=``: the round trip, and the
export's layout checked field by field against LeRobot v3.0 as LeRobot's code defines it.

The expected names below are copied from huggingface/lerobot (main, 2026), not from
snapfit, so that the layout test is an independent check:

* ``src/lerobot/datasets/utils.py``: ``INFO_PATH = "meta/info.json"``,
  ``STATS_PATH = "meta/stats.json"``, ``DEFAULT_TASKS_PATH = "meta/tasks.parquet"``,
  ``CHUNK_FILE_PATTERN = "chunk-{chunk_index:03d}/file-{file_index:03d}"``,
  ``DEFAULT_DATA_PATH = "data/" + CHUNK_FILE_PATTERN + ".parquet"``,
  ``DEFAULT_EPISODES_PATH = "meta/episodes/" + CHUNK_FILE_PATTERN + ".parquet"``, and the
  ``DatasetInfo`` dataclass (the keys of info.json; ``to_dict`` drops ``tools`` when unset);
* ``src/lerobot/datasets/dataset_metadata.py``: ``CODEBASE_VERSION = "v3.0"``; the
  episode row (``episode_index``, ``tasks``, ``length``, ``meta/episodes/chunk_index``,
  ``meta/episodes/file_index``, ``stats/<feature>/<stat>``);
* ``src/lerobot/datasets/dataset_writer.py``: ``data/chunk_index``, ``data/file_index``,
  ``dataset_from_index``, ``dataset_to_index``;
* ``src/lerobot/utils/constants.py``: ``DEFAULT_FEATURES``;
* ``src/lerobot/datasets/feature_utils.py``: ``get_hf_features_from_features`` (how a
  feature becomes a ``datasets`` type; ``dataset_reader.py`` loads the data files with
  ``Dataset.from_parquet(paths, features=...)`` of it, as done here);
* ``src/lerobot/datasets/compute_stats.py``: the stat keys (min max mean std count and
  the quantiles ``DEFAULT_QUANTILES = [0.01, 0.10, 0.50, 0.90, 0.99]`` as q01..q99);
* ``src/lerobot/datasets/io_utils.py``: ``load_tasks`` (``pd.read_parquet``, index
  ``task``).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from snapfit.dataset import open_dataset, write_dataset
from trialgen import channels, fixture_trials

CODEBASE_VERSION = "v3.0"
CHUNK_FILE_PATTERN = "chunk-{chunk_index:03d}/file-{file_index:03d}"
DEFAULT_DATA_PATH = "data/" + CHUNK_FILE_PATTERN + ".parquet"
DEFAULT_EPISODES_PATH = "meta/episodes/" + CHUNK_FILE_PATTERN + ".parquet"
DATASET_INFO_KEYS = {
    "codebase_version",
    "fps",
    "features",
    "total_episodes",
    "total_frames",
    "total_tasks",
    "chunks_size",
    "data_files_size_in_mb",
    "video_files_size_in_mb",
    "data_path",
    "video_path",
    "robot_type",
    "splits",
}
DEFAULT_FEATURES = {
    "timestamp": {"dtype": "float32", "shape": [1], "names": None},
    "frame_index": {"dtype": "int64", "shape": [1], "names": None},
    "episode_index": {"dtype": "int64", "shape": [1], "names": None},
    "index": {"dtype": "int64", "shape": [1], "names": None},
    "task_index": {"dtype": "int64", "shape": [1], "names": None},
}
EPISODE_COLUMNS = {
    "episode_index",
    "tasks",
    "length",
    "data/chunk_index",
    "data/file_index",
    "dataset_from_index",
    "dataset_to_index",
    "meta/episodes/chunk_index",
    "meta/episodes/file_index",
}
STAT_KEYS = {"min", "max", "mean", "std", "count", "q01", "q10", "q50", "q90", "q99"}


def snapfit(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "snapfit.cli", *args], capture_output=True, text=True
    )


@pytest.fixture(scope="module")
def exported(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """A synthetic dataset with a 6-DoF robot's null joint, and its LeRobot export."""
    root = tmp_path_factory.mktemp("lerobot")
    trials = fixture_trials(6) + fixture_trials(3, start=6, robot="ur5")
    write_dataset(root / "ds", trials, channels(), trials_per_file=4)
    r = snapfit("export", "format=lerobot", f"dataset={root / 'ds'}", f"out={root / 'lr'}")
    assert r.returncode == 0, r.stderr
    assert "exported 9 trial(s) as LeRobot v3.0 episodes" in r.stdout
    return root / "ds", root / "lr"


def test_export_then_ingest_round_trips(exported: tuple[Path, Path], tmp_path: Path) -> None:
    src, lr = exported
    r = snapfit("ingest", f"lerobot={lr}", f"out={tmp_path / 'back'}")
    assert r.returncode == 0, r.stderr
    assert "ingested 9 LeRobot episode(s)" in r.stdout
    a, b = open_dataset(src), open_dataset(tmp_path / "back")
    assert a.channels == b.channels  # names, modality, unit, sensor, mounting, nullable
    assert list(a.trials["trial_id"]) == list(b.trials["trial_id"])
    for tid in a.trials["trial_id"]:
        assert a.meta(tid) == b.meta(tid)  # every trial field, split and extra included
        ta, xa, na = a.read_arrays(tid)
        tb, xb, nb = b.read_arrays(tid)
        assert na == nb and xa.dtype == xb.dtype == np.float32
        np.testing.assert_array_equal(xa, xb)  # float32 bit for bit, nulls as NaN
        np.testing.assert_array_equal(ta, tb)
    ur5 = a.trials.index[a.trials["robot"] == "ur5"][0]
    assert np.isnan(b.read_arrays(ur5)[1][:, b.channel_names.index("joint_vel_6")]).all()


def test_layout_matches_lerobot_v3_field_by_field(exported: tuple[Path, Path]) -> None:
    import datasets

    src, lr = exported
    ds = open_dataset(src)
    info = json.loads((lr / "meta/info.json").read_text())
    assert set(info) == DATASET_INFO_KEYS
    assert info["codebase_version"] == CODEBASE_VERSION
    assert info["data_path"] == DEFAULT_DATA_PATH
    assert info["video_path"] is None  # no videos
    assert info["fps"] == 100 and isinstance(info["fps"], int)
    assert info["total_episodes"] == len(ds) == 9
    assert info["total_frames"] == int(ds.trials["n_samples"].sum())
    assert info["splits"] == {"train": "0:9"}
    assert info["chunks_size"] == 1000
    feats = info["features"]
    for k, ft in DEFAULT_FEATURES.items():
        assert feats[k] == ft, k
    assert feats["snap"] == {"dtype": "bool", "shape": [1], "names": None}
    vel = feats["observation.joint_velocity"]
    assert vel["dtype"] == "float32" and vel["shape"] == [7]
    assert vel["names"] == [f"joint_vel_{j}" for j in range(7)]
    vectors = [k for k in feats if k.startswith("observation.")]
    # every channel is in exactly one modality feature, names as long as the shape
    assert sorted(n for k in vectors for n in feats[k]["names"]) == sorted(ds.channel_names)
    for k in vectors:
        assert feats[k]["shape"] == [len(feats[k]["names"])]

    # feature_utils.get_hf_features_from_features, applied to our features
    def hf(ft):
        if ft["shape"] == [1]:
            return datasets.Value(ft["dtype"])
        return datasets.List(datasets.Value(ft["dtype"]), length=ft["shape"][0])

    features = datasets.Features({k: hf(ft) for k, ft in feats.items()})
    episodes = pd.read_parquet(lr / DEFAULT_EPISODES_PATH.format(chunk_index=0, file_index=0))
    assert set(episodes.columns) >= EPISODE_COLUMNS
    for f in feats:
        assert {c.split("/")[-1] for c in episodes.columns if c.startswith(f"stats/{f}/")} == (
            STAT_KEYS
        ), f
    paths = sorted(
        {
            str(lr / info["data_path"].format(chunk_index=c, file_index=f))
            for c, f in zip(episodes["data/chunk_index"], episodes["data/file_index"], strict=True)
        }
    )
    assert paths == sorted(str(p) for p in (lr / "data").glob("*/*.parquet"))
    frames = datasets.Dataset.from_parquet(paths, features=features)  # as LeRobot reads them
    assert frames.features == features and len(frames) == info["total_frames"]
    idx = np.asarray(frames["index"])
    np.testing.assert_array_equal(idx, np.arange(info["total_frames"]))
    ep = np.asarray(frames["episode_index"])
    fi = np.asarray(frames["frame_index"])
    ts = np.asarray(frames["timestamp"])
    np.testing.assert_allclose(ts, fi / info["fps"], atol=1e-5)
    snap = np.asarray(frames["snap"])
    tasks = pd.read_parquet(lr / "meta/tasks.parquet")  # io_utils.load_tasks
    assert tasks.index.name == "task" and list(tasks.columns) == ["task_index"]
    assert info["total_tasks"] == len(tasks) == 3
    task_text = dict(zip(tasks["task_index"], tasks.index, strict=True))
    for row in episodes.itertuples(index=False):
        r = row._asdict()
        lo, hi = r["dataset_from_index"], r["dataset_to_index"]
        assert hi - lo == r["length"]
        assert (ep[lo:hi] == r["episode_index"]).all()
        np.testing.assert_array_equal(fi[lo:hi], np.arange(r["length"]))
        tid = int(episodes.loc[r["episode_index"], "snapfit/trial_id"])
        meta = ds.meta(tid)
        onsets = np.round(np.asarray(meta.snap_times) * info["fps"]).astype(int)
        np.testing.assert_array_equal(np.flatnonzero(snap[lo:hi]), np.sort(onsets))
        ti = np.asarray(frames["task_index"][lo:hi])
        assert set(ti) == {ti[0]} and list(r["tasks"]) == [task_text[ti[0]]]
        assert meta.part in r["tasks"][0]
    stats = json.loads((lr / "meta/stats.json").read_text())
    assert set(stats) == set(feats)
    for k, s in stats.items():
        assert set(s) == STAT_KEYS, k
        assert len(s["count"]) == 1 and s["count"][0] == info["total_frames"]
        assert len(s["mean"]) == feats[k]["shape"][0]
    x = np.stack(frames["observation.joint_velocity"])
    np.testing.assert_allclose(stats["observation.joint_velocity"]["mean"], np.nanmean(x, 0))


def test_ingest_refuses_what_is_not_lerobot_v3(exported: tuple[Path, Path], tmp_path: Path) -> None:
    _, lr = exported
    bad = tmp_path / "v21"
    (bad / "meta").mkdir(parents=True)
    info = json.loads((lr / "meta/info.json").read_text())
    (bad / "meta/info.json").write_text(json.dumps({**info, "codebase_version": "v2.1"}))
    r = snapfit("ingest", f"lerobot={bad}", f"out={tmp_path / 'o'}")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.strip().splitlines() == [
        f"snapfit: {bad / 'meta/info.json'}: codebase_version 'v2.1': only LeRobot v3.0 "
        "datasets are read"
    ]
    (bad / "meta/info.json").write_text("{not json")
    r = snapfit("ingest", f"lerobot={bad}", f"out={tmp_path / 'o'}")
    assert r.returncode == 2 and "is not valid JSON" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()


def test_export_refuses_a_non_empty_out(exported: tuple[Path, Path], tmp_path: Path) -> None:
    src, _ = exported
    (tmp_path / "keep.txt").write_text("mine")
    r = snapfit("export", "format=lerobot", f"dataset={src}", f"out={tmp_path}")
    assert r.returncode == 2 and "not an empty directory" in r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.txt"]


def test_a_foreign_lerobot_dataset_is_read_from_its_features(
    exported: tuple[Path, Path], tmp_path: Path
) -> None:
    """Without meta/snapfit.json and the snapfit/* episode columns (a LeRobot dataset
    snapfit did not write): channels from the features, onsets from the snap flag."""
    import shutil

    src, lr = exported
    foreign = tmp_path / "foreign"
    shutil.copytree(lr, foreign)
    (foreign / "meta/snapfit.json").unlink()
    ep_path = foreign / DEFAULT_EPISODES_PATH.format(chunk_index=0, file_index=0)
    t = pq.read_table(ep_path)
    pq.write_table(t.select([c for c in t.column_names if not c.startswith("snapfit/")]), ep_path)
    r = snapfit("ingest", f"lerobot={foreign}", f"out={tmp_path / 'back'}")
    assert r.returncode == 0, r.stderr
    a, b = open_dataset(src), open_dataset(tmp_path / "back")
    assert b.channel_names == a.channel_names and len(b) == len(a)
    for ep, tid in enumerate(a.trials["trial_id"]):
        ma, mb = a.meta(tid), b.meta(ep)
        assert mb.part == ma.part and mb.annotation_source == "ingest"
        np.testing.assert_allclose(mb.snap_times, ma.snap_times, atol=0.005 + 1e-9)
        np.testing.assert_array_equal(a.read_arrays(tid)[1], b.read_arrays(ep)[1])
