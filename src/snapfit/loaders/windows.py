"""Sliding windows over trials, labelled by protocol, as strided views.

A :class:`WindowSet` keeps every trial's samples of the chosen channels in one
contiguous ``data[n_rows, C]`` float32 array and describes each window by the
row where it starts. ``sliding_window_view`` turns that array into a view of all
possible windows, so selecting windows never copies per window; a batch is only
materialised when a model asks for it (``set.batch(idx)``).

Labelling rules (sample index ``s`` = snap onset, window rows ``[a, a+T)``,
``end = a + T - 1``):

* ``segmented`` (the paper's offline protocol): a window is positive when it
  holds the whole transient ``[s - pre, s + transient)``; positive starts are
  taken every ``pos_stride`` rows over all such placements. Negatives are
  windows at least ``guard`` rows clear of every transient, taken every
  ``neg_stride`` rows and then thinned (seeded) to at most ``neg_per_trial``.
  Windows that cut a transient are left out: they are neither clean positives
  nor clean negatives.
* ``streaming``: every window at stride 1. Positive when some onset satisfies
  ``lag_min <= end - s <= lag_max``, i.e. the onset lies in the window's most
  recent ``lag_max`` rows and has been visible for at least ``lag_min`` rows.
* ``causal`` (deployment): the streaming rule for positives (conf/protocol/causal.yaml
  derives ``lag_min`` from the sensor chain's delay and sets ``lag_max`` so that the last
  positive window ends <= 50 ms after the onset). Windows with an onset lag in
  ``[0, lag_min)`` (not visible yet) or ``(lag_max, lag_max + gap]`` (too old to be on
  time; by default every window that still holds the onset) are left out, and with
  ``lead_s`` also those ending up to ``lead`` rows before an onset. Every other
  window of the trial is a negative, taken every ``neg_stride`` rows and thinned to
  ``neg_per_trial``; but a negative whose most recent ``hard`` rows hold a hard-negative
  event (:func:`hard_negative_times`: first contact, release, trajectory
  stop, fracture, every confounder the synthesis drew) is always kept.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd
from numpy.lib.stride_tricks import sliding_window_view

from snapfit.errors import SnapfitError
from snapfit.loaders.config import PROTOCOLS, Protocol  # noqa: F401  (defined there, used here)


def onset_rows(snap_times: Any, rate_hz: float) -> np.ndarray:
    times = [] if snap_times is None else list(snap_times)
    return np.round(np.asarray(times, np.float64) * rate_hz).astype(np.int64)


def hard_negative_times(extra: Any) -> list[float]:
    """Absolute times [s] of the events of a trial that look like a snap and are not one:
    first contact, release, retract, trajectory stop, fracture (``extra`` of the trial
    table, present on synthetic data) and every confounder the scenario drew
    (``extra.events``: bumps, gain switches, regrips, clicks, noise bursts; the first
    number of each entry is its time). Missing keys are skipped (ingested data)."""
    if extra is None or (isinstance(extra, float) and np.isnan(extra)):
        return []
    e = json.loads(extra) if isinstance(extra, str) else dict(extra)
    out = [
        float(e[k])
        for k in ("contact_time", "release_time", "retract_time", "stop_time", "fracture_time")
        if e.get(k) is not None
    ]
    for entries in (e.get("events") or {}).values():
        out += [float(v[0]) for v in entries or () if len(v)]
    return sorted(out)


def _recent(end: np.ndarray, events: np.ndarray | None, rows: int) -> np.ndarray:
    """Windows (by end row) with one of ``events`` among their last ``rows`` rows."""
    out = np.zeros(len(end), bool)
    for h in () if events is None else events:
        out |= (end - h >= 0) & (end - h < rows)
    return out


def _causal(
    n: int,
    onsets: np.ndarray,
    proto: Protocol,
    rate_hz: float,
    rng: np.random.Generator | None,
    hard: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray]:
    T = proto.window
    starts = np.arange(0, n - T + 1, dtype=np.int64)
    end = starts + T - 1
    lo, hi = round(proto.lag_min_s * rate_hz), round(proto.lag_max_s * rate_hz)
    recent = round(proto.hard_s * rate_hz)
    gap = T - 1 - hi if proto.gap_s is None else round(proto.gap_s * rate_hz)
    lead = round(proto.lead_s * rate_hz)
    if hi > T - 1:
        raise SnapfitError(
            f"causal: lag_max_s ({proto.lag_max_s} s = {hi} samples) must lie inside "
            f"the window ({T} samples)"
        )
    pos = np.zeros(len(starts), bool)
    out = np.zeros(len(starts), bool)  # left out: onset about to come, not yet visible, just past
    for s in onsets:
        lag = end - s
        pos |= (lag >= lo) & (lag <= hi)
        out |= ((lag >= -lead) & (lag < lo)) | ((lag > hi) & (lag <= hi + gap))
    out &= ~pos
    neg = ~pos & ~out
    is_hard = _recent(end, hard, recent) & neg
    easy = np.flatnonzero(neg & ~is_hard)[:: proto.neg_stride]
    if proto.neg_per_trial is not None and len(easy) > proto.neg_per_trial:
        rng = rng if rng is not None else np.random.default_rng(0)
        easy = np.sort(rng.choice(easy, proto.neg_per_trial, replace=False))
    keep = np.zeros(len(starts), bool)
    keep[easy] = True
    keep |= pos | is_hard
    return starts[keep], pos[keep].astype(np.int8)


def label_trial(
    n: int,
    onsets: np.ndarray,
    proto: Protocol,
    rate_hz: float,
    rng: np.random.Generator | None = None,
    hard: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Window starts (within the trial) and labels for one trial of ``n`` rows.

    ``hard``: rows of the trial's hard-negative events (used by ``causal`` only)."""
    T = proto.window
    if n < T:
        return np.empty(0, np.int64), np.empty(0, np.int8)
    last = n - T  # last valid start
    if proto.name == "causal":
        return _causal(n, onsets, proto, rate_hz, rng, hard)
    if proto.name == "streaming":
        starts = np.arange(0, last + 1, proto.stride, dtype=np.int64)
        end = starts + T - 1
        lo, hi = round(proto.lag_min_s * rate_hz), round(proto.lag_max_s * rate_hz)
        if hi > T - 1:
            raise SnapfitError(
                f"streaming: lag_max_s ({proto.lag_max_s} s = {hi} samples) must lie inside "
                f"the window ({T} samples)"
            )
        lab = np.zeros(len(starts), np.int8)
        for s in onsets:
            lag = end - s
            lab[(lag >= lo) & (lag <= hi)] = 1
        return starts, lab
    pre, post = round(proto.pre_s * rate_hz), round(proto.transient_s * rate_hz)
    guard = round(proto.guard_s * rate_hz)
    if pre + post > T:
        raise SnapfitError(
            f"segmented: pre_s + transient_s ({pre + post} samples) exceed the window ({T})"
        )
    pos: list[np.ndarray] = []
    clear = np.ones(last + 1, bool)  # starts whose window is clear of every transient
    all_starts = np.arange(last + 1)
    for s in onsets:
        a_min, a_max = max(s + post - T, 0), min(s - pre, last)
        if a_min <= a_max:
            pos.append(np.arange(a_min, a_max + 1, proto.pos_stride))
        # window [a, a+T) overlaps [s - pre - guard, s + post + guard) -> not clear
        clear &= (all_starts + T <= s - pre - guard) | (all_starts >= s + post + guard)
    negs = all_starts[clear][:: proto.neg_stride]
    if proto.neg_per_trial is not None and len(negs) > proto.neg_per_trial:
        rng = rng if rng is not None else np.random.default_rng(0)
        negs = np.sort(rng.choice(negs, proto.neg_per_trial, replace=False))
    p = np.unique(np.concatenate(pos)) if pos else np.empty(0, np.int64)
    starts = np.concatenate([p, negs]).astype(np.int64)
    lab = np.concatenate([np.ones(len(p), np.int8), np.zeros(len(negs), np.int8)])
    order = np.argsort(starts, kind="stable")
    return starts[order], lab[order]


