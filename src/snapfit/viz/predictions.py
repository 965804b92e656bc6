"""A detector's streaming output over a trial, beside the ground truth.

The detector is replayed sample by sample through ``snapfit.models.StreamingDetector``
exactly as the closed loop would run it (100 Hz, causal), not by offline windows,
so what the viewer shows is what the robot would have seen.

Entities:

    /detector/p                      Scalars: p(snap) per sample (from the first full window)
    /detector/threshold              the calibrated threshold as a horizontal line
    /detector/detections             SeriesPoints at each detection event (value = p)
    /detector/snap_onset/<k>         ground-truth onset markers from 0 to 1
    /events/detector                 TextLog at each detection, with latency to the onset
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import rerun as rr

from snapfit.dataset.schema import TrialMeta
from snapfit.errors import SnapfitError
from snapfit.viz.rrd import time_column
from snapfit.viz.trials import SNAP_COLOR, column_values, log_scalars, log_vertical_markers

P_COLOR = (40, 110, 230)
THRESHOLD_COLOR = (150, 150, 150)
DETECTION_COLOR = (250, 160, 0)


@dataclass
class Prediction:
    t: np.ndarray  # [n] sample times
    p: np.ndarray  # [n] probability, NaN until the detector has a full window
    event_times: list[float]  # detection events
    threshold: float


def load_detector(checkpoint: str | Path) -> Any:
    """The model zoo's detector from a checkpoint directory (one clear error if unusable)."""
    try:
        from snapfit.models import load
    except ImportError as e:
        raise SnapfitError(
            f"cannot load detectors: snapfit.models.load is unavailable ({e})"
        ) from None
    path = Path(checkpoint)
    if not path.is_dir():
        raise SnapfitError("checkpoint directory not found", path)
    return load(path)


def stream_detector(detector: Any, t: np.ndarray, table: pa.Table) -> Prediction:
    """Feed the trial's samples one at a time to a StreamingDetector."""
    from snapfit.models import StreamingDetector

    names = list(detector.channels)
    missing = [c for c in names if c not in table.column_names]
    if missing:
        raise SnapfitError(f"the detector needs channels the dataset lacks: {missing}")
    x = np.stack([column_values(table, c) for c in names], axis=1).astype(np.float32)
    streaming = StreamingDetector(detector)
    # run() = step() per sample from a reset state; p is NaN until a full window
    p, event_rows = streaming.run(x)
    events = [float(t[i]) for i in event_rows]
    return Prediction(
        t=t, p=np.asarray(p, float), event_times=events, threshold=float(streaming.threshold)
    )


def latency_text(ts: float, snaps: list[float]) -> str:
    if not snaps:
        return "no ground-truth onset in this trial (false alarm)"
    nearest = min(snaps, key=lambda s: abs(ts - s))
    return f"{(ts - nearest) * 1000:+.0f} ms vs onset at {nearest:.3f} s"


def log_prediction(rec: rr.RecordingStream, pred: Prediction, meta: TrialMeta) -> None:
    log_scalars(rec, "detector/p", pred.t, pred.p, "p(snap)", P_COLOR)
    rec.log(
        "detector/threshold",
        rr.SeriesLines(names=f"threshold {pred.threshold:.2f}", colors=THRESHOLD_COLOR),
        static=True,
    )
    ends = [float(pred.t[0]), float(pred.t[-1])]
    rec.send_columns(
        "detector/threshold",
        indexes=[time_column(ends)],
        columns=rr.Scalars.columns(scalars=[pred.threshold, pred.threshold]),
    )
    log_vertical_markers(
        rec, "detector/snap_onset", meta.snap_times, 0.0, 1.0, "ground-truth onset", SNAP_COLOR
    )
    if not pred.event_times:
        return
    idx = np.searchsorted(pred.t, pred.event_times)
    rec.log(
        "detector/detections",
        rr.SeriesPoints(
            names="detection", colors=DETECTION_COLOR, markers="diamond", marker_sizes=6.0
        ),
        static=True,
    )
    rec.send_columns(
        "detector/detections",
        indexes=[time_column(pred.event_times)],
        columns=rr.Scalars.columns(scalars=np.nan_to_num(pred.p[idx], nan=pred.threshold)),
    )
    texts = [
        f"detection (p={pred.p[i]:.2f} >= {pred.threshold:.2f}), "
        f"{latency_text(ts, meta.snap_times)}"
        for i, ts in zip(idx, pred.event_times, strict=True)
    ]
    rec.send_columns(
        "events/detector",
        indexes=[time_column(pred.event_times)],
        columns=rr.TextLog.columns(text=texts, level=["WARN"] * len(texts)),
    )
