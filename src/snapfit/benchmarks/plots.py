"""PNG figures of the aggregated tables: ours beside the paper's.

Bars are one per job row (failed rows are drawn as an empty slot labelled
"failed", so a failure is visible in the figure too); the paper's value is a
hatched bar next to ours.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, never a window (also in joblib workers and CI)
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from snapfit.benchmarks.tables import TableSpec  # noqa: E402
from snapfit.dataset.atomic import save_figure_atomic

# PNG metadata without the matplotlib version/date, so the same table gives the same bytes
_META = {"Software": None}


def _num(v) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def _save(fig, path: Path) -> Path:
    return save_figure_atomic(fig, path, dpi=120, bbox_inches="tight", metadata=_META)


def bars(spec: TableSpec, df: pd.DataFrame, path: Path, metric: str = "f1") -> Path | None:
    """Grouped bars of one metric per row: ours (solid) and the paper's (hatched)."""
    df = df[df["status"] != "not run"]
    if df.empty:
        return None
    labels = [str(r) for r in df["row"]]
    ours = np.array([_num(v) for v in df[metric]])
    paper_col = f"{metric} (paper)"
    paper = np.array([_num(v) for v in df[paper_col]]) if paper_col in df else None
    x = np.arange(len(labels))
    width = 0.4 if paper is not None else 0.7
    # the 95 % CI over training seeds, where the table has one (seeds >= 2)
    ci = np.array([_num(v) for v in df[f"{metric} ±"]]) if f"{metric} ±" in df else None
    yerr = None if ci is None or not np.isfinite(ci).any() else np.nan_to_num(ci)
    fig, ax = plt.subplots(figsize=(max(5.0, 0.9 * len(labels) + 2), 3.6))
    ax.bar(
        x - (width / 2 if paper is not None else 0),
        np.nan_to_num(ours),
        width,
        yerr=yerr,
        capsize=3,
        label="ours" if yerr is None else "ours (mean, 95% CI over seeds)",
    )
    if paper is not None:
        ax.bar(x + width / 2, np.nan_to_num(paper), width, label="paper", fill=False, hatch="//")
    for xi, v, st in zip(x, ours, df["status"], strict=True):
        text = f"{v:.2f}" if np.isfinite(v) else str(st).split(":")[0]
        ax.text(
            xi - (width / 2 if paper is not None else 0),
            0.02,
            text,
            rotation=90,
            ha="center",
            va="bottom",
            fontsize=7,
            color="white" if np.isfinite(v) else "red",
        )
    ax.set_xticks(x, labels, rotation=30, ha="right", fontsize=8)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel(metric.upper() if len(metric) < 4 else metric)
    ax.set_title(spec.title, fontsize=9)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))  # clear of the bars
    ax.grid(axis="y", alpha=0.3)
    return _save(fig, path)


def learning_curve(spec: TableSpec, df: pd.DataFrame, path: Path) -> Path | None:
    if df.empty:
        return None
    epoch = df["epoch"].to_numpy(float)
    mean = df["mean_f1"].to_numpy(float)
    std = df["std_f1"].to_numpy(float)
    folds = int(df["folds"].max())
    seeds = int(df["seeds"].max()) if "seeds" in df else 1
    runs = f"{folds} folds" if seeds == 1 else f"{folds} runs ({seeds} seeds x folds)"
    fig, ax = plt.subplots(figsize=(5.5, 3.4))
    ax.plot(epoch, mean, label=f"ours: mean over {runs}")
    ax.fill_between(epoch, mean - std, mean + std, alpha=0.25, label="+- std")
    by = spec.paper.get("converges_by_epoch")
    if by and by <= epoch.max() * 1.5:
        ax.axvline(by, ls=":", color="k", lw=1, label=f"paper: converged by epoch {by}")
    ax.set_xlabel("epoch")
    ax.set_ylabel("test F1")
    ax.set_ylim(0, 1.02)
    ax.set_title(spec.title, fontsize=9)
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(alpha=0.3)
    return _save(fig, path)
