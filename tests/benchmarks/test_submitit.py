"""One bench table through hydra-submitit-launcher's real code path (``submitit_local``:
every job is a separate process started by submitit, its result pickled back)."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd


def test_methods_table_through_submitit_local(snapfit, tmp_path, mixed_dataset: Path):
    sweep = tmp_path / "sweep"
    r = snapfit(
        "bench",
        "-m",
        "table=methods",
        "model=threshold,svm",  # the two fast rows of Table IV
        "preset=tiny",
        f"dataset={mixed_dataset}",
        "hydra/launcher=submitit_local",
        f"hydra.sweep.dir={sweep}",
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    results = pd.read_csv(sweep / "tables" / "results.csv")
    assert len(results) == 2 and (results["status"] == "ok").all()
    assert sorted(results["model"]) == ["svm", "threshold"]
    assert (sweep / "tables" / "methods.md").is_file()
    assert (sweep / "tables" / "methods.csv").is_file()
    # the jobs ran in submitit's own processes: its folder holds each job's pickled result
    assert list(sweep.glob(".submitit/*/*_result.pkl"))
    recs = [json.loads(p.read_text()) for p in sorted(sweep.glob("*/result.json"))]
    assert [x["status"] for x in recs] == ["ok", "ok"]
