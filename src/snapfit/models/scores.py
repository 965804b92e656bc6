"""A fitted detector's probabilities over whole trials, computed once per trial.

``stream_probabilities`` is what the StreamingDetector emits for a trial, computed in
batches; ``trial_probabilities`` keeps it per trial for as long as the detector's
parameters stand (``Detector.fit`` clears ``trial_scores``), and
``window_probabilities`` reads a window set's probabilities off those streams. The
detector is typed ``Any``: ``models/base.py`` imports this module, not the reverse.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable
from typing import Any

import numpy as np

from snapfit.loaders.windows import WindowSet
from snapfit.models.config import TrainConfig


def stream_probabilities(
    det: Any, x: np.ndarray, batch: int = TrainConfig.eval_batch
) -> np.ndarray:
    """p[n] for a trial's raw rows as the StreamingDetector would emit it (NaN for the
    first T-1 rows), computed in batches: the streaming == batch equivalence is tested."""
    return normed_stream(det, det.normalizer(x), batch)


def normed_stream(det: Any, z: np.ndarray, batch: int = TrainConfig.eval_batch) -> np.ndarray:
    """:func:`stream_probabilities` of rows already normalised."""
    p = np.full(len(z), np.nan)
    if len(z) >= det.window:
        p[det.window - 1 :] = det._proba_rows(z, batch)
    return p


def trial_probabilities(det: Any, ws: WindowSet, trial_id: int) -> np.ndarray:
    """:func:`stream_probabilities` of one trial of raw ``ws``, streamed once per fitted
    detector: a job scores its validation trials for the threshold and the operating
    point, and its test trials for the window metrics, the events and the verifier."""
    key = (id(ws.data), int(trial_id))
    hit = det.trial_scores.get(key)
    # a weak reference: the cache does not keep a set's rows alive, and a freed array
    # whose id is reused by another reads as a miss (the dead reference is not it)
    if hit is None or hit[0]() is not ws.data:
        p = stream_probabilities(det, ws.trial(trial_id))
        hit = det.trial_scores[key] = (weakref.ref(ws.data), p)
    return hit[1]


def window_probabilities(det: Any, ws: WindowSet) -> np.ndarray:
    """p of each window of raw ``ws``, read off its trials' streams: a window is the
    stream's window ending at its last row (the same rows, normalised the same way).
    A set without trial rows is scored window by window."""
    if not ws.trial_rows or len(ws) == 0:
        return det.predict_set(ws)
    return read_off(ws, lambda tid: trial_probabilities(det, ws, tid))


def read_off(ws: WindowSet, stream: Callable[[int], np.ndarray]) -> np.ndarray:
    """p of each window of ``ws`` (which has trial rows) from ``stream(trial_id)``, one
    p per row of that trial: a window's is the stream's at its last row."""
    p = np.empty(len(ws))
    order = np.argsort(ws.trial_ids, kind="stable")
    tids, first = np.unique(ws.trial_ids[order], return_index=True)
    for tid, sel in zip(tids, np.split(order, first[1:]), strict=True):
        r0, _ = ws.trial_rows[int(tid)]
        p[sel] = stream(int(tid))[ws.starts[sel] - r0 + ws.window - 1]
    return p


def stream_windows(ws: WindowSet) -> int:
    """How many windows the streams of the trials ``ws`` draws from hold (every
    stride-1 window of each)."""
    rows = (ws.trial_rows[int(t)][1] for t in np.unique(ws.trial_ids))
    return sum(max(n - ws.window + 1, 0) for n in rows)
