"""Grasp pads (snapfit/sim/pad.py): real MuJoCo compliance between the gripper and the part.

Measured at this code (closed loop, trial 0 of seed 0, fixed impedance; the fast DS
lookahead below), with the lens's back face (sim/backface.py: crest stiffness ~130 kN/m,
above the pads' 21 kN/m): the latch drop (label onset to end of drop) takes 40 ms with the
lens rigid in the hand (``part.pad=null``), 7 ms on the derived pads (21.0 kN/m), 7 ms on
pads 4x thicker (5.2 kN/m; that lens then flies into the far rim at 0.62 m/s and its
Kelvin-Voigt damping, 100 N s/m set for the arm's 2.5 kg, reads 65 N: a fracture).
With the linear 0.9 mm drop before (12.2 kN/m, below the pads): 158 / 102 / 28 ms; with the
default lookahead 337 ms rigid, 174 ms on the pads."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_module

from snapfit.closedloop.config import trial_cfg
from snapfit.closedloop.trial import run_trial
from snapfit.errors import SnapfitError
from snapfit.sim import bimanual, world
from snapfit.sim.bimanual import BimanualWorld
from snapfit.sim.collect import TrialSpec, simulate
from snapfit.sim.pad import PHYSICS_STEP_S, pad_from_dict
from snapfit.sim.part_catalog import load_part, part_from_record

FAST = ["ds.lookahead_s=0.05", "episode.settle_s=0.5", "controller=impedance"]


def _drop_ms(*overrides: str, succeeds: bool = True) -> tuple[float, dict]:
    with initialize_config_module("snapfit.conf", version_base="1.3"):
        cfg = compose("closedloop", overrides=[*FAST, *overrides])
    c = trial_cfg(cfg)
    m = run_trial(c, 0).metrics
    assert m["snap_s"] is not None and (m["outcome"] == "success" or not succeeds)
    return (m["snap_s"] - m["onset_label_s"]) * 1e3, dataclasses.asdict(c.part_spec)


def test_pad_constants_follow_from_the_elastomer() -> None:
    pad = load_part("lens_frame").pad
    assert pad is not None
    # k = n G A / t, G = E / (2 (1 + nu)): 2 x 1.2 MPa x 17.5 mm^2 / 2 mm
    assert pad.stiffness_N_m == pytest.approx(2 * 3.6e6 / 3 * 17.5e-6 / 2e-3)
    assert pad.damping_Ns_m(0.012) == pytest.approx(0.15 * np.sqrt(pad.stiffness_N_m * 0.012))
    with pytest.raises(SnapfitError, match="pad needs exactly"):
        pad_from_dict("lens_frame", {"E_MPa": 3.6})


def test_loop_snap_through_is_faster_on_pads_and_an_override_reaches_the_sim() -> None:
    rigid, _ = _drop_ms("part.pad=null")
    padded, spec = _drop_ms()
    # (the soft pads' lens hits the far rim at speed: module doc)
    soft, soft_spec = _drop_ms("part.pad.thickness_mm=8", succeeds=False)
    assert spec["pad"]["thickness_mm"] == 2.0 and soft_spec["pad"]["thickness_mm"] == 8.0
    # the part no longer drags the arm through the whole drop: pads softer than the back
    # face's negative stiffness let it snap on its own mass (the arms' kilograms stay behind)
    assert padded < 0.5 * rigid and padded < 20.0
    assert soft <= padded
    # the simulated pad joint has the overridden stiffness (k ~ 1 / t)
    w = BimanualWorld(part_from_record(soft_spec))
    j = w.model.joint("heal/pad").id
    assert w.model.jnt_stiffness[j] == pytest.approx(load_part("lens_frame").pad.stiffness_N_m / 4)


def test_collection_world_part_deflects_on_its_pads() -> None:
    """Role insert: the lens lags the tool tip by the pad's deflection f / k under load."""
    log, facts, w = simulate(TrialSpec(trial_id=1, part="lens_frame", speed_mm_s=50.0))
    assert facts["outcome"] == "success" and facts["f_max_N"] < 25.0
    k = w.part.pad.stiffness_N_m
    assert w.model.jnt_stiffness[w.model.joint("pad").id] == pytest.approx(k)
    ph = log.phys
    peak = int(np.argmax(np.where(np.arange(log.n) * 1e-3 < facts["snap_times"][0], ph[:, 2], 0)))
    u = np.asarray(facts["insertion_dir"])
    # tip-to-part distance along u at the peak, minus its value before contact (0 load)
    lag = ph[:, 10:13] @ u
    free = int(np.argmax(ph[:, 0] > -0.002)) - 5
    deflection = (lag[peak] - ph[peak, 0]) - (lag[free] - ph[free, 0])
    assert deflection == pytest.approx(ph[peak, 2] / k, rel=0.2)


def test_a_trial_does_not_inherit_the_last_ones_friction() -> None:
    """The collection world is cached per (robot, part, role) and the pad's dry friction is
    set every step: the next trial in the same process must start from none (its constraint
    rows are made before the step's first ``explicit``), or bytes depend on trial order."""
    first, facts_a, _ = simulate(TrialSpec(trial_id=3, part="lens_frame", speed_mm_s=50.0))
    simulate(TrialSpec(trial_id=4, part="lens_frame", speed_mm_s=100.0))  # ends seated, loaded
    again, facts_b, _ = simulate(TrialSpec(trial_id=3, part="lens_frame", speed_mm_s=50.0))
    assert np.array_equal(first.sens, again.sens) and facts_a == facts_b


def test_a_rim_jammed_lens_on_its_pads_stays_bounded(tmp_path: Path) -> None:
    """Trial 58 of `synth preset=paper`: the lens lands 1.14 mm off the frame's axis at
    64 mm/s and jams on the rim. The jam wall (1e5 N/m, 400 N s/m) on the 12 g lens used to
    switch its damper on and off every step until the arm blew up (f_max 49 kN, the tool
    tip at 32 m/s, joint speeds ~120 rad/s; 8 such trials in that dataset); now it stays a
    jam pressed at the rim (SnapLaw._light_wall)."""
    from snapfit.synth import app

    assert PHYSICS_STEP_S == world.TIMESTEP == bimanual.TIMESTEP
    with initialize_config_module("snapfit.conf", version_base="1.3"):
        cfg = compose("synth", overrides=["preset=paper", f"out={tmp_path}"])
    spec = app.plan_trial(app.resolve_options(cfg, tmp_path), 58)
    log, facts, _ = simulate(spec)
    tip = log.phys[: log.n, 10:13]
    tip_speed = np.abs(np.diff(tip, axis=0)).max() / PHYSICS_STEP_S
    assert spec.part == "lens_frame" and facts["outcome"] == "jam"
    assert facts["f_max_N"] < 60.0 and tip_speed < 0.5