def window_index(
    trials: pd.DataFrame, proto: Protocol, rate_hz: float, seed: int = 0
) -> pd.DataFrame:
    """Windows of the given trials from metadata alone: trial_id, start, label, part.

    No samples are read, so the torch Dataset can index a dataset larger than RAM.
    """
    tids, starts, labels, counts, hards = [], [], [], [], []
    causal = proto.name == "causal"
    extras = trials["extra"] if causal and "extra" in trials else [None] * len(trials)
    for tid, n, snaps, extra in zip(
        trials["trial_id"], trials["n_samples"], trials["snap_times"], extras, strict=True
    ):
        # a generator per trial (only where thinning needs one): windows of a trial do
        # not depend on which other trials are in the split
        rng = np.random.default_rng([seed, int(tid)]) if proto.neg_per_trial else None
        hard = onset_rows(hard_negative_times(extra), rate_hz) if causal else None
        a, lab = label_trial(int(n), onset_rows(snaps, rate_hz), proto, rate_hz, rng, hard)
        hards.append(
            _recent(a + proto.window - 1, hard, round(proto.hard_s * rate_hz)) & (lab == 0)
        )
        starts.append(a)
        labels.append(lab)
        counts.append(len(a))
    counts_a = np.asarray(counts, np.int64)
    tids = np.repeat(trials["trial_id"].to_numpy(np.int64), counts_a)
    parts = np.repeat(trials["part"].to_numpy(object), counts_a)
    return pd.DataFrame(
        {
            "trial_id": tids,
            "start": np.concatenate(starts) if starts else np.empty(0, np.int64),
            "label": np.concatenate(labels) if labels else np.empty(0, np.int8),
            "part": parts,
            # causal: a negative with a hard-negative event in its last hard_s (kept by
            # every thinning); False for the other protocols
            "hard": np.concatenate(hards) if hards else np.empty(0, bool),
        }
    )


