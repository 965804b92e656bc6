"""StreamingDetector: one 100 Hz sample at a time -> probability, event, latency.

Probabilities equal the batch model's on the window of the last T samples
(SnapNet advances running conv/GRU states exactly; other models re-score the
buffered window). Events use the same rule as ``metrics.detect_events``:
p >= threshold, gate open, and at least ``refractory_s`` since the last event.
The paper recommends gating detection to the final approach: pass ``gate`` as a
callable ``gate(t_s, sample) -> bool`` or give ``gate_open`` per step.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from snapfit.errors import SnapfitError
from snapfit.models.base import Detector
from snapfit.models.scores import (  # noqa: F401  (re-exported: their old home)
    stream_probabilities,
    trial_probabilities,
    window_probabilities,
)


@dataclass(frozen=True)
class StepResult:
    p: float  # NaN until T samples have been seen
    event: bool
    latency_s: float  # wall time this step took
    t_s: float  # stream time of this sample (steps / rate)


class StreamingDetector:
    def __init__(
        self,
        detector: Detector,
        refractory_s: float = 1.0,
        gate: Callable[[float, np.ndarray], bool] | None = None,
        threshold: float | None = None,
        rate_hz: float = 100.0,
    ) -> None:
        if detector.normalizer is None:
            raise SnapfitError("StreamingDetector needs a fitted or loaded detector")
        self.detector = detector
        self.threshold = detector.threshold if threshold is None else float(threshold)
        self.refractory_s = float(refractory_s)
        self.gate = gate
        self.rate_hz = float(rate_hz)
        self._norm = detector.normalizer
        self._core = detector.streamer()
        self.reset()

    @property
    def channels(self) -> list[str]:
        return self.detector.channels

    def reset(self) -> None:
        self._core.reset()
        self.steps = 0
        self._last_event = -math.inf
        self.latencies: list[float] = []

    def step(self, sample: np.ndarray, gate_open: bool | None = None) -> StepResult:
        t0 = time.perf_counter()
        x = np.asarray(sample, np.float32)
        if x.shape != (len(self.channels),):
            raise SnapfitError(
                f"StreamingDetector expects one sample of {len(self.channels)} channels "
                f"{self.channels}, got shape {list(x.shape)}"
            )
        t = self.steps / self.rate_hz
        self.steps += 1
        p = self._core.push(self._norm(x))
        is_open = gate_open
        if is_open is None:
            is_open = True if self.gate is None else bool(self.gate(t, x))
        event = (
            p >= self.threshold  # NaN compares False
            and is_open
            and (self.steps - 1) - self._last_event >= self.refractory_s * self.rate_hz - 1e-9
        )
        if event:
            self._last_event = self.steps - 1
        dt = time.perf_counter() - t0
        self.latencies.append(dt)
        return StepResult(p, bool(event), dt, t)

    def run(self, samples: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Feed ``samples[n, C]`` from a reset state; (p[n], event rows)."""
        self.reset()
        out = [self.step(s) for s in np.asarray(samples)]
        p = np.array([o.p for o in out])
        return p, np.flatnonzero([o.event for o in out])
