"""Kendall's tau between our Table III modality ranking and the paper's (issue 21).

A reported figure, not a target: the synthetic physics is never tuned to move it.
Only the 1D-CNN rows the paper also has count (the floor rows are ours alone), each
by its F1, the mean over seeds.
"""

from __future__ import annotations

import math

import pandas as pd
from scipy.stats import kendalltau

from snapfit.benchmarks.seeds import finite


def modality_tau(summary: pd.DataFrame) -> tuple[float, float, int] | None:
    """(tau, two-sided p, n modalities) from a Table III summary; None below 2 rows."""
    ours, paper = [], []
    for _, row in summary.iterrows():
        pair = finite([row.get("f1"), row.get("f1 (paper)")])
        if "/" not in str(row["key"]) and len(pair) == 2:
            ours.append(pair[0])
            paper.append(pair[1])
    if len(ours) < 2:
        return None
    res = kendalltau(ours, paper)
    return float(res.statistic), float(res.pvalue), len(ours)


def kendall_footer(summary: pd.DataFrame) -> str | None:
    found = modality_tau(summary)
    if found is None:
        return None
    tau, p, n = found
    shown = "undefined (tied F1s)" if math.isnan(tau) else f"{tau:.2f} (p = {p:.2f})"
    return (
        f"Kendall's tau between this modality ranking (1D-CNN F1, mean over seeds) and the "
        f"paper's, over {n} modalities: {shown}. A reported figure, not a target."
    )
