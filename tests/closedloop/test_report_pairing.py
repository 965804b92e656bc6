"""A sweep's F_max comparison pairs each scheme with fixed impedance on the SAME seed
(the same perception draws), not with whichever impedance job came last."""

from __future__ import annotations

from pathlib import Path

from snapfit.closedloop.report import write_table


def _summary(controller: str, seed: int, f_max: float) -> dict:
    return {
        "part": "lens_frame", "controller": controller, "detector": "oracle",
        "detector_threshold": None, "vic_schedule": "intended", "overtravel_mm": 10.0,
        "trials": 15, "successes": 15, "outcomes": {"success": 15}, "verdicts": {},
        "F_max_mean_N": f_max, "F_max_std_N": 0.5, "F_pre_snap_mean_N": f_max,
        "F_post_snap_mean_N": f_max, "F_max_success_mean_N": f_max,
        "F_max_success_std_N": 0.5, "F_chamfer_max_N": 1.0, "detected": 15,
        "latency_mean_ms": 24.0, "latency_std_ms": 2.0, "latency_median_ms": 32.0,
        "latency_p95_ms": 36.0, "latency_drop_median_ms": 24.0, "false_triggers": 0,
        "repeat_alarms": 0, "eps_sync_mean_mm": 4.0, "eps_sync_std_mm": 0.0,
        "eps_dec_mean_mm": 0.7, "eps_dec_std_mm": 0.0, "rtf": 10.0,
        "misalignment_sd_mm": 0.5, "seed": seed,
    }  # fmt: skip


def test_each_seed_is_compared_with_its_own_impedance_row(tmp_path: Path) -> None:
    sums = [
        _summary("impedance", 0, 10.0),
        _summary("impedance", 1, 20.0),
        _summary("vic", 0, 8.0),  # -20 % against seed 0; against seed 1 it would read -60 %
        _summary("vic", 1, 15.0),  # -25 %
    ]
    md = write_table(tmp_path, sums).read_text()
    assert "vic/oracle (intended), seed 0: F_max -20% vs fixed impedance" in md
    assert "vic/oracle (intended), seed 1: F_max -25% vs fixed impedance" in md
    assert "-60%" not in md
