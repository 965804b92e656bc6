"""The operating point: an event-level latency vs false-alarm curve and the threshold a
stated rule picks from it (issue 19).

For each threshold on a grid, every trial is streamed once (``trial_probabilities``),
events fire by the StreamingDetector's rule (``detect_events``) and are scored per latch
(``event_metrics``): recall, false alarms per minute, latency p50/p95 from the label onset.

The rule (``choose``): among thresholds with recall >= ``min_recall`` and false alarms
per minute <= ``max_fa_per_min``, the lowest p95 latency (ties: fewer false alarms, then
the higher threshold). When none qualifies, the false-alarm budget still holds (in the
loop a false alarm halts the insertion; a late alarm costs milliseconds) and is spent on
recall: among thresholds with <= ``max_fa_per_min``, the highest recall, then the lowest
p95 latency, then the higher threshold; only when no threshold keeps the budget, the
fewest false alarms per minute, then the highest recall. (The first fallback took the
fewest false alarms outright: on causal SnapNet it chose 0.95 with recall 0.26 where 0.65
kept 1.1 FA/min at recall 0.71.) ``rule_met`` says which case applied. Trials without
any onset choose nothing (``threshold`` None: the checkpoint keeps its window-F1 tau as
its only threshold).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from snapfit.loaders.windows import WindowSet, onset_rows
from snapfit.models.base import Detector
from snapfit.models.metrics import TrialEvents, detect_events, event_metrics
from snapfit.models.scores import trial_probabilities

GRID = tuple(round(float(t), 3) for t in np.r_[np.arange(0.05, 0.951, 0.05), 0.97, 0.99])
COLUMNS = ("threshold", "onsets", "recall", "fa_per_min", "latency_p50_ms", "latency_p95_ms")


def _streams(det: Detector, ws: WindowSet, rate_hz: float) -> list[tuple[Any, ...]]:
    meta = ws.trials.set_index("trial_id", drop=False)
    out = []
    for tid in sorted(ws.trial_rows):
        p = trial_probabilities(det, ws, tid)
        row = meta.loc[tid]
        onsets = [float(s) for s in onset_rows(row["snap_times"], rate_hz) / rate_hz]
        out.append((int(tid), str(row["part"]), onsets, len(p) / rate_hz, p))
    return out


def curve(
    det: Detector,
    ws: WindowSet,
    rate_hz: float,
    tolerance_s: float,
    early_s: float,
    refractory_s: float,
    grid: tuple[float, ...] = GRID,
) -> list[dict[str, float | None]]:
    """One row per threshold: recall, FA/min, latency p50/p95 [ms] over ``ws``'s trials."""
    streams = _streams(det, ws, rate_hz)
    rows = []
    for thr in grid:
        trials = [
            TrialEvents(
                tid,
                part,
                on,
                dur,
                [r / rate_hz for r in detect_events(p, thr, rate_hz, refractory_s)],
            )
            for tid, part, on, dur, p in streams
        ]
        m = event_metrics(trials, tolerance_s, early_s)
        rows.append(
            {
                "threshold": float(thr),
                "onsets": m["onsets"],
                "recall": m["recall"],
                "fa_per_min": m["false_alarms_per_min"],
                "latency_p50_ms": m["latency_ms_p50"],
                "latency_p95_ms": m["latency_ms_p95"],
            }
        )
    return rows


def choose(
    rows: list[dict], min_recall: float, max_fa_per_min: float, min_onsets: int = 1
) -> dict[str, Any]:
    """The rule's row (module docstring), with ``rule`` and ``rule_met`` added. Fewer than
    ``min_onsets`` onsets choose nothing: on a handful of trials the fallback lands on an
    extreme threshold (0.05 or 0.99) that says more about those trials than the model."""
    if not rows:
        raise ValueError("empty operating curve")
    rule = (
        f"lowest p95 latency with recall >= {min_recall:g} and <= {max_fa_per_min:g} FA/min; "
        f"else highest recall, lowest p95 with <= {max_fa_per_min:g} FA/min; "
        "else fewest FA/min, highest recall"
    )
    n_on = max((int(r["onsets"]) for r in rows if r.get("onsets") is not None), default=None)
    if all(r["recall"] is None for r in rows):  # no onset in these trials: nothing to choose
        return {"threshold": None, "rule": rule, "rule_met": False, "note": "no snap onsets"}
    if n_on is not None and n_on < min_onsets:
        note = f"{n_on} onsets < event.min_onsets = {min_onsets}: the window-F1 tau stays"
        return {"threshold": None, "rule": rule, "rule_met": False, "note": note}

    def num(v: float | None, missing: float) -> float:
        return missing if v is None or (isinstance(v, float) and math.isnan(v)) else float(v)

    ok = [
        r
        for r in rows
        if num(r["recall"], 0.0) >= min_recall and num(r["fa_per_min"], math.inf) <= max_fa_per_min
    ]
    if ok:
        best = min(
            ok,
            key=lambda r: (
                num(r["latency_p95_ms"], math.inf),
                num(r["fa_per_min"], math.inf),
                -r["threshold"],
            ),
        )
    else:
        budget = [r for r in rows if num(r["fa_per_min"], math.inf) <= max_fa_per_min]
        best = min(
            budget or rows,
            key=lambda r: (
                0.0 if budget else num(r["fa_per_min"], math.inf),
                -num(r["recall"], 0.0),
                num(r["latency_p95_ms"], math.inf),
                -r["threshold"],
            ),
        )
    return {**best, "rule": rule, "rule_met": bool(ok)}


def write(rows: list[dict], chosen: dict[str, Any] | None, stem: Path) -> tuple[Path, Path]:
    """``stem.csv`` (one row per threshold) and ``stem.png`` (latency p50/p95 and recall
    against false alarms per minute, the chosen point marked)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from snapfit.dataset.atomic import save_figure_atomic, write_text_atomic

    stem = Path(stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    fmt = lambda v: "" if v is None or v != v else f"{v:.6g}"  # noqa: E731
    lines = [",".join(COLUMNS)] + [",".join(fmt(r[c]) for c in COLUMNS) for r in rows]
    csv = stem.with_suffix(".csv")
    write_text_atomic(csv, "\n".join(lines) + "\n")
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.5))
    fa = [r["fa_per_min"] for r in rows]
    for key, lab in (("latency_p50_ms", "p50"), ("latency_p95_ms", "p95")):
        a.plot(fa, [np.nan if r[key] is None else r[key] for r in rows], "o-", ms=3, label=lab)
    b.plot(fa, [np.nan if r["recall"] is None else r["recall"] for r in rows], "o-", ms=3)
    if chosen is not None and chosen.get("threshold") is not None:
        a.axvline(chosen["fa_per_min"], color="k", lw=0.8, ls=":")
        b.axvline(chosen["fa_per_min"], color="k", lw=0.8, ls=":")
        a.set_title(f"chosen tau = {chosen['threshold']:g}", fontsize=9)
    a.set(xlabel="false alarms / min", ylabel="latency from onset [ms]")
    b.set(xlabel="false alarms / min", ylabel="event recall")
    a.legend()
    fig.tight_layout()
    png = save_figure_atomic(fig, stem.with_suffix(".png"))
    return csv, png
