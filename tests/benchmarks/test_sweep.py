"""Real hydra multiruns through the joblib launcher, real training (tiny scale)."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd


def test_sweep_one_row_per_job_including_a_failed_one(snapfit, tmp_path, mixed_dataset: Path):
    sweep = tmp_path / "sweep"
    missing = tmp_path / "no-such-dataset"
    r = snapfit(
        "bench",
        "-m",
        f"dataset={mixed_dataset},{missing}",
        "model=svm,cnn1d",
        "preset=tiny",
        "hydra/launcher=joblib",
        f"hydra.sweep.dir={sweep}",
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    results = pd.read_csv(sweep / "tables" / "results.csv", dtype={"job": str})
    assert len(results) == 4  # 2 datasets x 2 models, each job exactly once
    assert sorted(results["job"]) == ["0", "1", "2", "3"]
    failed = results[results["status"] == "failed"]
    assert len(failed) == 2 and failed["error"].str.contains("no such dataset directory").all()
    ok = results[results["status"] == "ok"]
    assert sorted(ok["model"]) == ["cnn1d", "svm"]
    assert ok["f1"].between(0, 1).all() and (ok["tp"] + ok["fn"] > 0).all()

    rec = json.loads((sweep / "0" / "result.json").read_text())
    assert rec["status"] == "ok" and rec["choices"]["model"] == "svm"
    info = json.loads((mixed_dataset / "meta" / "info.json").read_text())
    assert rec["dataset"]["files"] == {k: v["sha256"] for k, v in info["files"].items()}
    assert rec["provenance"]["package"].startswith("snapfit ")
    assert "git_sha" in rec["provenance"] and rec["config"]["model"]["name"] == "svm"
    assert rec["config"]["train"]["epochs"] == 1  # the preset's scale reached the runner
    assert (sweep / "0" / "run" / "metrics.json").is_file()
    bad = json.loads((sweep / "2" / "result.json").read_text())  # jobs: dataset-major
    assert bad["status"] == "failed" and bad["error"]["type"] == "SnapfitError"

    # the paper's Table IV beside ours: the SVM job's row and the failed SVM job's row
    methods = pd.read_csv(sweep / "tables" / "methods.csv")
    svm = methods[methods["key"] == "svm"]
    assert len(svm) == 2 and set(svm["f1 (paper)"]) == {0.7692}
    assert (methods[methods["key"] == "rrnn"]["status"] == "not run").all()
    assert (sweep / "plots" / "methods_f1.png").stat().st_size > 1000

    # rebuilding is deterministic, and a partial sweep shows its missing job
    before = (sweep / "tables" / "methods.md").read_bytes()
    (sweep / "1" / "result.json").unlink()
    r = snapfit("bench", "aggregate", f"dir={sweep}", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    results = pd.read_csv(sweep / "tables" / "results.csv", dtype={"job": str})
    assert len(results) == 4
    assert results.set_index("job").loc["1", "status"] == "not started"
    assert (sweep / "tables" / "methods.md").read_bytes() == before  # job 1 was cnn1d


def test_aggregate_bad_dir_is_one_line(snapfit, tmp_path: Path):
    r = snapfit("bench", "aggregate", f"dir={tmp_path / 'nope'}", cwd=tmp_path)
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1 and "no such sweep directory" in r.stderr


def test_unknown_table_in_a_preset_is_one_line(snapfit, tmp_path: Path):
    r = snapfit(
        "bench", "preset=tiny", "bench.tables=[nope]", f"out={tmp_path / 'b'}", cwd=tmp_path
    )
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.strip().startswith("snapfit: unknown tables ['nope']; known: ablation")


def test_seeds_sweep_gives_mean_ci_tables_and_per_seed_csv(snapfit, tmp_path, mixed_dataset):
    sweep = tmp_path / "sweep"
    r = snapfit(
        "bench",
        "-m",
        "table=methods",
        "model=threshold,svm",  # the two fast rows of Table IV
        "seeds=2",
        "preset=tiny",
        f"dataset={mixed_dataset}",
        f"hydra.sweep.dir={sweep}",
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    results = pd.read_csv(sweep / "tables" / "results.csv")
    assert len(results) == 4 and (results["status"] == "ok").all()
    assert sorted(zip(results["model"], results["seed"], strict=True)) == [
        ("svm", 0),
        ("svm", 1),
        ("threshold", 0),
        ("threshold", 1),
    ]
    per_seed = pd.read_csv(sweep / "tables" / "methods.csv")
    for model in ("threshold", "svm"):
        rows = per_seed[per_seed["key"] == model]
        assert sorted(rows["seed"]) == [0, 1] and rows["f1"].between(0, 1).all()
    # each seed trained on its own draw of training windows, evaluated on the same test
    rec = [json.loads(p.read_text()) for p in sorted(sweep.glob("*/result.json"))]
    assert {x["config"]["train"]["seed"] for x in rec} == {0, 1}
    tests = {x["metrics"]["counts"]["test"]["windows"] for x in rec}
    assert len(tests) == 1
    md = (sweep / "tables" / "methods.md").read_text()
    for label in ("floor: one threshold (ours)", "SVM (Doltsinis et al.)"):
        line = next(x for x in md.splitlines() if x.startswith(f"| {label} |"))
        cells = [c.strip() for c in line.strip("|").split("|")]
        assert " ± " in cells[-5], line  # F1 (then the paper's, seeds, status, job)
        assert cells[-3] == "2", line  # seeds
