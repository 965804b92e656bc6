"""``snapfit info path=DIR``: the outcome/part/speed mix of a dataset."""

from __future__ import annotations

import pandas as pd

from snapfit.dataset.layout import dataset_arg
from snapfit.dataset.reader import Dataset


def mix_table(trials: pd.DataFrame) -> str:
    """Trials per part x outcome, with speed range — printed after synthesis too."""
    counts = pd.crosstab(trials["part"], trials["outcome"], margins=True, margins_name="all")
    speeds = trials.groupby("part")["speed_mm_s"].agg(["min", "max"]).round(0)
    speeds.loc["all"] = [trials["speed_mm_s"].min().round(0), trials["speed_mm_s"].max().round(0)]
    speeds.columns = ["speed_min", "speed_max"]
    return counts.join(speeds).to_string()


def main(cfg) -> None:
    ds = Dataset(dataset_arg(cfg))
    print(ds)
    print(mix_table(ds.trials))
    print(
        "robots:",
        ", ".join(ds.info["robots"]),
        "| splits:",
        ds.trials["split"].value_counts().to_dict(),
    )
