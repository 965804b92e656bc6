"""Signal acceptance, measured on simulated trials (not assumed)."""

from __future__ import annotations

import numpy as np
import pytest
from transient import transient_ratio

from snapfit.sim.collect import TrialSpec, run_trial

SPEEDS = (30.0, 60.0, 90.0)


def _ratios(robot: str, part: str) -> tuple[list[float], list[float]]:
    rs, ps = [], []
    for i, v in enumerate(SPEEDS):
        tr, _ = run_trial(TrialSpec(trial_id=i, robot=robot, part=part, speed_mm_s=v))
        assert tr.meta.snap_times, (robot, part, v, tr.meta.outcome)
        r, p = transient_ratio(tr, 7 if robot == "fr3" else 6)
        rs.append(r)
        ps.append(p)
    return rs, ps


@pytest.fixture(scope="module")
def measured():
    out = {}
    for robot in ("fr3", "heal"):
        for part in ("marker_cap", "lens_frame", "highlighter_cap"):
            out[robot, part] = _ratios(robot, part)
    return out


def test_fr3_snap_transient_is_several_times_the_noise(measured):
    for part in ("marker_cap", "lens_frame", "highlighter_cap"):
        assert min(measured["fr3", part][0]) > 5.0


def test_heal_transient_ratio_clearly_smaller(measured):
    fr3 = np.median(
        [r for p in ("marker_cap", "lens_frame", "highlighter_cap") for r in measured["fr3", p][0]]
    )
    heal = np.median(
        [r for p in ("marker_cap", "lens_frame", "highlighter_cap") for r in measured["heal", p][0]]
    )
    assert heal < 0.6 * fr3


PAPER_PARTS = ("marker_cap", "highlighter_cap", "bottle_lid", "usb_c", "lens_frame", "estop_button")


@pytest.mark.xfail(
    reason="measured, not met: after its short detent the FR3 still has to stop on the USB-C "
    "seat, and that stop dominates the 50 ms window (bottle_lid/estop_button come out "
    "smaller); see the issue 3 report",
    strict=False,
)
def test_usb_c_gives_the_smallest_transient_of_the_papers_parts():
    peaks = {p: np.median(_ratios("fr3", p)[1]) for p in PAPER_PARTS}
    assert min(peaks, key=peaks.get) == "usb_c", peaks
