"""The arms track: lateral error at first contact and tool tilt in transport, in the
collection world (Heal-like and FR3-like) and in the bimanual closed loop.

Before the joint friction feed-forward (``sim.impedance``) and the Heal's pedestal and rest
branch (``sim.layout``, ``BimanualWorld.place_arms``) the Heal-like arm reached contact
0.60 mm off sideways in the collection world (tool tilted 20-25 mrad) and tilted 157 mrad
in the loop's transport; these bounds fail on that code."""

from __future__ import annotations

import numpy as np
import pytest
from hydra import compose, initialize_config_module

from snapfit.closedloop.config import trial_cfg
from snapfit.closedloop.trial import run_trial
from snapfit.sim.collect import TrialSpec, simulate


@pytest.mark.parametrize("robot", ["heal", "fr3"])
def test_collection_world_arm_reaches_contact_on_line_and_untilted(robot: str) -> None:
    for speed in (20.0, 100.0):
        log, facts, w = simulate(
            TrialSpec(trial_id=0, robot=robot, part="marker_cap", speed_mm_s=speed)
        )
        x = log.phys[:, 0]
        k = int(np.argmax(x > 0))  # first contact
        tip = log.phys[:, 10:13]
        u = np.asarray(facts["insertion_dir"])
        d = tip[k] - tip[0]
        lateral_mm = np.linalg.norm(d - (d @ u) * u) * 1e3
        z = log.sens[:, w.n_arm_sensors + 6 : w.n_arm_sensors + 9]  # tool axis (world)
        tilt_mrad = np.arccos(np.clip(z[: k + 1] @ z[0], -1.0, 1.0)).max() * 1e3
        assert lateral_mm < 0.25, (robot, speed, lateral_mm)
        assert tilt_mrad < 10.0, (robot, speed, tilt_mrad)


def test_loop_arms_track_in_transport_and_meet_on_line() -> None:
    aligned = ["misalignment_mm=0", "depth_error_mm=0", "tilt_error_mrad=0"]
    with initialize_config_module("snapfit.conf", version_base="1.3"):
        cfg = compose("closedloop", overrides=["controller=impedance", *aligned])
    m = run_trial(trial_cfg(cfg), 0).metrics
    assert m["outcome"] == "success"
    assert m["tilt_transport_mrad"] < 20.0  # was 157 (uncompensated Heal joint friction)
    assert m["lateral_at_contact_mm"] < 0.2
    assert m["tilt_at_contact_mrad"] < 10.0
