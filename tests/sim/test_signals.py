"""Signal acceptance, measured on simulated trials (not assumed).

"The snap" is the snap-through (see ``transient.py``); speeds span the paper's range.
"""

from __future__ import annotations

import numpy as np
import pytest
from transient import transient_ratio

from snapfit.sim.collect import TrialSpec
from snapfit.synth.trial import run_trial

SPEEDS = (30.0, 60.0, 90.0)
PAPER_PARTS = ("marker_cap", "highlighter_cap", "bottle_lid", "usb_c", "lens_frame", "estop_button")
COMPARE = ("marker_cap", "lens_frame", "highlighter_cap")


def _measure(robot: str, part: str) -> tuple[list[float], list[float]]:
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
    out = {("fr3", p): _measure("fr3", p) for p in PAPER_PARTS}
    out.update({("heal", p): _measure("heal", p) for p in COMPARE})
    return out


def test_fr3_snap_transient_is_several_times_the_noise(measured):
    for part in PAPER_PARTS:
        assert min(measured["fr3", part][0]) > 5.0, part


def test_heal_transient_clearly_smaller(measured):
    """The Heal's velocity transient (rad/s) is clearly weaker than the FR3's.

    Compared as peaks, not as peak / rest noise: calibrated to the real logs
    (``test_calibration.py``), the Heal's rest velocity is 9e-5 rad/s and mostly exactly 0
    (deadband) against the FR3's 8.7e-4, so a rest-noise ratio favours the Heal ~10x; the
    real Heal's noise grows ~11x in motion, which the simulation does not model yet (the
    xfails in ``test_calibration.py``).
    """
    fr3 = np.median([r for p in COMPARE for r in measured["fr3", p][1]])
    heal = np.median([r for p in COMPARE for r in measured["heal", p][1]])
    assert heal < 0.6 * fr3, (heal, fr3)


def test_usb_c_gives_the_smallest_transient_of_the_papers_parts(measured):
    peaks = {p: float(np.median(measured["fr3", p][1])) for p in PAPER_PARTS}
    assert min(peaks, key=peaks.get) == "usb_c", peaks
