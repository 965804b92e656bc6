"""A latch's back face (snapfit/sim/backface.py): the lens's V-bevel past the peak.

Measured at this code (closed loop, trial 0 of seed 0, fixed impedance, the fast DS
lookahead of tests/sim/test_pad.py): label onset to the end of the drop 7 ms (102 ms with
the linear 0.9 mm drop before); collection world (insert role) F_max at 20/50/100 mm/s
13.95/14.53/20.71 N (was 14.54/19.06/20.94 N).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hydra import compose, initialize_config_module

from snapfit.closedloop.config import trial_cfg
from snapfit.closedloop.trial import run_trial
from snapfit.errors import SnapfitError
from snapfit.sim.backface import crest_mm
from snapfit.sim.collect import TrialSpec, simulate
from snapfit.sim.latches import MultiLatchLaw, make_law
from snapfit.sim.part_catalog import load_part, part_from_dict, part_from_record
from snapfit.sim.parts import SnapLaw
from snapfit.sim.robots import load_catalog_entry


def _quasi_static(part, xs_mm):
    law = SnapLaw(part)
    # v = 0: the depth law alone (no rate-dependent friction)
    f = [law.step(x * 1e-3, 0.0, 0.0, 0.0, i * 1e-3)[0] for i, x in enumerate(xs_mm)]
    return np.array(f), law


def test_the_back_face_pulls_the_lens_in_with_bayers_force_until_it_seats() -> None:
    part = load_part("lens_frame")
    la, mu = part.latches[0], part.geometry["mu"]
    a, b = math.radians(la.front_deg), math.radians(la.back_deg)
    peak = la.start_mm + la.engage_mm
    crest = la.lip_radius_mm * (math.sin(a) + math.sin(b))
    assert la.drop_mm == pytest.approx(crest)
    assert la.pull_mm == pytest.approx(part.seat_mm - peak - crest)
    # Bayer: f_peak = P (mu + tan a) / (1 - mu tan a);
    # on the back face -P (tan a' - mu) / (1 + mu tan a')
    lip = la.f_peak_N * (1 - mu * math.tan(a)) / (mu + math.tan(a))
    pull = lip * (math.tan(b) - mu) / (1 + mu * math.tan(b))
    xs = np.concatenate([np.linspace(0.0, peak, 500), np.linspace(peak, 4.2, 20001)[1:]])
    f, law = _quasi_static(part, xs)
    assert f.max() == pytest.approx(la.f_peak_N, rel=1e-3)
    crest_end = xs >= peak + crest
    # over the crest the force changes sign, just past it the full pull-in
    first_pull = int(np.argmax(crest_end))
    assert f[first_pull] == pytest.approx(-pull, rel=1e-2)
    assert f[crest_end].min() == pytest.approx(-pull, rel=1e-2)
    # it falls linearly to zero at the seat (halfway: half), and nothing until the far rim
    half = int(np.argmin(np.abs(xs - (peak + crest + la.pull_mm / 2))))
    assert f[half] == pytest.approx(-pull / 2, rel=1e-2)
    seated = (xs > part.seat_mm + 1e-3) & (xs < part.end["at_mm"])
    assert np.all(f[seated] == 0.0)
    # the label onset at the peak, passed (the drop's end) once over the crest
    assert law.onsets == [pytest.approx(int(np.argmax(xs >= peak)) * 1e-3, abs=1.1e-3)]
    assert law.passed_times == [pytest.approx(first_pull * 1e-3, abs=1.1e-3)]
    # a rebound onto the crest meets the retention wall (the pull-in, then stiffer)
    assert law.step((peak + crest - 0.01) * 1e-3, 0.0, 0.0, 0.0, 30.0)[0] < -pull


def test_a_latch_without_the_back_face_keys_drops_linearly_as_before() -> None:
    part = load_part("lens_frame")
    la = dataclasses.replace(
        part.latches[0],
        front_deg=None,
        back_deg=None,
        lip_radius_mm=None,
        pull_mm=None,
        drop_mm=0.9,
    )
    old = dataclasses.replace(part, latches=(la,))
    peak = la.start_mm + la.engage_mm
    xs = np.linspace(0.0, 3.9, 3901)
    f, law = _quasi_static(old, xs)
    drop = (xs > peak) & (xs < peak + la.drop_mm)
    expected = la.f_peak_N * (1.0 - (xs[drop] - peak) / la.drop_mm)
    assert np.allclose(f[drop], expected, atol=1e-9)
    assert np.all(f[xs >= peak + la.drop_mm] == 0.0)
    end = int(np.argmax(xs >= peak + la.drop_mm)) * 1e-3
    assert law.passed_times == [pytest.approx(end, abs=1.1e-3)]


def _lens_dict(**latch):
    c = dict(load_catalog_entry("part", "lens_frame", ("lens_frame",)))
    c["latches"] = [{**c["latches"][0], **latch}]
    return c


def test_back_face_keys_are_checked_in_the_catalog() -> None:
    assert crest_mm(30.0, 30.0, 0.2) == pytest.approx(0.2)  # r (sin 30 + sin 30)
    with pytest.raises(SnapfitError, match="drop_mm follows from its faces"):
        part_from_dict(_lens_dict(drop_mm=0.9))
    with pytest.raises(SnapfitError, match="needs all of"):
        part_from_dict(_lens_dict(lip_radius_mm=None))
    with pytest.raises(SnapfitError, match="self-locks"):
        part_from_dict(_lens_dict(front_deg=80.0))
    with pytest.raises(SnapfitError, match="pull_mm belongs to a latch with a back face"):
        part_from_dict(
            _lens_dict(front_deg=None, back_deg=None, lip_radius_mm=None, drop_mm=0.9, pull_mm=0.5)
        )
    with pytest.raises(SnapfitError, match="not before the seat_mm"):
        part_from_dict(_lens_dict(lip_radius_mm=2.0))
    # a summary's record of the part (drop_mm and pull_mm filled in) reads back the same
    part = load_part("lens_frame")
    assert part_from_record(dataclasses.asdict(part)) == part


def test_the_lens_snaps_through_in_a_few_ms_in_the_loop_and_the_collection_world() -> None:
    with initialize_config_module("snapfit.conf", version_base="1.3"):
        cfg = compose(
            "closedloop",
            overrides=["ds.lookahead_s=0.05", "episode.settle_s=0.5", "controller=impedance"],
        )
    m = run_trial(trial_cfg(cfg), 0).metrics
    assert m["outcome"] == "success"
    assert (m["snap_s"] - m["onset_label_s"]) * 1e3 < 20.0  # 102 ms with the linear drop
    _, facts, _ = simulate(TrialSpec(trial_id=1, part="lens_frame", speed_mm_s=20.0))
    assert facts["outcome"] == "success"
    drop_ms = (facts["snap_through_end_times"][0] - facts["snap_times"][0]) * 1e3
    assert drop_ms < 10.0  # 36 ms with the linear drop


def test_a_positioned_latch_with_a_back_face_gives_the_same_law() -> None:
    """MultiLatchLaw (sim/latches.py) evaluates the same back face per latch point."""
    part = load_part("lens_frame")
    one = dataclasses.replace(
        part, latches=(dataclasses.replace(part.latches[0], at_mm=(0.0, 0.0)),)
    )
    law = make_law(one)
    assert isinstance(law, MultiLatchLaw)
    xs = np.linspace(0.0, 4.2, 4201)
    multi = []
    for i, x in enumerate(xs):
        law.set_tilt(0.0, 0.0)
        multi.append(law.step(x * 1e-3, 0.0, 0.0, 0.0, i * 1e-3)[0])
    f, ref = _quasi_static(part, xs)
    assert np.allclose(multi, f, atol=1e-12) and min(multi) < -2.0
    assert law.latch_passed == ref.passed_times
