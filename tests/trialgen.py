"""A tiny trial generator FOR TESTS ONLY — not the physics synthesiser.

It draws noise plus a hand-made damped transient at a random snap time so
that store/reader/validator/model tests have data with a learnable event.
"""

from __future__ import annotations

import numpy as np

from snapfit.dataset.schema import Channel, Trial, TrialMeta, standard_channels

PARTS = ("marker_cap", "usb_c", "lens_frame")


def fixture_trial(trial_id: int, seed: int = 0, n: int | None = None, robot: str = "fr3") -> Trial:
    rng = np.random.default_rng([seed, trial_id])
    n = n or int(rng.integers(150, 260))
    part = PARTS[trial_id % len(PARTS)]
    snap = float(rng.uniform(0.4, 0.8) * n) / 100.0
    k = np.arange(n)
    pulse = np.where(k >= snap * 100, np.exp(-(k - snap * 100) / 3.0), 0.0) * np.sin(k - snap * 100)
    n_joints = 7 if robot == "fr3" else 6
    data: dict[str, np.ndarray] = {}
    for ch in standard_channels():
        j = int(ch.name.rsplit("_", 1)[1]) if ch.name.startswith("joint_") else 0
        if ch.name.startswith("joint_") and j >= n_joints:
            continue  # absent joint -> null
        gain = {"joint_velocity": 0.05, "joint_effort": 0.5, "load_axial": 3.0}.get(
            ch.modality, 0.2
        )
        data[ch.name] = (rng.normal(0, 0.01, n) + gain * pulse * (1 + 0.1 * j)).astype(np.float32)
    meta = TrialMeta(
        trial_id=trial_id,
        robot=robot,
        part=part,
        speed_mm_s=float(rng.uniform(20, 100)),
        outcome="success" if trial_id % 5 else "jam",
        snap_times=[snap] if trial_id % 5 else [],
        seed=seed,
    )
    return Trial(meta, data)


def fixture_trials(n: int = 12, seed: int = 0, start: int = 0, robot: str = "fr3") -> list[Trial]:
    return [fixture_trial(i, seed, robot=robot) for i in range(start, start + n)]


def channels() -> list[Channel]:
    return standard_channels()
