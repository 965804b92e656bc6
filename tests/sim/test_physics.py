"""Physics acceptance: force law, fracture, jam, accelerometer, load cell, saturation."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from snapfit.sim import sensors as S
from snapfit.sim.collect import TrialSpec, simulate
from snapfit.sim.impedance import CartesianImpedance
from snapfit.sim.part_catalog import PARTS, load_part
from snapfit.sim.parts import SnapLaw
from snapfit.sim.robots import sensor_layout
from snapfit.sim.sensorize import load_sensor_conf
from snapfit.sim.world import build_world
from snapfit.synth.trial import run_trial


def _quasi_static(part, xs):
    law = SnapLaw(part)
    # v = 0: no rate-dependent friction, the pure depth law
    return np.array([law.step(x, 0.0, 0.0, 0.0, i * 1e-3)[0] for i, x in enumerate(xs)]), law


@pytest.mark.parametrize("name", [p for p in PARTS if not load_part(p).positioned])
def test_force_law_reproduces_peak_drop_travel(name):
    part = load_part(name)
    xs = np.linspace(0.0, (part.travel_mm + 0.08) * 1e-3, 20001)
    f, law = _quasi_static(part, xs)
    la = part.latches[0]
    x_peak = (la.start_mm + la.engage_mm) * 1e-3
    i_peak = int(np.argmin(np.abs(xs - x_peak)))
    # peak: configured value at the configured depth (window around the first latch only)
    first = xs <= x_peak + la.drop_mm * 1e-3
    assert f[first].max() == pytest.approx(la.f_peak_N, rel=0.01)
    assert abs(int(np.argmax(f[first])) - i_peak) <= 2
    # snap-through: the force is gone after the drop travel (no later latch there)
    after = int(np.argmin(np.abs(xs - (x_peak + (la.drop_mm + 0.02) * 1e-3))))
    assert f[after] < 0.05 * la.f_peak_N + part.end.get("preload_N", 0.0) + 1e-9
    # engagement travel: every latch passed exactly at the end of its drop
    assert law.latched and len(law.onsets) == len(part.latches)


def test_fracture_when_and_only_when_force_exceeds_break():
    part = load_part("lens_frame")
    xs = np.linspace(0.0, (part.travel_mm + 0.05) * 1e-3, 5001)
    _, law = _quasi_static(part, xs)
    assert not law.broken and law.f_max < part.break_N
    weak = part.scaled(break_N=0.8 * part.latches[0].f_peak_N)
    f, law = _quasi_static(weak, xs)
    assert law.broken and law.fracture_force > weak.break_N
    assert law.fracture_force == pytest.approx(f[f > weak.break_N][0])
    assert law.onsets == []  # broke during the rise: no snap


def test_jam_when_and_only_when_misaligned_beyond_capture():
    part = load_part("usb_c")
    c = part.capture_mm * 1e-3
    for off, jam in ((0.9 * c, False), (1.1 * c, True)):
        law = SnapLaw(part)
        law.step(1e-4, 0.0, off, 0.0, 0.0)
        assert law.jammed is jam
    ok, _ = run_trial(TrialSpec(trial_id=1, part="marker_cap", misalign_mm=(0.5, 0.0)))
    bad, _ = run_trial(TrialSpec(trial_id=2, part="marker_cap", misalign_mm=(2.0, 0.0)))
    assert ok.meta.outcome == "success" and ok.meta.snap_times
    assert bad.meta.outcome == "jam" and not bad.meta.snap_times
    assert "capture" in bad.meta.extra["jam_reason"]
    # the reason quotes the offset the rim test saw at contact (misalignment + posture)
    off = bad.meta.extra["contact_lateral_mm"]
    assert off > load_part("marker_cap").capture_mm
    assert f"{off:.2f} mm >" in bad.meta.extra["jam_reason"]


def test_wedges_when_the_offset_left_at_the_lead_in_end_exceeds_the_clearance():
    # the spring model of parts without a geometry block (the lens's contact model: test_jam)
    part = load_part("usb_c").scaled(clearance_mm=0.3)
    assert load_part("usb_c").clearance_mm is None and part.geometry is None
    lead_in = part.latches[0].start_mm * 1e-3
    xs = np.linspace(0.0, (part.travel_mm + 0.05) * 1e-3, 4001)
    for off_mm, wedged in ((0.9 * part.clearance_mm, False), (1.1 * part.clearance_mm, True)):
        law = SnapLaw(part)
        f = np.array([law.step(x, 0.0, off_mm * 1e-3, 0.0, i * 1e-3)[0] for i, x in enumerate(xs)])
        assert law.jammed is wedged
        if wedged:
            # stuck where the lead-in ends: a wall, no latch force, no snap
            assert law.jam_reason == "wedged" and law.onsets == []
            beyond = xs > lead_in + 0.05e-3
            assert f[beyond].min() > 4.0
        else:
            assert law.latched and law.jam_reason is None
    # an offset the chamfer centres (it shrinks to within the clearance in the lead-in) passes
    law = SnapLaw(part)
    for i, x in enumerate(xs):
        off = 0.8e-3 * max(0.0, 1.0 - x / lead_in)
        law.step(x, 0.0, off, 0.0, i * 1e-3)
    assert not law.jammed and law.latched
    # beyond the capture range it still lands on the rim, whatever the clearance
    law = SnapLaw(part)
    law.step(1e-5, 0.0, 1.1 * part.capture_mm * 1e-3, 0.0, 0.0)
    assert law.jammed and law.jam_reason == "rim"


@pytest.mark.parametrize("robot", ["fr3", "heal"])
def test_accelerometer_reads_plus_g_at_rest_and_load_cell_zero(robot):
    w = build_world(robot, "marker_cap", "insert")
    m, d = w.model, mujoco.MjData(w.model)
    n = w.robot.n_joints
    d.qpos[:n] = w.q_ready
    mujoco.mj_forward(m, d)
    ctl = CartesianImpedance(m, d, w.robot)
    ctl.hold_current()
    for _ in range(300):
        ctl.step()
    lay = sensor_layout(n)
    acc = d.sensordata[lay["acc"]]
    R = d.site_xmat[m.site("acc").id].reshape(3, 3)
    np.testing.assert_allclose(acc, R.T @ np.array([0, 0, 9.81]), atol=0.05)
    # through the full pipeline: ideal sensors, resting pre-roll of a real trial
    tr, _ = run_trial(TrialSpec(trial_id=0, robot=robot), load_sensor_conf("ideal"))
    rest = slice(5, 25)
    assert np.abs(tr.data["load_axial"][rest]).max() < 0.05
    assert np.abs(tr.data["load_shear"][rest]).max() < 0.05
    a = np.stack([tr.data[f"acc_{x}"][rest] for x in "xyz"], 1)
    np.testing.assert_allclose(np.linalg.norm(a, axis=1), 9.81, atol=0.05)
    # REP 145: specific force, +g on the up-pointing z axis at rest (ROS sensor_msgs/Imu)
    np.testing.assert_allclose(a[:, 2], 9.81, atol=0.1)


def test_accelerometer_saturates_at_8g():
    acc = S.Accelerometer(**load_sensor_conf("default")["accelerometer"])
    x = np.zeros((400, 3))
    x[100:300, 0] = 30 * 9.81
    x[100:300, 1] = -30 * 9.81
    raw = acc.raw(x, np.random.default_rng(0))
    assert raw[:, 0].max() == pytest.approx(8 * 9.81, abs=1e-3)
    assert raw[:, 1].min() == pytest.approx(-8 * 9.81, abs=1e-3)
    assert np.abs(raw).max() <= 8 * 9.81 + 1e-9


def test_same_spec_same_samples():
    a, _ = run_trial(TrialSpec(trial_id=3, part="bottle_lid", speed_mm_s=70.0, seed=5))
    b, _ = run_trial(TrialSpec(trial_id=3, part="bottle_lid", speed_mm_s=70.0, seed=5))
    for k in a.data:
        np.testing.assert_array_equal(a.data[k], b.data[k])
    assert a.meta.snap_times == b.meta.snap_times


def test_hold_role_snaps_too():
    log, facts, _ = simulate(TrialSpec(trial_id=4, part="marker_cap", role="hold"))
    assert facts["outcome"] == "success" and facts["snap_times"]
