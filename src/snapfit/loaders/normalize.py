"""Per-channel z-score fitted on the training split only, saved with the model.

Absent channels (null -> NaN, e.g. the 7th joint of a 6-DoF arm) become 0 after
normalisation, i.e. the training mean, so a model always sees finite input.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from snapfit.errors import SnapfitError

MIN_STD = 1e-6  # a constant channel would otherwise divide by zero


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
        std = np.maximum(np.sqrt(var), MIN_STD)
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
