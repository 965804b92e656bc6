"""One synthetic trial as a ``snapfit.dataset.Trial``: physics + sensors, then the record.

``sim.collect`` produces arrays and facts; this module names them in the dataset's terms
(channel table, ``TrialMeta``, annotation jitter), so the physics never imports the format.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from snapfit.dataset.schema import Trial, TrialMeta, standard_channels
from snapfit.sim.collect import TrialSpec, simulate
from snapfit.sim.sensorize import load_sensor_conf, sensorize


def run_trial(
    spec: TrialSpec,
    sensor_cfg: dict[str, Any] | None = None,
    annotation_jitter_ms: float = 0.0,
    keep_audio: bool = False,
) -> tuple[Trial, dict[str, np.ndarray]]:
    """Simulate + sensorize one trial; deterministic in ``(spec.seed, spec.trial_id)``."""
    sensor_cfg = sensor_cfg or load_sensor_conf("default")
    log, facts, w = simulate(spec)
    rng = np.random.default_rng([spec.seed, spec.trial_id, 1])
    data, waves = sensorize(log, w, spec, sensor_cfg, rng)
    names = {c.name for c in standard_channels()}
    assert set(data) <= names
    snaps = list(facts["snap_times"])
    if annotation_jitter_ms > 0 and snaps:
        jit = np.random.default_rng([spec.seed, spec.trial_id, 2])
        snaps = [float(t + jit.normal(0.0, annotation_jitter_ms * 1e-3)) for t in snaps]
    extra = {k: v for k, v in facts.items() if k not in ("outcome", "snap_times", "jam_kind")}
    extra.update(
        f_peak_scale=spec.f_peak_scale,
        friction_scale=spec.friction_scale,
        misalign_xy_mm=list(spec.misalign_mm),
        sim_snap_times=list(facts["snap_times"]),
        taxonomy=w.part.taxonomy,
        variant_params=spec.variant_params,
        annotation_jitter_ms=float(annotation_jitter_ms),
        timeline=dataclasses.asdict(spec.timeline),
        events={k: [list(e) for e in v] for k, v in dataclasses.asdict(spec.events).items()},
        posture={
            "tcp_offset_m": list(spec.tcp_offset_m),
            "tilt_rad": list(spec.tilt_rad),
            "approach_tilt_rad": list(spec.approach_tilt_rad),
        },
        couplings=dict(spec.nuisance),
        static_ratio=spec.static_ratio,
    )
    if facts["jammed"]:
        # the offset at contact (commanded misalignment plus the arm's posture error) is
        # what the rim and wedging tests judged, not the commanded misalignment alone
        off = facts["contact_lateral_mm"]
        extra["jam_reason"] = (
            f"lateral offset at contact {off:.2f} mm > capture {w.part.capture_mm:.2f} mm"
            if facts["jam_kind"] == "rim"
            else f"wedged in the bore: lateral offset at contact {off:.2f} mm, not centred "
            f"to within the {w.part.clearance_mm:.2f} mm clearance"
        )
    meta = TrialMeta(
        trial_id=spec.trial_id,
        robot=spec.robot,
        part=spec.part,
        role=spec.role,
        speed_mm_s=float(spec.speed_mm_s),
        misalignment_mm=float(math.hypot(*spec.misalign_mm)),
        outcome=facts["outcome"],
        snap_times=snaps,
        annotation_source="sim",
        variant="nominal" if spec.variant == "nominal" else f"hard_negative:{spec.variant}",
        seed=spec.seed,
        extra=extra,
    )
    return Trial(meta, data), (waves if keep_audio else {})
