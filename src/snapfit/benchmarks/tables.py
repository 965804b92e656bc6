"""The paper's tables, rebuilt from job records, with the published numbers beside ours.

A :class:`TableSpec` says which jobs belong to a table (jobs tagged with its
name by ``table=<name>``, or untagged jobs whose group choices match
``fixed``), what a row is (a modality, a model, a part ...), and which metrics
are its columns. The published numbers come from ``snapfit/data/paper_tables.yaml``.

Every job of a sweep is one row of ``results``; a failed or interrupted job is a
row with its status and error, never a missing row.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from typing import Any

import pandas as pd
import yaml

Record = dict[str, Any]
WINDOW_METRICS = ("accuracy", "precision", "recall", "f1")


@cache
def paper_tables() -> dict[str, Any]:
    text = resources.files("snapfit").joinpath("data/paper_tables.yaml").read_text()
    return yaml.safe_load(text)


def choice(rec: Record, group: str) -> str | None:
    return (rec.get("choices") or {}).get(group)


@dataclass(frozen=True)
class TableSpec:
    name: str
    title: str
    kind: str  # "window" (one row per job), "parts" (one row per part), "curve" (a figure)
    row_of: Callable[[Record], str] = lambda r: str(choice(r, "model"))
    columns: tuple[str, ...] = WINDOW_METRICS
    fixed: dict[str, str] = field(default_factory=dict)  # untagged jobs: choices that must match
    rows: tuple[str, ...] = ()  # untagged jobs: row keys accepted (default: the paper's)
    event_columns: tuple[str, ...] = ()

    @property
    def paper(self) -> dict[str, Any]:
        return paper_tables().get(self.name, {})

    def accepts(self, rec: Record) -> bool:
        tag = choice(rec, "table")
        if tag is not None:
            return tag == self.name
        if not self.fixed or any(choice(rec, k) != v for k, v in self.fixed.items()):
            return False
        rows = self.rows or tuple(self.paper.get("rows", {}))
        return self.kind != "window" or self.row_of(rec) in rows


SPECS: tuple[TableSpec, ...] = (
    TableSpec(
        "sensor_modalities",
        "Table III - sensor modalities, common 1D-CNN, segmented windows",
        "window",
        row_of=lambda r: str(choice(r, "modality")),
        fixed={"model": "cnn1d", "protocol": "segmented", "split": "random"},
    ),
    TableSpec(
        "methods",
        "Table IV - methods on joint velocity (80/10/10 split, segmented)",
        "window",
        columns=("tp", "tn", "accuracy", "recall", "precision", "f1"),
        fixed={"modality": "joint_velocity", "protocol": "segmented", "split": "random"},
    ),
    TableSpec(
        "ablation",
        "Table V - SnapNet ablation (joint velocity, segmented)",
        "window",
        fixed={"modality": "joint_velocity", "protocol": "segmented", "split": "random"},
    ),
    TableSpec(
        "streaming_gap",
        "Streaming gap - the same models, segmented vs streaming windows, window + event metrics",
        "window",
        row_of=lambda r: f"{choice(r, 'model')}/{choice(r, 'protocol')}",
        columns=("precision", "recall", "f1", "auprc"),
        fixed={"modality": "joint_velocity", "split": "random"},
        rows=tuple(f"{m}/{p}" for m in ("cnn1d", "snapnet") for p in ("segmented", "streaming")),
        event_columns=("recall", "latency_ms_mean", "false_alarms_per_min"),
    ),
    TableSpec("detection_fr3", "Per-part detection on held-out FR3-like trials", "parts"),
    TableSpec(
        "detection_heal",
        "Per-part detection on the Heal-like robot (trained on FR3-like only)",
        "parts",
        fixed={"split": "cross_robot"},
    ),
    TableSpec(
        "learning_curve",
        "Learning curve - test F1 vs epoch, mean +- std over folds",
        "curve",
        fixed={"model": "snapnet", "split": "kfold"},
    ),
)
SPEC_BY_NAME = {s.name: s for s in SPECS}


# -- cell helpers ---------------------------------------------------------------------------
def metric(rec: Record, name: str, part: str = "window") -> float | int | None:
    value = ((rec.get("metrics") or {}).get(part) or {}).get(name)
    if value is None or isinstance(value, bool):
        return None
    return value if isinstance(value, int) else float(value)  # counts stay integers


def fmt(value: Any) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    if isinstance(value, float):
        return f"{value:.4f}" if abs(value) < 10 else f"{value:.1f}"
    return str(value)


def status_note(rec: Record) -> str:
    status = rec.get("status", "?")
    if status == "ok":
        return "ok" + (" (reused)" if rec.get("reused_from") else "")
    err = rec.get("error") or {}
    return f"{status}: {err.get('type', '')} {err.get('message', '')}".strip()


def job_name(rec: Record) -> str:
    return rec.get("_rel", "?")


def overrides(rec: Record) -> str:
    return " ".join((rec.get("job") or {}).get("overrides", []))


# -- the tables -----------------------------------------------------------------------------
def results_table(records: list[Record]) -> pd.DataFrame:
    """One row per job record, whatever its status: the sweep's ledger."""
    rows = []
    for rec in records:
        rows.append(
            {
                "job": job_name(rec),
                "status": rec.get("status", "?"),
                "table": choice(rec, "table") or "",
                "model": choice(rec, "model"),
                "modality": choice(rec, "modality"),
                "protocol": choice(rec, "protocol"),
                "split": choice(rec, "split"),
                **{m: metric(rec, m) for m in (*WINDOW_METRICS, "auroc", "auprc", "threshold")},
                **{m: metric(rec, m) for m in ("tp", "tn", "fp", "fn")},
                "wall_s": (rec.get("timing") or {}).get("wall_s"),
                "overrides": overrides(rec),
                "error": status_note(rec) if rec.get("status") != "ok" else "",
            }
        )
    return pd.DataFrame(rows, dtype=object)  # object: counts stay ints, gaps stay None


