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
from typing import Any

import pandas as pd

from snapfit.markdown import table_lines
from snapfit.paper import paper_tables

Record = dict[str, Any]
WINDOW_METRICS = ("accuracy", "precision", "recall", "f1")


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
    robot: str | None = None  # "parts" tables: count only this robot's test trials
    labels: dict[str, str] = field(default_factory=dict)  # row names the paper lacks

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
        labels={
            "cnn1d/segmented": "1D-CNN, segmented",
            "cnn1d/streaming": "1D-CNN, streaming",
            "snapnet/segmented": "SnapNet, segmented",
            "snapnet/streaming": "SnapNet, streaming",
        },
        event_columns=("recall", "latency_ms_mean", "false_alarms_per_min"),
    ),
    TableSpec(
        "detection_fr3", "Per-part detection on held-out FR3-like trials", "parts", robot="fr3"
    ),
    TableSpec(
        "detection_heal",
        "Per-part detection on the Heal-like robot (trained on FR3-like only)",
        "parts",
        fixed={"split": "cross_robot"},
        robot="heal",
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


#: overrides a preset run adds to every sweep for its own bookkeeping: not shown
_PLUMBING = ("bench.reuse", "bench.code")


def overrides(rec: Record) -> str:
    shown = [
        o
        for o in (rec.get("job") or {}).get("overrides", [])
        if o.split("=", 1)[0].lstrip("+~") not in _PLUMBING
    ]
    return " ".join(shown)


# -- the tables -----------------------------------------------------------------------------
def _round(v: Any, nd: int) -> Any:
    return None if v is None else f"{float(v):.{nd}f}"  # text: a duration, not a metric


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
                "wall_s": _round((rec.get("timing") or {}).get("wall_s"), 1),
                "cpu_s": _round((rec.get("timing") or {}).get("cpu_s"), 1),
                "overrides": overrides(rec),
                "error": status_note(rec) if rec.get("status") != "ok" else "",
            }
        )
    return pd.DataFrame(rows, dtype=object)  # object: counts stay ints, gaps stay None


def window_table(spec: TableSpec, records: list[Record]) -> pd.DataFrame:
    """Paper rows in the paper's order (ours beside theirs), then our rows the paper lacks."""
    paper_rows: dict[str, Any] = spec.paper.get("rows", {})
    mine = [r for r in records if spec.accepts(r)]
    known = list(spec.rows) + [k for k in paper_rows if k not in spec.rows]
    order = known + sorted({spec.row_of(r) for r in mine} - set(known))
    rows = []
    for key in order:
        jobs = [r for r in mine if spec.row_of(r) == key] or [None]
        for rec in jobs:
            paper = paper_rows.get(key, {})
            label = spec.labels.get(key) or paper.get("label", key)
            row: dict[str, Any] = {"row": label, "key": key}
            for col in spec.columns:
                row[col] = metric(rec, col) if rec else None
                row[f"{col} (paper)"] = paper.get(col)
            for col in spec.event_columns:
                row[f"event {col}"] = metric(rec, col, "event") if rec else None
            row["status"] = status_note(rec) if rec else "not run"
            row["job"] = job_name(rec) if rec else ""
            rows.append(row)
    return pd.DataFrame(rows, dtype=object)  # object: counts stay ints, gaps stay None


def part_counts(rec: Record, robot: str | None = None) -> dict[str, tuple[int, int]]:
    """{part: (detected, trials)} over the snap-bearing test trials of a job.

    A trial counts as detected when every one of its onsets was (the runner's rule);
    with ``robot`` only that robot's trials count (the job tags trials with robots).
    """
    event = (rec.get("metrics") or {}).get("event") or {}
    per_trial = event.get("per_trial") or []
    if robot is None or not per_trial or "robot" not in per_trial[0]:
        per_part = event.get("per_part") or {}
        return {p: (int(v["detected"]), int(v["trials"])) for p, v in per_part.items()}
    out: dict[str, list[int]] = {}
    for row in per_trial:
        if row.get("robot") != robot or not row.get("onsets"):
            continue
        c = out.setdefault(row["part"], [0, 0])
        c[0] += int(row["detected"] >= row["onsets"])
        c[1] += 1
    return {p: (d, n) for p, (d, n) in sorted(out.items())}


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
        counts = part_counts(rec, spec.robot) if rec.get("status") == "ok" else {}
        for part in list(paper_rows) + sorted(set(counts) - set(paper_rows)):
            paper = paper_rows.get(part, {})
            d, n = counts.get(part, (None, None))
            rows.append(
                {
                    "part": paper.get("label", part),
                    "key": part,
                    "detection rate": rate(d, n),
                    "detection rate (paper)": rate(paper.get("detected"), paper.get("trials")),
                    "status": "",  # the job's status is on its overall row
                    "job": job_name(rec),
                }
            )
        paper_overall = spec.paper.get("overall_recall")
        overall = [("Overall recall", "overall", counts)]
        if set(counts) - set(paper_rows):  # also over the paper's parts only, comparable
            shared = {p: c for p, c in counts.items() if p in paper_rows}
            overall.insert(0, ("Overall recall, the paper's parts", "overall_paper", shared))
        for label, key, subset in overall:
            total_d = sum(d for d, _ in subset.values())
            total_n = sum(n for _, n in subset.values())
            rows.append(
                {
                    "part": label,
                    "key": key,
                    "detection rate": f"{100.0 * total_d / total_n:.1f}%" if total_n else "-",
                    # the paper's overall recall is over its own parts
                    "detection rate (paper)": f"{100 * paper_overall:.1f}%"
                    if paper_overall and (key == "overall_paper" or len(overall) == 1)
                    else "-",
                    "status": status_note(rec) if key == "overall" else "",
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
    n = max(len(c) for c in curves)
    df = pd.DataFrame([c + [math.nan] * (n - len(c)) for c in curves]).T  # epochs x folds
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
    df = df.astype(object)  # row-wise iteration must not turn integer columns into floats
    lines = [f"### {title}", ""] if title else []
    if note:
        lines += [note, ""]
    lines += table_lines(cols, ([fmt(row[c]) for c in cols] for _, row in df.iterrows()))
    return "\n".join(lines) + "\n"
