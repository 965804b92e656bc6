"""A sweep's table and figures: each scheme's F_max is compared with fixed impedance on
the SAME seed (the same perception draws), not with whichever impedance job came last;
the sweep figures pool a point's seeds and split its jams by cause."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from snapfit.closedloop.figures import _pool, plot_success_vs
from snapfit.closedloop.report import summarise, sweep_labels, write_table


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


def _row(outcome: str, jam: str | None, f_max: float) -> dict:
    return {
        "part": "lens_frame", "controller": "position", "detector": "oracle",
        "vic_schedule": "-", "overtravel_mm": 10.0, "success": outcome == "success",
        "outcome": outcome, "jam": jam, "F_max_N": f_max, "F_pre_snap_N": f_max,
        "F_post_snap_N": f_max, "latency_ms": 24.0, "eps_sync_mm": 4.0, "eps_dec_mm": 0.7,
        "sim_s": 10.0, "wall_s": 1.0, "detected": True, "false_triggers": 0,
        "det_step_p99_ms": 0.0, "F_chamfer_N": 5.0,
    }  # fmt: skip


def test_sweep_points_pool_their_seeds_and_count_jams_by_cause(tmp_path: Path) -> None:
    seed0 = summarise([_row("success", None, 29.0)] * 3 + [_row("jam", "chamfer", 40.0)])
    seed1 = summarise([_row("success", None, 31.0)] * 2 + [_row("jam", "rim", 30.0)] * 2)
    assert seed0["jam_reasons"] == {"chamfer": 1}
    p = _pool([seed0, seed1])
    assert p["trials"] == 8
    assert p["success_pct"] == 100 * 5 / 8
    assert p["seed_success_pct"] == [75.0, 50.0]
    assert p["jam_pct"] == {"chamfer": 12.5, "rim": 25.0}
    f = [29.0] * 3 + [40.0] + [31.0] * 2 + [30.0] * 2
    assert p["F_max"][0] == pytest.approx(sum(f) / 8)
    assert p["F_max"][1] == pytest.approx(float(np.std(f)))  # sd over all 8 trials
    for s, k in ((seed0, 3e4), (seed1, 3e4)):
        s["k_trans"], s["guard_N"] = k, 30.0
    stiff = dict(seed0, k_trans=1e6)
    plot_success_vs(tmp_path / "sweep.png", [seed0, seed1, stiff], "k_trans")
    assert (tmp_path / "sweep.png").stat().st_size > 10_000


def test_sweep_rows_name_the_values_that_differ_between_jobs() -> None:
    def cfg(name: str, k: float, seed: int) -> dict:
        return {
            "seed": seed,
            "misalignment_mm": 0.5,
            "controller": {"name": name, "k_trans": k},
            "detector": {"label": "oracle"},
            "part_spec": {"name": "lens_frame", "latches": [{"f_peak_N": 9.5}]},
        }

    stiff = [cfg("position", k, s) for k in (3e4, 1e6) for s in (0, 1)]
    assert sweep_labels(stiff) == [
        "controller.k_trans=30000.0 seed=0",
        "controller.k_trans=30000.0 seed=1",
        "controller.k_trans=1000000.0 seed=0",
        "controller.k_trans=1000000.0 seed=1",
    ]
    # a controller's gains change with its name: its column says which row it is
    schemes = [cfg("position", 3e4, 0), cfg("impedance", 2e3, 0)]
    assert sweep_labels(schemes) == ["", ""]
    assert sweep_labels([cfg("vic", 2e3, 0)]) == [""]
