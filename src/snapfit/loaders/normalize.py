"""Per-channel z-score fitted on the training split only, saved with the model.

Absent channels (null -> NaN, e.g. the 7th joint of a 6-DoF arm) become 0 after
normalisation, i.e. the training mean, so a model always sees finite input.

Std floor within a quantity: channels named ``<stem>_<k>`` (``joint_vel_0..6``,
``fsr_0..1`` ...) measure one quantity in one unit. A channel whose training std is
below ``REL_STD_FLOOR`` of its most active sibling's carries only sensor noise in the
training data (e.g. the FR3's joints 0, 2, 4, 6 in the dataset's planar insertion:
std ~1e-4 rad/s = the encoder's velocity noise after decimation, vs 0.02-0.1 rad/s on
joints 1, 3, 5). Scaled to unit variance, its noise would weigh as much as the signal,
and any real motion on that joint at deployment (a different posture: the closed loop's
holding arm) would be amplified 20-300x relative to its siblings (measured: |z| up to
400). So its std is floored at ``REL_STD_FLOOR`` x the largest sibling std: it is scaled
like a small but real component of the same quantity. Channels without siblings keep
their own std (only ``MIN_STD`` applies).
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from snapfit.errors import SnapfitError

MIN_STD = 1e-6  # a constant channel would otherwise divide by zero
REL_STD_FLOOR = 0.05  # of the largest std among channels of the same quantity (see above)


def channel_stem(name: str) -> str:
    """``joint_vel_3`` -> ``joint_vel``: channels that share a stem share a unit."""
    return re.sub(r"_\d+$", "", name)


def sibling_floor(std: np.ndarray, channels: list[str]) -> np.ndarray:
    """Per channel: REL_STD_FLOOR x the largest finite std among its siblings (0 alone)."""
    stems = [channel_stem(c) for c in channels]
    floor = np.zeros(len(channels))
    for stem in set(stems):
        idx = [i for i, s in enumerate(stems) if s == stem]
        if len(idx) > 1:
            floor[idx] = REL_STD_FLOOR * float(np.max(std[idx]))
    return floor


@dataclass
class Normalizer:
    channels: list[str]
    mean: np.ndarray  # [C] float32
    std: np.ndarray  # [C] float32

    @classmethod
    def fit(cls, rows: np.ndarray, channels: list[str]) -> Normalizer:
        """Fit on the rows of the training trials (each sample counted once, not per window)."""
        rows = np.asarray(rows, np.float64)
        with np.errstate(invalid="ignore"):
            finite = np.isfinite(rows)
            n = finite.sum(0)
            mean = np.where(n > 0, np.nansum(rows, 0) / np.maximum(n, 1), 0.0)
            var = np.where(n > 0, np.nansum((rows - mean) ** 2, 0) / np.maximum(n, 1), 1.0)
        std = np.sqrt(var)
        std = np.maximum(np.maximum(std, sibling_floor(std, list(channels))), MIN_STD)
        return cls(list(channels), mean.astype(np.float32), std.astype(np.float32))

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """Normalise [..., C] -> float32 copy with NaN -> 0."""
        z = (np.asarray(x, np.float32) - self.mean) / self.std
        return np.nan_to_num(z, nan=0.0, posinf=0.0, neginf=0.0).astype(np.float32, copy=False)

    def to_dict(self) -> dict:
        return {
            "channels": self.channels,
            "mean": [float(v) for v in self.mean],
            "std": [float(v) for v in self.std],
        }

    @classmethod
    def from_dict(cls, d: dict) -> Normalizer:
        return cls(
            list(d["channels"]), np.asarray(d["mean"], np.float32), np.asarray(d["std"], np.float32)
        )

    def save(self, path: Path) -> None:
        path.write_text(json.dumps(self.to_dict(), indent=1))

    @classmethod
    def load(cls, path: Path) -> Normalizer:
        try:
            return cls.from_dict(json.loads(path.read_text()))
        except (OSError, KeyError, ValueError) as e:
            raise SnapfitError(f"unreadable normalisation stats ({e})", path) from None
