"""Per-trial draws from a scenario (``conf/scenario/<name>.yaml``) and the sensor couplings.

A trial's base specification (part, speed, misalignment, approach) is drawn by
``synth.app.plan_trial`` from ``default_rng([seed, i])``; everything here comes from its own
streams ``default_rng([seed, i, 11])`` (scenario) and ``[seed, i, 12]`` (couplings), so a
``clean`` scenario reproduces the older datasets draw for draw.
"""

from __future__ import annotations

import dataclasses
from functools import cache
from typing import Any

import numpy as np
from omegaconf import OmegaConf

from snapfit.sim.collect import Events, Timeline, TrialSpec
from snapfit.sim.robots import conf_dir


@cache
def load_scenario(name: str) -> dict[str, Any]:
    c = OmegaConf.to_container(OmegaConf.load(str(conf_dir() / "scenario" / f"{name}.yaml")))
    assert isinstance(c, dict)
    return c


def variant_params(rng: np.random.Generator, variant: str, approach_s: float) -> dict:
    """The parameters of a hard-negative variant (none for ``nominal``)."""
    if variant == "aggressive_approach":
        fast = float(rng.uniform(1.8, 3.0))
        # brake a little before contact (the gap is covered fast x quicker)
        return {"fast": fast, "brake_s": approach_s / fast * float(rng.uniform(0.7, 0.9))}
    if variant == "command_change":
        return {
            "t0": float(rng.uniform(0.2, 0.8) * approach_s),
            "dur": float(rng.uniform(0.05, 0.25)),
            "factor": float(rng.choice([0.0, 0.4, 1.8])),
        }
    if variant == "stick_slip":
        return {"static_ratio": float(rng.uniform(2.5, 4.0))}
    return {}


def _u(rng: np.random.Generator, lohi) -> float:
    lo, hi = lohi
    return float(rng.uniform(lo, hi))


def _poisson_times(rng, rate_per_min: float, dur_s: float) -> np.ndarray:
    n = int(rng.poisson(rate_per_min / 60.0 * dur_s))
    return np.sort(rng.uniform(0.0, dur_s, n))


def apply_scenario(spec: TrialSpec, scen: dict[str, Any], seed: int, i: int) -> TrialSpec:
    """``spec`` with the scenario's timeline, posture, variant and confounders drawn."""
    if len(scen) <= 1:  # only a name: the clean world
        return spec
    rng = np.random.default_rng([seed, i, 11])
    tl = scen["timeline"]
    timeline = Timeline(
        dwell_s=_u(rng, tl["dwell_s"]),
        release=True,
        release_s=_u(rng, tl["release_s"]),
        retract_pause_s=_u(rng, tl["retract_pause_s"]),
        retract_mm=_u(rng, tl["retract_mm"]),
        retract_speed_mm_s=_u(rng, tl["retract_speed_mm_s"]),
    )
    pre, post, stop = _u(rng, tl["pre_s"]), _u(rng, tl["post_s"]), _u(rng, tl["stop_delay_s"])
    # the scenario's variant mix replaces the plan's hard-negative choice
    kinds = list(scen["variants"])
    edges = np.cumsum([scen["variants"][k] for k in kinds])
    r = rng.random()
    variant = kinds[int(np.searchsorted(edges, r, side="right"))] if r < edges[-1] else "nominal"
    if variant == "short_stroke":
        vp = {"depth_frac": _u(rng, scen["short_stroke_depth_frac"])}
    else:
        vp = variant_params(rng, variant, spec.approach_s)
    off = np.asarray(scen["posture"]["tcp_offset_m"], float)
    tcp = tuple(float(x) for x in rng.uniform(-off, off))
    tilt = tuple(float(x) for x in rng.normal(0.0, scen["posture"]["tilt_sd_rad"], 2))
    f_peak = float(np.clip(rng.normal(1.0, scen["f_peak_sd"]), 0.6, 1.4))
    dur = (
        pre
        + spec.approach_s
        + 0.3
        + stop
        + timeline.dwell_s
        + timeline.release_s
        + timeline.retract_pause_s
        + timeline.retract_mm / timeline.retract_speed_mm_s
        + post
    )
    events = _events(rng, scen, dur)
    return dataclasses.replace(
        spec,
        variant=variant,
        variant_params=vp,
        pre_s=pre,
        post_s=post,
        stop_delay_s=stop,
        timeline=timeline,
        events=events,
        tcp_offset_m=tcp,  # type: ignore[arg-type]
        tilt_rad=tilt,  # type: ignore[arg-type]
        f_peak_scale=f_peak,
        static_ratio=_u(rng, scen["static_ratio"]),
        drive_nuisance=bool(scen["drive_nuisance"]),
        contact_tap=bool(scen["contact_tap"]),
    )


