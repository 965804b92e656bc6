"""Measured snap transient on the logged 100 Hz joint velocities (shared by the tests).

"The snap" is the snap-through: the moment the latch has passed its catch
(``extra.snap_through_end_times``; the label ``snap_times`` is the earlier onset, where
the force starts to drop). The arm's velocity transient follows the snap-through.
"""

from __future__ import annotations

import numpy as np


def transient_ratio(trial, n_joints: int, window_s: float = 0.05) -> tuple[float, float]:
    """(peak / noise, peak) of the first snap.

    peak: max over joints of |v - pre-snap linear trend| within ``window_s`` after the
    snap-through (trend fitted on the 100 ms before the onset label, extrapolated);
    noise: sd of the velocity during the resting pre-roll (0.05-0.25 s).
    """
    d = trial.data
    k0 = int(round(trial.meta.snap_times[0] * 100))
    k = int(round(trial.meta.extra["snap_through_end_times"][0] * 100))
    v = np.stack([d[f"joint_vel_{j}"] for j in range(n_joints)], 1).astype(float)
    noise = v[5:25].std(0)
    tt = np.arange(-10, 0)
    coef = np.linalg.lstsq(np.vstack([tt, np.ones_like(tt)]).T, v[k0 - 10 : k0], rcond=None)[0]
    n = int(round(window_s * 100)) + 1
    tp = np.arange(k - k0, k - k0 + n)
    post = v[k : k + n] - np.vstack([tp, np.ones_like(tp)]).T @ coef
    peak = np.abs(post).max(0)
    j = int(np.argmax(peak / noise))
    return float(peak[j] / noise[j]), float(peak.max())