def window_table(spec: TableSpec, records: list[Record]) -> pd.DataFrame:
    """Paper rows in the paper's order (ours beside theirs), then our rows the paper lacks."""
    paper_rows: dict[str, Any] = spec.paper.get("rows", {})
    mine = [r for r in records if spec.accepts(r)]
    order = list(paper_rows) + sorted({spec.row_of(r) for r in mine} - set(paper_rows))
    rows = []
    for key in order:
        jobs = [r for r in mine if spec.row_of(r) == key] or [None]
        for rec in jobs:
            paper = paper_rows.get(key, {})
            row: dict[str, Any] = {"row": paper.get("label", key), "key": key}
            for col in spec.columns:
                row[col] = metric(rec, col) if rec else None
                row[f"{col} (paper)"] = paper.get(col)
            for col in spec.event_columns:
                row[f"event {col}"] = metric(rec, col, "event") if rec else None
            row["status"] = status_note(rec) if rec else "not run"
            row["job"] = job_name(rec) if rec else ""
            rows.append(row)
    return pd.DataFrame(rows, dtype=object)  # object: counts stay ints, gaps stay None


def part_counts(rec: Record) -> dict[str, tuple[int, int]]:
    """{part: (detected, trials)} from a job's event metrics."""
    per_part = ((rec.get("metrics") or {}).get("event") or {}).get("per_part") or {}
    return {p: (int(v["detected"]), int(v["trials"])) for p, v in per_part.items()}


def rate(detected: int | None, trials: int | None) -> str:
    if detected is None or not trials:
        return "-"
    return f"{detected}/{trials} ({100.0 * detected / trials:.1f}%)"


def parts_table(spec: TableSpec, records: list[Record]) -> pd.DataFrame:
    """The hardware tables' layout: per part "14/15 (93.3%)", ours and the paper's, then
    overall recall. One block per job (normally one job per table)."""
    paper_rows: dict[str, Any] = spec.paper.get("rows", {})
    rows = []
    for rec in [r for r in records if spec.accepts(r)]:
        counts = part_counts(rec) if rec.get("status") == "ok" else {}
        for part in list(paper_rows) + sorted(set(counts) - set(paper_rows)):
            paper = paper_rows.get(part, {})
            d, n = counts.get(part, (None, None))
            rows.append(
                {
                    "part": paper.get("label", part),
                    "key": part,
                    "detection rate": rate(d, n),
                    "detection rate (paper)": rate(paper.get("detected"), paper.get("trials")),
                    "status": status_note(rec),
                    "job": job_name(rec),
                }
            )
        total_d = sum(d for d, _ in counts.values())
        total_n = sum(n for _, n in counts.values())
        paper_overall = spec.paper.get("overall_recall")
        rows.append(
            {
                "part": "Overall recall",
                "key": "overall",
                "detection rate": f"{100.0 * total_d / total_n:.1f}%" if total_n else "-",
                "detection rate (paper)": f"{100 * paper_overall:.1f}%" if paper_overall else "-",
                "status": status_note(rec),
                "job": job_name(rec),
            }
        )
    return pd.DataFrame(rows, dtype=object)  # object: counts stay ints, gaps stay None


def curve_of(rec: Record) -> list[float]:
    """Per-epoch test F1 from a job's training history (a list of numbers or of dicts)."""
    hist = (rec.get("metrics") or {}).get("history") or []
    out = []
    for h in hist:
        v = h.get("test_f1", h.get("f1")) if isinstance(h, dict) else h
        out.append(float("nan") if v is None else float(v))
    return out


def curve_table(spec: TableSpec, records: list[Record]) -> pd.DataFrame:
    """Mean and std of test F1 per epoch over the folds (epochs a fold did not reach,
    e.g. after early stopping, are left out of that epoch's mean)."""
    curves = [curve_of(r) for r in records if spec.accepts(r) and r.get("status") == "ok"]
    curves = [c for c in curves if c]
    if not curves:
        return pd.DataFrame(columns=["epoch", "mean_f1", "std_f1", "folds"])
    df = pd.DataFrame(curves).T  # rows: epochs, columns: folds
    return pd.DataFrame(
        {
            "epoch": range(1, len(df) + 1),
            "mean_f1": df.mean(axis=1, skipna=True),
            "std_f1": df.std(axis=1, ddof=0, skipna=True),
            "folds": df.notna().sum(axis=1),
        }
    )


def build(spec: TableSpec, records: list[Record]) -> pd.DataFrame:
    if spec.kind == "window":
        return window_table(spec, records)
    if spec.kind == "parts":
        return parts_table(spec, records)
    return curve_table(spec, records)


def has_rows(spec: TableSpec, records: Iterable[Record]) -> bool:
    return any(spec.accepts(r) for r in records)


# -- rendering ------------------------------------------------------------------------------
def to_markdown(df: pd.DataFrame, title: str | None = None, note: str | None = None) -> str:
    cols = [c for c in df.columns if c != "key"]
    lines = [f"### {title}", ""] if title else []
    if note:
        lines += [note, ""]
    lines.append("| " + " | ".join(cols) + " |")
    lines.append("|" + "|".join("---" for _ in cols) + "|")
    for _, row in df.iterrows():
        cells = [fmt(row[c]).replace("|", "\\|").replace("\n", " ") for c in cols]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
