"""Which jobs make which table: :class:`TableSpec` and the tables' specs (``SPECS``).

A spec says which jobs belong to a table (jobs tagged with its name by
``table=<name>``, or untagged jobs whose group choices match ``fixed``), what a row is
(a modality, a model, a part ...), and which metrics are its columns. Building and
formatting the tables from job records is :mod:`snapfit.benchmarks.tables`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import pandas as pd

from snapfit.benchmarks.ranking import kendall_footer
from snapfit.benchmarks.records import override_value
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
    event_part: str = "event"  # the metrics' block the event columns come from
    robot: str | None = None  # "parts" tables: count only this robot's test trials
    labels: dict[str, str] = field(default_factory=dict)  # row names the paper lacks
    # a line printed under the Markdown table, from its summary (None: nothing)
    footer: Callable[[pd.DataFrame], str | None] | None = None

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


def _override(rec: Record, key: str) -> str | None:
    """The value a job's command line gave ``key`` (None if it gave none)."""
    return override_value((rec.get("job") or {}).get("overrides", []), key)


#: the one-number floor model (snapfit/models/threshold.py), a row of Tables III and IV
FLOOR = "threshold"


def _modality_row(rec: Record) -> str:
    """Table III's row: the modality for the 1D-CNN, ``<model>/<modality>`` otherwise."""
    model, modality = choice(rec, "model"), str(choice(rec, "modality"))
    return modality if model in (None, "cnn1d") else f"{model}/{modality}"


#: the MiniRocket baseline (snapfit/models/minirocket.py), a row of Tables III and IV
MINIROCKET = "minirocket"
#: the catalog's multi-latch parts (conf/part, sim/latches.py): the latches table's columns
MULTI_LATCH_PARTS = ("battery_cover_2latch", "bezel_4latch", "connector_secondary_lock")


def _with_floor_rows() -> tuple[tuple[str, ...], dict[str, str]]:
    """Table III's rows in the paper's order, each modality followed by its floor row
    and its MiniRocket row (neither is in the paper)."""
    rows: list[str] = []
    labels: dict[str, str] = {}
    for key, paper in paper_tables()["sensor_modalities"]["rows"].items():
        rows += [key, f"{FLOOR}/{key}", f"{MINIROCKET}/{key}"]
        labels[f"{FLOOR}/{key}"] = f"floor: one threshold, {paper.get('label', key)}"
        labels[f"{MINIROCKET}/{key}"] = f"MiniRocket + ridge, {paper.get('label', key)}"
    return tuple(rows), labels


_MODALITY_ROWS, _FLOOR_LABELS = _with_floor_rows()

SPECS: tuple[TableSpec, ...] = (
    TableSpec(
        "sensor_modalities",
        "Table III - sensor modalities, common 1D-CNN (with the threshold floor and MiniRocket), "
        "segmented",
        "window",
        row_of=_modality_row,
        fixed={"protocol": "segmented", "split": "random"},
        rows=_MODALITY_ROWS,
        labels=_FLOOR_LABELS,
        footer=kendall_footer,
    ),
    TableSpec(
        "methods",
        "Table IV - methods on joint velocity (80/10/10 split, segmented)",
        "window",
        columns=("tp", "tn", "accuracy", "recall", "precision", "f1"),
        fixed={"modality": "joint_velocity", "protocol": "segmented", "split": "random"},
        rows=(FLOOR, "svm", "rrnn", MINIROCKET, "snapnet"),
        labels={FLOOR: "floor: one threshold (ours)", MINIROCKET: "MiniRocket + ridge (ours)"},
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
        "window_length",
        "Window length T vs event latency (causal protocol, at the validation operating point)",
        "window",
        row_of=lambda r: f"{choice(r, 'model')}/T={_override(r, 'protocol.window') or 50}",
        columns=("f1",),
        rows=tuple(f"{m}/T={t}" for m in ("snapnet", "cnn1d") for t in (14, 30, 50)),
        event_columns=(
            "threshold",
            "recall",
            "false_alarms_per_min",
            "latency_ms_p50",
            "latency_ms_p95",
            "first_snap.recall",
        ),
        event_part="event_operating_point",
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
        "latches",
        "Latch counting on multi-latch parts: count accuracy and partial precision/recall "
        "per part (hysteresis events, snapfit/models/latchcount.py; with waveforms also "
        "the acoustic counter, snapfit/models/clickcount.py, acoustic.*; partial from the "
        "post-insertion state, snapfit/models/verify.py, verify.*; issue 16)",
        "window",
        columns=("f1",),
        rows=("snapnet", "cnn1d"),
        event_columns=(
            "recall",
            "false_alarms_per_min",
            *(
                f"per_part.{p}.{m}"
                for p in MULTI_LATCH_PARTS
                for m in ("count_accuracy", "partial_precision", "partial_recall")
            ),
            "acoustic.recall",
            "acoustic.false_alarms_per_min",
            *(
                f"acoustic.per_part.{p}.{m}"
                for p in MULTI_LATCH_PARTS
                for m in (
                    "count_accuracy",
                    "partial_precision",
                    "partial_recall",
                    "resolution_ms",
                    "unresolved_pairs",
                    "count_ceiling",
                )
            ),
            "acoustic.ungated.count_accuracy",
            "acoustic.ungated.false_alarms_per_min",
            *(
                f"verify.per_part.{p}.{m}"
                for p in MULTI_LATCH_PARTS
                for m in ("partial_precision", "partial_recall")
            ),
        ),
        event_part="latches",
    ),
    TableSpec(
        "learning_curve",
        "Learning curve - test F1 vs epoch, mean +- std over folds",
        "curve",
        fixed={"model": "snapnet", "split": "kfold"},
    ),
)
SPEC_BY_NAME = {s.name: s for s in SPECS}
