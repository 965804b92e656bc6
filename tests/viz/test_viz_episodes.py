"""A closed-loop episode file -> .rrd: body poses, shapes, plots and events on one timeline."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import rerun as rr
from viz_rrdread import marker_peak_ns, recordings

from snapfit.app import check_overrides
from snapfit.closedloop.episode import Episode, save_episode
from snapfit.errors import SnapfitError
from snapfit.viz.app import main

C45 = math.cos(math.pi / 4)


def make_episode(n: int = 40) -> Episode:
    rng = np.random.default_rng(1)
    t = np.arange(n) / 100.0
    q = rng.normal(size=(n, 2, 4))
    q /= np.linalg.norm(q, axis=2, keepdims=True)
    capsule = {  # 90 deg about x: the capsule's local z axis points along world -y
        "type": "capsule",
        "size": [0.03, 0.1],
        "pos": [0.0, 0.0, 0.0],
        "quat": [C45, C45, 0.0, 0.0],
        "rgba": [1.0, 0.5, 0.0, 1.0],
    }
    box = {
        "type": "box",
        "size": [0.02, 0.03, 0.01],
        "pos": [0, 0, 0.05],
        "quat": [1, 0, 0, 0],
        "rgba": [0.2, 0.2, 0.8, 1.0],
    }
    z = np.clip(np.stack([t / t[-1], t / t[-1] * 0.5], axis=1), 0, 1)
    return Episode(
        t=t,
        body_names=["fr3/link1", "frame"],
        body_pos=rng.normal(size=(n, 2, 3)),
        body_quat=q,
        geoms=[[capsule], [box]],
        contact_force=rng.uniform(0, 20, n),
        stiffness=np.where(t < 0.2, 2000.0, 100.0 + 1900.0 * np.exp(-10 * (t - 0.2))),
        phases=z,
        detections=[0.23],
        snap_times=[0.2],
        meta={"controller": "vic", "success": True},
        series={"p": rng.uniform(0, 1, n)},
    )


def test_episode_rrd(tmp_path: Path) -> None:
    ep = make_episode()
    path = save_episode(ep, tmp_path / "ep")
    out = tmp_path / "ep.rrd"
    main(check_overrides("viz", [f"episode={path}", f"out={out}"]))
    ((rid, ents),) = recordings(out).items()
    assert rid == "episode-ep"
    n = len(ep.t)

    # bodies: one flat entity each (a "/" in a body name must not nest), pose per sample
    arm = f"/world/{rr.escape_entity_path_part('fr3/link1')}"
    assert arm in ents and "/world/fr3" not in ents
    tf = ents[arm]
    assert tf.rows == n
    np.testing.assert_allclose(
        np.squeeze(tf.columns["Transform3D:translation"], 1), ep.body_pos[:, 0], rtol=1e-6
    )
    xyzw = np.concatenate([ep.body_quat[:, 0, 1:], ep.body_quat[:, 0, :1]], axis=1)
    np.testing.assert_allclose(np.squeeze(tf.columns["Transform3D:quaternion"], 1), xyzw, rtol=1e-6)

    # MuJoCo capsule (centred, +-half-length on local z) -> rerun capsule (from origin along +z)
    cap = ents[f"{arm}/geoms/capsule"].static
    np.testing.assert_allclose(cap["Capsules3D:lengths"], [0.2])
    np.testing.assert_allclose(cap["Capsules3D:radii"], [0.03])
    np.testing.assert_allclose(cap["Capsules3D:translations"], [[0.0, 0.1, 0.0]], atol=1e-7)
    box = ents["/world/frame/geoms/box"].static
    np.testing.assert_allclose(box["Boxes3D:half_sizes"], [[0.02, 0.03, 0.01]], rtol=1e-6)

    # plots share the timeline; K(t) and phases row for row
    for path_, values in (
        ("/plots/contact_force/value", ep.contact_force),
        ("/plots/stiffness/value", ep.stiffness),
        ("/plots/phase/z_1", ep.phases[:, 0]),
        ("/plots/phase/z_2", ep.phases[:, 1]),
        ("/plots/series/p", ep.series["p"]),
    ):
        e = ents[path_]
        assert e.rows == n, path_
        np.testing.assert_allclose(np.ravel(e.columns["Scalars:scalars"]), values, rtol=1e-6)
        np.testing.assert_allclose(e.times_s(), ep.t, atol=1e-9)
    det = ents["/plots/stiffness/detection/0"]
    assert marker_peak_ns(det) == round(0.23 * 1e9)
    ev = ents["/events/episode"]
    assert ev.times_ns == [round(0.2 * 1e9), round(0.23 * 1e9)]
    assert "snap onset" in ev.columns["TextLog:text"][0][0]
    assert "detector event" in ev.columns["TextLog:text"][1][0]
    assert '| controller | "vic" |' in ents["/meta"].static["TextDocument:text"][0]


def test_bad_episode_path(tmp_path: Path) -> None:
    with pytest.raises(SnapfitError, match="no episode.json"):
        main(check_overrides("viz", [f"episode={tmp_path}", f"out={tmp_path / 'x.rrd'}"]))
    with pytest.raises(SnapfitError, match="not both"):
        main(check_overrides("viz", [f"episode={tmp_path}", f"dataset={tmp_path}"]))
