"""What a SnapNet stream costs against scoring its windows one by one (s32).

    python docs/measurements/shared_rows/cost.py [ROUNDS]

A random SnapNet of the authors' size (7 joints, T = 50), one thread, a 450-row
recording (401 stride-1 windows): ``SnapNet._proba_rows`` (the conv and the input
projection once per row, the kernel's recurrence per window) against the generic
``Detector._proba_rows`` (every window through the batch model), alternating, 5 calls
each per round; prints the largest difference and each round's times and ratio. The
ratio sets ``snapnet.STREAM_SHARE``.
"""

from __future__ import annotations

import sys
import time

import numpy as np
import torch

import snapfit.models as M
from snapfit.loaders.normalize import Normalizer
from snapfit.models.base import Detector


def main(rounds: int) -> None:
    torch.set_num_threads(1)
    torch.manual_seed(0)
    det = M.get("snapnet")
    det.channels, det.window = [f"joint_vel_{j}" for j in range(7)], 50
    det.normalizer = Normalizer(det.channels, np.zeros(7, np.float32), np.ones(7, np.float32))
    det.module = det.build().eval()
    z = np.random.default_rng(0).normal(0, 1, (450, 7)).astype(np.float32)
    z[200:210] += 3.0
    a, b = det._proba_rows(z), Detector._proba_rows(det, z)
    print(f"{len(a)} windows, largest difference {np.abs(a - b).max():.1e}")
    for _ in range(rounds):
        t = time.perf_counter()
        for _ in range(5):
            det._proba_rows(z)
        shared = (time.perf_counter() - t) / 5
        t = time.perf_counter()
        for _ in range(5):
            Detector._proba_rows(det, z)
        single = (time.perf_counter() - t) / 5
        print(
            f"  shared rows {shared * 1e3:.1f} ms, window by window {single * 1e3:.1f} ms,"
            f" ratio {shared / single:.3f}"
        )


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
