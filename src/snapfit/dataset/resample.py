"""Irregular sensor streams -> the dataset's 100 Hz grid, without inventing data.

Per stream (and per channel where channels drop out separately):
1. samples are sorted by time; consecutive samples further apart than
   ``max_gap_s`` split the stream into segments, and no value is produced
   between segments (those grid points are null and reported as gaps);
2. a stream much faster than the grid is anti-alias filtered before it is
   sampled: linear interpolation onto a uniform fine grid at an integer
   multiple of 100 Hz (removing timestamp jitter), a zero-phase Butterworth
   low-pass below the grid's Nyquist frequency (``sosfiltfilt``: offline
   ingest can look ahead, so the filter adds no delay that would shift snap
   onsets; ``phase=causal`` uses the one-pass filter instead), then the grid
   points, which lie on the fine grid;
3. a stream at or below the grid rate is linearly interpolated within segments.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal

from snapfit.dataset.schema import SAMPLE_RATE_HZ


@dataclass(frozen=True)
class ResampleConfig:
    max_gap_s: float = 0.05  # longest hole bridged by interpolation
    cutoff_hz: float = 40.0  # anti-alias low-pass corner (grid Nyquist is 50 Hz)
    order: int = 8  # Butterworth order (applied twice by filtfilt)
    decimate_above: float = 1.5  # x grid rate: faster streams are filtered first
    # zero: sosfiltfilt, no delay but slightly acausal (pre-ringing of ~1-2 grid samples
    # before a step); causal: sosfilt, what a live 100 Hz pipeline sees, with the
    # filter's group delay (~20 ms at 40 Hz / order 8) between signals and labels
    phase: str = "zero"


def native_rate(t: np.ndarray) -> float:
    """Median message rate in Hz (robust to jitter and dropped messages)."""
    dt = np.diff(np.sort(t))
    dt = dt[dt > 0]
    return float(1.0 / np.median(dt)) if len(dt) else 0.0


def _segments(t: np.ndarray, max_gap_s: float) -> list[slice]:
    cuts = np.flatnonzero(np.diff(t) > max_gap_s) + 1
    edges = [0, *cuts.tolist(), len(t)]
    return [slice(a, b) for a, b in zip(edges[:-1], edges[1:], strict=True) if b - a >= 2]


def _lowpass(x: np.ndarray, fs: float, cfg: ResampleConfig) -> np.ndarray:
    sos = signal.butter(cfg.order, cfg.cutoff_hz, fs=fs, output="sos")
    # scipy's default pad length; short segments get what they have
    if cfg.phase == "causal":
        # start in the steady state of the first sample, not from zero
        zi = signal.sosfilt_zi(sos) * x[0]
        return signal.sosfilt(sos, x, axis=0, zi=zi)[0]
    if cfg.phase != "zero":
        raise ValueError(f"resample.phase must be zero or causal, got {cfg.phase!r}")
    padlen = min(3 * (2 * len(sos) + 1), len(x) - 1)
    return signal.sosfiltfilt(sos, x, axis=0, padlen=padlen)


def resample_column(
    t: np.ndarray, x: np.ndarray, grid: np.ndarray, cfg: ResampleConfig, rate: float | None = None
) -> np.ndarray:
    """One channel onto ``grid`` (uniform, SAMPLE_RATE_HZ); NaN where no data may be given.

    ``t`` and ``x`` are sorted, finite samples; ``rate`` the stream's native rate.
    """
    out = np.full(len(grid), np.nan)
    if len(t) < 2:
        return out
    rate = native_rate(t) if rate is None else rate
    eps = 1e-9
    for seg in _segments(t, cfg.max_gap_s):
        ts, xs = t[seg], x[seg]
        inside = (grid >= ts[0] - eps) & (grid <= ts[-1] + eps)
        if not inside.any():
            continue
        if rate > cfg.decimate_above * SAMPLE_RATE_HZ:
            m = max(2, int(np.ceil(rate / SAMPLE_RATE_HZ - 0.05)))
            fs = m * SAMPLE_RATE_HZ
            # fine grid aligned with the output grid, so output points are fine points
            j0 = int(np.ceil((ts[0] - grid[0]) * fs - 1e-6))
            j1 = int(np.floor((ts[-1] - grid[0]) * fs + 1e-6))
            if j1 - j0 < 2:
                continue
            fine = grid[0] + np.arange(j0, j1 + 1) / fs
            xf = _lowpass(np.interp(fine, ts, xs), fs, cfg)
            out[inside] = np.interp(grid[inside], fine, xf)
        else:
            out[inside] = np.interp(grid[inside], ts, xs)
    return out


def resample_stream(
    t: np.ndarray, x: np.ndarray, grid: np.ndarray, cfg: ResampleConfig
) -> tuple[np.ndarray, float]:
    """All columns of one stream onto ``grid``; returns (values[n, k] with NaN, native rate).

    Messages are sorted and de-duplicated; a column's NaN samples (a joint the
    message lacked) are dropped for that column only.
    """
    order = np.argsort(t, kind="stable")
    t, x = t[order], x[order]
    keep = np.concatenate([[True], np.diff(t) > 0]) if len(t) else np.zeros(0, bool)
    t, x = t[keep], x[keep]
    rate = native_rate(t)
    out = np.full((len(grid), x.shape[1]), np.nan)
    finite = np.isfinite(x)
    if finite.all():
        for k in range(x.shape[1]):
            out[:, k] = resample_column(t, x[:, k], grid, cfg, rate)
        return out, rate
    for k in range(x.shape[1]):
        ok = finite[:, k]
        out[:, k] = resample_column(t[ok], x[ok, k], grid, cfg, rate)
    return out, rate


def null_runs(values: np.ndarray, grid: np.ndarray) -> list[list[float]]:
    """[[t_first, t_last], ...] of grid runs where every column is NaN (the stream's gaps;
    a channel that is never there, such as a 6-DoF arm's 7th joint, is not a gap)."""
    bad = ~np.isfinite(values).any(axis=1) if values.ndim == 2 else ~np.isfinite(values)
    if not bad.any():
        return []
    edges = np.diff(np.concatenate([[0], bad.astype(np.int8), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    return [
        [round(float(grid[a]), 6), round(float(grid[b]), 6)]
        for a, b in zip(starts, stops, strict=True)
    ]


def grid_for(start: float, stop: float) -> np.ndarray:
    """The 100 Hz grid from ``start`` covering ``stop`` (within 1 us)."""
    n = int(np.floor((stop - start) * SAMPLE_RATE_HZ + 1e-6)) + 1
    return start + np.arange(max(n, 0)) / SAMPLE_RATE_HZ
