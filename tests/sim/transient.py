"""Measured snap transient on the logged 100 Hz joint velocities (shared by the tests)."""

from __future__ import annotations

import numpy as np


def transient_ratio(trial, n_joints: int) -> tuple[float, float]:
    """(peak / noise, peak): peak = max |v - pre-snap linear trend| within 50 ms after the
    first snap; noise = sd of the velocity during the resting pre-roll (0.05-0.25 s)."""
    d = trial.data
    k = int(round(trial.meta.snap_times[0] * 100))
    v = np.stack([d[f"joint_vel_{j}"] for j in range(n_joints)], 1).astype(float)
    noise = v[5:25].std(0)
    tt = np.arange(-10, 0)
    A = np.vstack([tt, np.ones_like(tt)]).T
    coef = np.linalg.lstsq(A, v[k - 10 : k], rcond=None)[0]
    tp = np.arange(0, 6)
    post = v[k : k + 6] - np.vstack([tp, np.ones_like(tp)]).T @ coef
    peak = np.abs(post).max(0)
    j = int(np.argmax(peak / noise))
    return float(peak[j] / noise[j]), float(peak.max())
