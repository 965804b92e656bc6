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


def event_metrics(trials: Iterable[TrialEvents], tolerance_s: float, early_s: float = 0.0) -> dict:
    """Per trial: is each onset detected by an event in [onset - early, onset + tolerance];
    latency of the first such event; unmatched events are false alarms (per minute of
    recording). Per part: "detected/total" counts of snap-bearing trials, as the paper's
    "14/15" table (a trial counts as detected when all of its onsets are)."""
    per_trial, parts = [], {}
    n_on = n_det = n_fa = 0
    lat: list[float] = []
    total_s = 0.0
    clean_neg = n_neg = 0
    for tr in trials:
        ev = sorted(tr.events_s)
        used: set[int] = set()
        det_all, lats = True, []
        for s in tr.onsets_s:
            match = [k for k, e in enumerate(ev) if s - early_s <= e <= s + tolerance_s]
            if match:
                used.update(match)
                lats.append((ev[match[0]] - s) * 1000.0)
            else:
                det_all = False
        fa = len(ev) - len(used)
        n_on += len(tr.onsets_s)
        n_det += len(lats)
        n_fa += fa
        lat += lats
        total_s += tr.duration_s
        if tr.onsets_s:
            c = parts.setdefault(tr.part, {"detected": 0, "trials": 0})
            c["trials"] += 1
            c["detected"] += int(det_all)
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
            }
        )
    for c in parts.values():
        c["rate"] = f"{c['detected']}/{c['trials']}"
    snap_trials = sum(c["trials"] for c in parts.values())
    det_trials = sum(c["detected"] for c in parts.values())
    return {
        "tolerance_s": tolerance_s,
        "onsets": n_on,
        "detected": n_det,
        "recall": n_det / n_on if n_on else None,
        "trials_detected": f"{det_trials}/{snap_trials}",
        "latency_ms_mean": float(np.mean(lat)) if lat else None,
        "latency_ms_p50": float(np.median(lat)) if lat else None,
        "latency_ms_p95": float(np.percentile(lat, 95)) if lat else None,
        "false_alarms": n_fa,
        "false_alarms_per_min": n_fa / (total_s / 60.0) if total_s > 0 else math.nan,
        "no_snap_trials_clean": f"{clean_neg}/{n_neg}",
        "per_part": dict(sorted(parts.items())),
        "per_trial": per_trial,
    }
