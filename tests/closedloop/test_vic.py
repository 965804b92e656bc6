"""VIC stiffness schedules (intended vs printed) and D = alpha sqrt(K)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from snapfit.closedloop.figures import plot_schedules
from snapfit.sim.vic import StiffnessSchedule, VICParams, damping, stiffness

P = VICParams()


def test_paper_values() -> None:
    assert (P.k0, P.kf, P.lam, P.alpha, P.schedule) == (2000.0, 100.0, 10.0, 2.0, "intended")


def test_intended_decays_smoothly_from_k0_to_kf() -> None:
    t = np.linspace(0, 1, 1001)
    k = stiffness(t, 0.2, P)
    assert np.all(k[t < 0.2] == P.k0)
    assert k[t >= 0.2][0] == pytest.approx(P.k0)  # continuous at t_s
    assert np.all(np.diff(k) <= 0) and k[-1] == pytest.approx(P.kf, rel=1e-2)
    # one time constant after t_s: Kf + (K0 - Kf)/e
    assert stiffness(0.3, 0.2, P) == pytest.approx(P.kf + (P.k0 - P.kf) / np.e)


def test_printed_formula_jumps_to_kf_and_climbs_back() -> None:
    q = VICParams(schedule="printed")
    assert stiffness(0.2, 0.2, q) == pytest.approx(q.kf)  # a jump at t_s
    assert stiffness(0.19, 0.2, q) == q.k0
    assert stiffness(2.0, 0.2, q) == pytest.approx(q.k0, rel=1e-6)  # back to K0
    assert stiffness(0.5, None, q) == q.k0  # no detection: K0


def test_runtime_schedule_matches_vectorised_and_first_trigger_wins() -> None:
    s = StiffnessSchedule(P)
    assert s.at(1.0) == (P.k0, pytest.approx(2.0 * np.sqrt(2000.0)))
    s.trigger(0.5)
    s.trigger(0.7)  # later detections do not restart the decay
    for t in (0.4, 0.5, 0.55, 0.9):
        k, d = s.at(t)
        assert k == pytest.approx(float(stiffness(t, 0.5, P)))
        assert d == pytest.approx(float(damping(k, P.alpha)))


def test_bad_schedule_rejected() -> None:
    with pytest.raises(ValueError, match="schedule"):
        VICParams(schedule="linear")


def test_png_of_both_schedules(tmp_path: Path) -> None:
    out = plot_schedules(tmp_path / "k.png", P)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10_000
