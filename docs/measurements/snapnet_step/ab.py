"""SnapNet's training epoch with and without the one-call step (issue 17 note, s30).

    python docs/measurements/snapnet_step/ab.py DATASET [ROUNDS]

Trains one epoch (8 000 training windows of DATASET's default split, batch 64, one
thread) per variant, the variants alternating for ROUNDS rounds (default 5) so that all
see the same machine state, and prints each one's median windows/s: ``two-stage`` (the
fused encoder kernel + the C head + autograd's backward, as before c5c5c39), ``chunk4``
(``snapnet_head.step_grads`` with its default 4-window chunks) and ``chunk64`` (the step
with the whole batch as one chunk: what the chunking itself is worth).
"""

from __future__ import annotations

import sys

import numpy as np
import torch

import snapfit.models as M
from snapfit.loaders import Protocol, SplitSpec, build_windows, split_trials
from snapfit.loaders import open as open_dataset
from snapfit.models import snapnet_head


def main(path: str, rounds: int) -> None:
    torch.set_num_threads(1)
    ds = open_dataset(path)
    ch, proto = ds.modality_channels("joint_velocity"), Protocol()
    ids = split_trials(ds.trials, SplitSpec())
    train = build_windows(ds, ds.trials.loc[ids["train"]], ch, proto, 0, 8000)
    val = build_windows(ds, ds.trials.loc[ids["val"]], ch, proto, 0, None)
    cfg = M.TrainConfig(epochs=1, patience=1, progress=False, threads=1)
    step_ok = snapnet_head.step_ok
    variants = {"two-stage": None, "chunk4": 4, "chunk64": 64}
    rates: dict[str, list[float]] = {k: [] for k in variants}
    for _ in range(rounds):
        for name, chunk in variants.items():
            if chunk is None:
                snapnet_head.step_ok = lambda module, xb: False
            else:
                snapnet_head.step_ok, snapnet_head.STEP_CHUNK = step_ok, chunk
            hist = M.get("snapnet").fit(train, val, cfg)
            rates[name].append(len(train) / hist[0]["train_s"])
    for name, v in rates.items():
        print(f"{name:10s} median {np.median(v):7.0f} windows/s  runs {[round(x) for x in v]}")


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 5)
