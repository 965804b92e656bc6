"""Window metrics and per-trial event metrics (reused by the bench and the closed loop)."""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from sklearn.metrics import average_precision_score, roc_auc_score


def window_metrics(y: np.ndarray, p: np.ndarray, threshold: float) -> dict:
    """accuracy, precision, recall, F1, confusion counts at ``p >= threshold``, AUROC/AUPRC."""
    y = np.asarray(y).astype(bool)
    p = np.asarray(p, np.float64)
    pred = p >= threshold
    tp = int((pred & y).sum())
    tn = int((~pred & ~y).sum())
    fp = int((pred & ~y).sum())
    fn = int((~pred & y).sum())
    n = max(len(y), 1)
    prec = tp / (tp + fp) if tp + fp else 0.0
    rec = tp / (tp + fn) if tp + fn else 0.0
    f1 = 2 * prec * rec / (prec + rec) if prec + rec else 0.0
    both = 0 < y.sum() < len(y)
    return {
        "accuracy": (tp + tn) / n,
        "precision": prec,
        "recall": rec,
        "f1": f1,
        "tp": tp,
        "tn": tn,
        "fp": fp,
        "fn": fn,
        "n": int(len(y)),
        "positives": int(y.sum()),
        "threshold": float(threshold),
        "auroc": float(roc_auc_score(y, p)) if both else None,
        "auprc": float(average_precision_score(y, p)) if both else None,
    }


def detect_events(
    p: np.ndarray,
    threshold: float,
    rate_hz: float,
    refractory_s: float,
    gate: np.ndarray | None = None,
) -> np.ndarray:
    """Rows where an event fires: p >= threshold (NaN never fires), the gate open, and at
    least ``refractory_s`` since the previous event. Same rule as StreamingDetector."""
    p = np.asarray(p, np.float64)
    hits = np.flatnonzero(np.nan_to_num(p, nan=-1.0) >= threshold)
    if gate is not None:
        hits = hits[np.asarray(gate, bool)[hits]]
    out: list[int] = []
    gap = refractory_s * rate_hz
    for i in hits:
        if not out or i - out[-1] >= gap - 1e-9:
            out.append(int(i))
    return np.asarray(out, np.int64)


@dataclass
class TrialEvents:
    trial_id: int
    part: str
    onsets_s: list[float]
    duration_s: float
    events_s: list[float]


def match_events(
    onsets: list[float], events: list[float], tolerance_s: float, early_s: float = 0.0
) -> tuple[dict[int, int], set[int]]:
    """One-to-one matching of detections to onsets: ``({onset index: event index}, indices
    of unmatched events that lie in some onset's window)``.

    An event may match an onset when it lies in ``[onset - early, onset + tolerance]``;
    candidate pairs are taken nearest first (``|event - onset|``, ties to the earlier
    onset), and each onset and each event is used at most once, so one detection is never
    credited to two latches of a multi-latch part."""
    pairs = sorted(
        (abs(e - s), i, k)
        for i, s in enumerate(onsets)
        for k, e in enumerate(events)
        if s - early_s <= e <= s + tolerance_s
    )
    match: dict[int, int] = {}
    used: set[int] = set()
    for _, i, k in pairs:
        if i not in match and k not in used:
            match[i] = k
            used.add(k)
    near = {k for _, _, k in pairs} - used
    return match, near


def event_metrics(trials: Iterable[TrialEvents], tolerance_s: float, early_s: float = 0.0) -> dict:
    """Per trial: each onset is detected by at most one event in [onset - early,
    onset + tolerance] and each event detects at most one onset (:func:`match_events`,
    nearest first); latency is that event's time minus the label onset. Events matched to
    no onset are false alarms (per minute of recording), except repeats inside an onset's
    window (``duplicates``). Per part: "detected/total" counts of snap-bearing trials, as
    the paper's "14/15" table (a trial counts as detected when all of its onsets are),
    and the same per latch (``latch_rate``) for parts with several latches.

    ``first_snap`` is what an event-triggered controller acts on: per snap-bearing trial,
    the first event in [first onset - early, first onset + tolerance], its latency from
    the first onset. Per-latch recall cannot reach it where latches engage closer than
    the refractory time (two-latch parts of the catalog: 19-160 ms apart, refractory 1 s)
    or closer than a causal detector's own delay."""
    per_trial, parts = [], {}
    first_lat: list[float] = []
    n_first = 0
    n_on = n_det = n_fa = n_dup = 0
    lat: list[float] = []
    total_s = 0.0
    clean_neg = n_neg = 0
    for tr in trials:
        ev = sorted(tr.events_s)
        match, near = match_events(list(tr.onsets_s), ev, tolerance_s, early_s)
        lats = [(ev[match[i]] - s) * 1000.0 for i, s in enumerate(tr.onsets_s) if i in match]
        det_all = len(match) == len(tr.onsets_s)
        used = set(match.values()) | near
        fa = len(ev) - len(used)
        n_on += len(tr.onsets_s)
        n_det += len(lats)
        n_fa += fa
        n_dup += len(near)
        lat += lats
        total_s += tr.duration_s
        if tr.onsets_s:
            s0 = min(tr.onsets_s)
            hit = [e for e in ev if s0 - early_s <= e <= s0 + tolerance_s]
            n_first += 1
            if hit:
                first_lat.append((hit[0] - s0) * 1000.0)
            c = parts.setdefault(
                tr.part, {"detected": 0, "trials": 0, "latches": 0, "latches_detected": 0}
            )
            c["trials"] += 1
            c["detected"] += int(det_all)
            c["latches"] += len(tr.onsets_s)
            c["latches_detected"] += len(lats)
        else:
            n_neg += 1
            clean_neg += int(len(ev) == 0)
        per_trial.append(
            {
                "trial_id": tr.trial_id,
                "part": tr.part,
                "onsets": len(tr.onsets_s),
                "detected": len(lats),
                "latency_ms": lats,
                "false_alarms": fa,
                "duplicates": len(near),
            }
        )
    for c in parts.values():
        c["rate"] = f"{c['detected']}/{c['trials']}"
        c["latch_rate"] = f"{c['latches_detected']}/{c['latches']}"
    snap_trials = sum(c["trials"] for c in parts.values())
    det_trials = sum(c["detected"] for c in parts.values())
    return {
        "tolerance_s": tolerance_s,
        "latency_from": "label onset",
        "onsets": n_on,
        "detected": n_det,
        "recall": n_det / n_on if n_on else None,
        "trials_detected": f"{det_trials}/{snap_trials}",
        "latency_ms_mean": float(np.mean(lat)) if lat else None,
        "latency_ms_p50": float(np.median(lat)) if lat else None,
        "latency_ms_p95": float(np.percentile(lat, 95)) if lat else None,
        "false_alarms": n_fa,
        "duplicates": n_dup,
        "false_alarms_per_min": n_fa / (total_s / 60.0) if total_s > 0 else math.nan,
        "no_snap_trials_clean": f"{clean_neg}/{n_neg}",
        "first_snap": {
            "trials": n_first,
            "detected": len(first_lat),
            "recall": len(first_lat) / n_first if n_first else None,
            "latency_ms_p50": float(np.median(first_lat)) if first_lat else None,
            "latency_ms_p95": float(np.percentile(first_lat, 95)) if first_lat else None,
        },
        "per_part": dict(sorted(parts.items())),
        "per_trial": per_trial,
    }
