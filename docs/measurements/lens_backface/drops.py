"""Per job of a closed-loop sweep: the latch drop (label onset -> end of the drop), the
oracle's latency from the label onset, F_max and the outcome mix, from each job's trials.csv.

    python docs/measurements/lens_backface/drops.py <sweep dir> [<sweep dir> ...]
"""

from __future__ import annotations

import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pandas as pd


def job_line(csv: Path) -> str:
    t = pd.read_csv(csv)
    drop = ((t["snap_s"] - t["onset_label_s"]) * 1e3).dropna()
    lat = t["latency_onset_ms"].dropna()
    lat = lat if len(lat) else pd.Series([np.nan])
    ok = t[t["success"]]
    mix = dict(sorted(Counter(t["outcome"]).items()))
    return (
        f"{t['controller'][0]:9s} seed {t['seed'][0]}: drop ms median {drop.median():.0f} "
        f"(range {drop.min():.0f}-{drop.max():.0f}, n {len(drop)}); latency from onset p50/p95 "
        f"{np.percentile(lat, 50):.0f}/{np.percentile(lat, 95):.0f} ms; F_max "
        f"{t['F_max_N'].mean():.1f} +- {t['F_max_N'].std(ddof=0):.1f} N (successes "
        f"{ok['F_max_N'].mean():.1f} +- {ok['F_max_N'].std(ddof=0):.1f}); pre/post snap "
        f"{t['F_pre_snap_N'].mean():.1f}/{t['F_post_snap_N'].mean():.1f} N; {mix}; detected "
        f"{int(t['detected'].sum())}/{len(t)}, false triggers {int(t['false_triggers'].sum())}"
    )


if __name__ == "__main__":
    for d in sys.argv[1:]:
        for csv in sorted(Path(d).glob("*/trials.csv")):
            print(csv.parent, job_line(csv))