def _events(rng, scen: dict[str, Any], dur: float) -> Events:
    rates = scen["rates_per_min"]
    bumps = []
    for t in _poisson_times(rng, rates["bumps"], dur):
        d = rng.normal(size=3)
        d *= _u(rng, scen["bump_N"]) / np.linalg.norm(d)
        on_tool = float(rng.random() < scen["bump_on_tool_frac"])
        bumps.append((float(t), _u(rng, scen["bump_ms"]) * 1e-3, *map(float, d), on_tool))
    switches = [
        (float(t), _u(rng, scen["gain_factor"]))
        for t in _poisson_times(rng, rates["gain_switches"], dur)
    ]
    regrips = [
        (float(t), _u(rng, scen["regrip_factor"]))
        for t in _poisson_times(rng, rates["regrips"], dur)
    ]
    clicks = [
        (float(t), _u(rng, scen["click_amp"]), _u(rng, scen["click_hz"]))
        for t in _poisson_times(rng, rates["clicks"], dur)
    ]
    bursts = [
        (float(t), _u(rng, scen["burst_s"]), _u(rng, scen["burst_gain"]))
        for t in _poisson_times(rng, rates["noise_bursts"], dur)
    ]
    return Events(
        bumps=tuple(bumps),
        gain_switches=tuple(switches),
        regrips=tuple(regrips),
        clicks=tuple(clicks),
        noise_bursts=tuple(bursts),
    )


def draw_couplings(sensor_cfg: dict[str, Any], seed: int, i: int) -> dict[str, float]:
    """This trial's sensor couplings (``TrialSpec.nuisance``) from ``sensor_cfg["couplings"]``."""
    c = sensor_cfg.get("couplings")
    if not c:
        return {}
    rng = np.random.default_rng([seed, i, 12])
    lc, acc, mic, fsr = c["load_cell"], c["accelerometer"], c["microphone"], c["fsr"]
    out = {
        "crosstalk_axial": rng.normal(0.0, lc["crosstalk_sd"]),
        "crosstalk_shear": rng.normal(0.0, lc["crosstalk_sd"]),
        "side_load": rng.uniform(0.0, lc["side_load_max"]),
        "cable_N_m": _u(rng, lc["cable_N_m"]),
        "tool_mass_error": rng.normal(0.0, lc["tool_mass_error_sd"]),
        "cell_tilt_rad": lc["cell_tilt_sd_rad"],
        "acc_tilt_rad": acc["tilt_sd_rad"],
        "mic_coupling_interface": np.exp(rng.normal(0.0, mic["coupling_sd"])),
        "mic_coupling_gripper": np.exp(rng.normal(0.0, mic["coupling_sd"])),
        "room_gain": _u(rng, mic["room_gain_range"]),
        "fsr_gain_0": rng.normal(1.0, fsr["gain_sd"]),
        "fsr_gain_1": rng.normal(1.0, fsr["gain_sd"]),
        "fsr_area_sat_0": _u(rng, fsr["area_sat_range_N"]),
        "fsr_area_sat_1": _u(rng, fsr["area_sat_range_N"]),
        "fsr_axial_coupling": _u(rng, fsr["axial_coupling_range"]),
        "grasp_lever_scale": np.exp(rng.normal(0.0, fsr["grasp_lever_sd"])),
    }
    return {k: float(v) for k, v in out.items()}
