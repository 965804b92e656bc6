"""The z-score's sibling floor (loaders/normalize.py): a joint that only carried encoder
noise in training must not turn the closed loop's holding-arm motion into huge z."""

from __future__ import annotations

import numpy as np

from snapfit.loaders.normalize import REL_STD_FLOOR, Normalizer


def test_noise_only_joint_is_scaled_like_its_siblings() -> None:
    rng = np.random.default_rng(0)
    n = 2000
    moving = rng.normal(0.0, 0.04, (n, 2))  # joints 1 and 3 of a planar insertion
    quiet = rng.normal(0.0, 1e-4, (n, 1))  # joint 6: encoder noise only
    rows = np.concatenate([moving, quiet], 1)
    names = ["joint_vel_1", "joint_vel_3", "joint_vel_6"]
    norm = Normalizer.fit(rows, names)
    assert np.isclose(norm.std[2], REL_STD_FLOOR * norm.std[:2].max(), rtol=1e-6)
    assert np.allclose(norm.std[:2], rows[:, :2].std(0), rtol=1e-4)
    # 1 mrad/s of real motion on the quiet joint: z ~ 0.5, not ~10
    assert abs(norm(np.array([0.0, 0.0, 1e-3]))[2]) < 1.0
    # a channel without siblings keeps its own std
    alone = Normalizer.fit(np.concatenate([moving[:, :1], quiet], 1), ["joint_vel_1", "load_axial"])
    assert np.isclose(alone.std[1], quiet.std(), rtol=1e-4)
