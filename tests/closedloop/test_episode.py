"""Episode save/load round trip (the interface the rerun viewer reads)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from snapfit.closedloop.episode import Episode, load_episode, save_episode
from snapfit.errors import SnapfitError


def _episode(n: int = 30) -> Episode:
    rng = np.random.default_rng(0)
    q = rng.normal(size=(n, 2, 4))
    q /= np.linalg.norm(q, axis=2, keepdims=True)
    geoms = [
        [
            {
                "type": "capsule",
                "size": [0.04, 0.1],
                "pos": [0, 0, 0.1],
                "quat": [1, 0, 0, 0],
                "rgba": [1, 1, 1, 1],
            }
        ],
        [
            {
                "type": "box",
                "size": [0.02, 0.02, 0.01],
                "pos": [0, 0, 0],
                "quat": [1, 0, 0, 0],
                "rgba": [0.2, 0.2, 0.8, 1],
            }
        ],
    ]
    return Episode(
        t=np.arange(n) / 100.0,
        body_names=["a/link1", "frame"],
        body_pos=rng.normal(size=(n, 2, 3)),
        body_quat=q,
        geoms=geoms,
        contact_force=rng.uniform(0, 20, n),
        stiffness=np.full(n, 2000.0),
        phases=rng.uniform(0, 1, (n, 2)),
        detections=[0.12],
        snap_times=[0.1],
        meta={"controller": "vic", "F_max": 12.5, "latency_s": 0.02, "nan": float("nan")},
        series={"p": rng.uniform(0, 1, n)},
    )


def test_round_trip(tmp_path: Path) -> None:
    ep = _episode()
    path = save_episode(ep, tmp_path / "ep")
    back = load_episode(path)
    assert back.body_names == ep.body_names and back.geoms == ep.geoms
    np.testing.assert_allclose(back.body_pos, ep.body_pos, rtol=1e-6)
    np.testing.assert_allclose(back.body_quat, ep.body_quat, rtol=1e-6)
    np.testing.assert_allclose(back.contact_force, ep.contact_force, rtol=1e-6)
    np.testing.assert_allclose(back.phases, ep.phases, rtol=1e-6)
    np.testing.assert_array_equal(back.t, ep.t)
    assert back.detections == [0.12] and back.snap_times == [0.1]
    assert back.meta["controller"] == "vic" and back.meta["nan"] is None
    np.testing.assert_allclose(back.series["p"], ep.series["p"], rtol=1e-6)
    # overwrite in place leaves exactly one episode, no temp dirs
    save_episode(ep, path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ep"]


def test_same_episode_same_bytes(tmp_path: Path) -> None:
    a = save_episode(_episode(), tmp_path / "a")
    b = save_episode(_episode(), tmp_path / "b")
    for f in ("episode.json", "timeseries.parquet"):
        assert (a / f).read_bytes() == (b / f).read_bytes()


def test_shape_checks_and_bad_paths(tmp_path: Path) -> None:
    ep = _episode()
    with pytest.raises(ValueError, match="phases"):
        Episode(**{**ep.__dict__, "phases": np.zeros((3, 2))})
    with pytest.raises(SnapfitError, match="no episode.json"):
        load_episode(tmp_path)
    (tmp_path / "episode.json").write_text("{")
    with pytest.raises(SnapfitError, match="not valid JSON"):
        load_episode(tmp_path)