@dataclass
class WindowSet:
    """Windows over one split: ``data`` rows of all its trials, window start rows, labels.

    ``x`` is a strided view ``[N_possible, T, C]`` over ``data``; ``windows()``
    selects this set's windows (a copy only of what is asked for).
    """

    data: np.ndarray  # [rows, C] float32, trials concatenated
    starts: np.ndarray  # [N] int64 row of each window's first sample in ``data``
    labels: np.ndarray  # [N] int8
    trial_ids: np.ndarray  # [N] int64
    window: int
    channels: list[str]
    trial_rows: dict[int, tuple[int, int]] = field(default_factory=dict)  # id -> (row0, n)
    trials: pd.DataFrame | None = None  # the metadata of the trials in this set
    # causal: negatives with a hard-negative event in their last hard_s (kept by thinning)
    hard: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.starts)

    @property
    def view(self) -> np.ndarray:
        # sliding_window_view puts the window axis last: [rows-T+1, C, T] -> [.., T, C]
        return sliding_window_view(self.data, self.window, axis=0).transpose(0, 2, 1)

    def batch(self, idx: np.ndarray | slice) -> np.ndarray:
        """Windows ``idx`` as a new float32 array [n, T, C]."""
        return np.ascontiguousarray(self.view[self.starts[idx]])

    def windows(self) -> np.ndarray:
        return self.batch(slice(None))

    @property
    def positives(self) -> int:
        return int(self.labels.sum())

    def with_data(self, data: np.ndarray) -> WindowSet:
        """The same windows over transformed rows (e.g. normalised)."""
        return WindowSet(
            data,
            self.starts,
            self.labels,
            self.trial_ids,
            self.window,
            self.channels,
            self.trial_rows,
            self.trials,
            self.hard,
        )

    def subset(self, keep: np.ndarray) -> WindowSet:
        return WindowSet(
            self.data,
            self.starts[keep],
            self.labels[keep],
            self.trial_ids[keep],
            self.window,
            self.channels,
            self.trial_rows,
            self.trials,
            None if self.hard is None else self.hard[keep],
        )

    def thinned(self, max_windows: int | None, seed: int) -> np.ndarray:
        """Indices of at most ``max_windows`` of these windows (:func:`thin_negatives`);
        all of them when there is no cap or the set is within it."""
        if max_windows is None or len(self) <= max_windows:
            return np.arange(len(self))
        return thin_negatives(self.labels, max_windows, seed, self.hard)

    def trial(self, trial_id: int) -> np.ndarray:
        r0, n = self.trial_rows[int(trial_id)]
        return self.data[r0 : r0 + n]


