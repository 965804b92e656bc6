"""What train and eval report: strict-JSON metrics and the one-line summary they print."""

from __future__ import annotations

from typing import Any


def strict_json(obj: Any) -> Any:
    """NaN/inf -> None so metrics.json is strict JSON."""
    if isinstance(obj, float):
        return obj if obj == obj and abs(obj) != float("inf") else None
    if isinstance(obj, dict):
        return {k: strict_json(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [strict_json(v) for v in obj]
    return obj


def summary_line(result: dict[str, Any]) -> str:
    w, e = result["window"], result["event"]
    return (
        f"F1 {w['f1']:.4f}  acc {w['accuracy']:.4f}  P {w['precision']:.4f}  R {w['recall']:.4f}  "
        f"TP {w['tp']} TN {w['tn']} FP {w['fp']} FN {w['fn']}  tau {w['threshold']:.3f}  |  "
        f"events {e['trials_detected']} trials, {e['false_alarms_per_min']:.2f} FA/min"
    )