def read_rows(ds: Any, trial_ids: list[int], channels: list[str]) -> tuple[np.ndarray, dict]:
    """Concatenate the trials' samples of ``channels`` (float32, nulls as NaN)."""
    parts, rows, r0 = [], {}, 0
    for tid in trial_ids:
        _, x, _ = ds.read_arrays(int(tid), channels)
        parts.append(x)
        rows[int(tid)] = (r0, len(x))
        r0 += len(x)
    data = np.concatenate(parts) if parts else np.empty((0, len(channels)), np.float32)
    return data, rows


def build_windows(
    ds: Any,
    trials: pd.DataFrame,
    channels: list[str],
    proto: Protocol,
    seed: int = 0,
    max_windows: int | None = None,
) -> WindowSet:
    """Read the trials once and cut their windows (``max_windows`` thins negatives, seeded)."""
    trials = trials.reset_index(drop=True).sort_values("trial_id")
    ids = [int(t) for t in trials["trial_id"]]
    data, rows = read_rows(ds, ids, channels)
    idx = window_index(trials, proto, ds.sample_rate_hz, seed)
    offset = np.array([rows[int(t)][0] for t in idx["trial_id"]], np.int64)
    ws = WindowSet(
        data,
        idx["start"].to_numpy(np.int64) + offset,
        idx["label"].to_numpy(np.int8),
        idx["trial_id"].to_numpy(np.int64),
        proto.window,
        list(channels),
        rows,
        trials,
        idx["hard"].to_numpy(bool),
    )
    if max_windows is not None and len(ws) > max_windows:
        ws = ws.subset(ws.thinned(max_windows, seed))
    return ws


def thin_negatives(
    labels: np.ndarray, max_windows: int, seed: int, hard: np.ndarray | None = None
) -> np.ndarray:
    """Indices of at most ``max_windows`` windows: every positive and a seeded sample of
    negatives; should positives exceed half the cap, they are sampled down to half so
    that both classes remain. ``hard`` negatives (causal) are kept before the sample is
    drawn from the others (they alone may take the negatives' share of the cap)."""
    pos = np.flatnonzero(labels == 1)
    hard = np.zeros(len(labels), bool) if hard is None else np.asarray(hard, bool)
    neg = np.flatnonzero((labels == 0) & ~hard)
    must = np.flatnonzero((labels == 0) & hard)
    rng = np.random.default_rng([seed, 7])
    if len(pos) > max_windows // 2 and len(neg) + len(must) > 0:
        pos = np.sort(rng.choice(pos, max_windows // 2, replace=False))
    n_neg = max(max_windows - len(pos), 0)
    if len(must) > n_neg:
        must = np.sort(rng.choice(must, n_neg, replace=False))
    keep_neg = rng.choice(neg, min(n_neg - len(must), len(neg)), replace=False)
    return np.sort(np.concatenate([pos, must, keep_neg]))
