"""``snapfit demo`` — the main job, end to end, as the commands a user would type.

Each stage is a real ``snapfit`` command (a hydra app) run as a subprocess, so
the demo exercises exactly what the README shows; their progress bars pass
through. Everything is written to a hidden sibling of ``out`` and renamed into
place at the end, so an interrupted demo never leaves a half report.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from omegaconf import DictConfig

from snapfit.dataset.reader import Dataset
from snapfit.errors import SnapfitError


def snapfit(*args: str, log: list[str], env: dict[str, str] | None = None) -> None:
    cmd = [sys.executable, "-m", "snapfit.cli", *args]
    shown = "snapfit " + " ".join(args)
    log.append(shown)
    print(f"\n$ {shown}", flush=True)
    r = subprocess.run(cmd, env={**os.environ, **(env or {})})
    if r.returncode != 0:
        raise SnapfitError(f"demo stage failed (exit {r.returncode}): {shown}")


def bench_run(bench: Path, model: str = "snapnet") -> tuple[Path, Path]:
    """(checkpoint, dataset) of the benchmark job that trained ``model`` on segmented
    windows: the closed loop and the recordings reuse them instead of training again."""
    for rec_path in sorted(bench.glob("*/*/result.json")):
        rec = json.loads(rec_path.read_text())
        ck = rec_path.parent / "run" / "checkpoint"
        choices = rec.get("choices", {})
        wanted = choices.get("model") == model and choices.get("protocol") == "segmented"
        if rec.get("status") == "ok" and wanted and ck.is_dir():
            return ck, Path(rec["dataset"]["path"])
    raise SnapfitError(f"the benchmark trained no {model} checkpoint", bench)


def _md_file(path: Path) -> str:
    return path.read_text().strip() if path.is_file() else f"*(missing: {path.name})*"


def build_report(work: Path, cfg: DictConfig, log: list[str], timings: dict[str, float]) -> None:
    ds = Dataset(work / "dataset")
    lines = [
        "# snapfit demo report",
        "",
        f"Seed {cfg.seed}, preset `{cfg.preset}`. Every number below was computed by the commands "
        "at the end of this page, in this run.",
        "",
        "## Dataset",
        "",
        f"`dataset/`: {len(ds)} synthetic trials "
        f"({ds.info['counts']['samples']} samples at 100 Hz), "
        f"robots {', '.join(ds.info['robots'])}, outcomes {ds.info['counts']['by_outcome']}.",
        "",
    ]
    plan = json.loads((work / "bench" / "plan.json").read_text())
    lines += [
        "## Benchmark tables (ours beside the paper's)",
        "",
        "Every job's full metrics, timings and overrides: `bench/tables/results.md`.",
        "",
    ]
    for name in plan["tables"]:
        lines += [_md_file(work / "bench" / "tables" / f"{name}.md"), ""]
    lines += [
        "## Closed loop: lens into eyewear frame",
        "",
        _md_file(work / "closedloop" / "table.md"),
    ]
    lines += ["", "## Figures", ""]
    for png in sorted(work.glob("plots/*.png")):
        lines.append(f"![{png.stem}](plots/{png.name})")
    lines += ["", "## Recordings (rerun)", ""]
    for rrd in sorted(work.glob("*.rrd")):
        lines.append(f"- `{rrd.name}` — open with `rerun {rrd.name}`")
    lines += ["", "## Stage wall times (s)", ""]
    lines += [f"- {k}: {v:.1f}" for k, v in timings.items()]
    lines += ["", "## Commands run", "", "```"] + log + ["```", ""]
    (work / "report.md").write_text("\n".join(lines))


def collect_plots(work: Path) -> None:
    plots = work / "plots"
    plots.mkdir(exist_ok=True)
    for src in [*(work / "bench" / "plots").glob("*.png"), *(work / "closedloop").glob("*.png")]:
        shutil.copy2(src, plots / src.name)


def highlight(ds: Dataset, n: int) -> list[int]:
    """Test-split successes, one per part in catalogue order, for the .rrd files."""
    test = ds.select(split="test", outcome="success")
    picks = test.groupby("part").head(1).sort_values("trial_id")
    return [int(x) for x in picks["trial_id"].head(n)]


def main(cfg: DictConfig) -> dict[str, Any]:
    out = Path(cfg.out).resolve()
    work = out.with_name(f".{out.name}.partial")
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    log: list[str] = []
    timings: dict[str, float] = {}
    t_all = time.perf_counter()

    def stage(name: str, *args: str, env: dict[str, str] | None = None) -> None:
        t0 = time.perf_counter()
        snapfit(*args, log=log, env=env)
        timings[name] = time.perf_counter() - t0

    # The benchmark synthesises its preset's dataset (FR3-like trials plus the Heal-like
    # ones of the cross-robot table) with `snapfit synth`; pointing its cache into the
    # report keeps the demo self-contained and the dataset beside the tables.
    cache = work / "cache"
    stage(
        "synthesise + benchmark tables",
        "bench",
        f"preset={cfg.preset}",
        f"out={work / 'bench'}",
        f"synth.seed={cfg.seed}",
        env={"SNAPFIT_CACHE": str(cache)},
    )
    snapnet, dataset = bench_run(work / "bench")
    (work / "dataset").symlink_to(dataset.relative_to(work))
    # In the closed loop SnapNet listens to the arm that HOLDS the frame. A detector trained
    # on insert-role data reads a still arm as the stop after a snap (it false-triggers), so
    # the loop gets one trained on hold-role trials, as a lab would record for this setup.
    stage(
        "synthesise hold-role data",
        "synth",
        f"preset={cfg.preset}",
        "role=hold",
        f"seed={cfg.seed}",
        f"out={work / 'hold-dataset'}",
    )
    stage(
        "train SnapNet (hold role)",
        "train",
        "model=snapnet",
        # the deployment protocol (issue 19): positive only while the onset is 30-50 ms
        # old, so the loop's alarm comes within 50 ms of the snap, not on an old one
        "protocol=causal",
        f"dataset={work / 'hold-dataset'}",
        f"out={work / 'snapnet-hold'}",
        f"train.seed={cfg.seed}",
        *[f"train.{k}={v}" for k, v in cfg.snapnet_train.items()],
    )
    stage(
        "closed loop",
        "closedloop",
        "-m",
        "controller=position,impedance,vic",
        "detector=checkpoint",
        f"detector.path={work / 'snapnet-hold'}",
        f"detector.threshold={cfg.closedloop_threshold}",
        f"trials={cfg.closedloop_trials}",
        f"seed={cfg.seed}",
        f"workers={cfg.workers}",
        f"hydra.sweep.dir={work / 'closedloop'}",
    )
    ds = Dataset(dataset)
    t0 = time.perf_counter()
    for tid in highlight(ds, int(cfg.highlight_trials)):
        snapfit(
            "viz",
            f"dataset={dataset}",
            f"trial={tid}",
            f"checkpoint={snapnet}",
            f"out={work / f'trial-{tid}.rrd'}",
            log=log,
        )
    for ep in sorted((work / "closedloop").glob("*/episodes/trial-000")):
        label = json.loads((ep.parents[1] / "summary.json").read_text())["summary"]["controller"]
        snapfit("viz", f"episode={ep}", f"out={work / f'episode-{label}.rrd'}", log=log)
    timings["recordings"] = time.perf_counter() - t0
    collect_plots(work)
    build_report(work, cfg, log, timings)
    if out.exists():
        shutil.rmtree(out)
    work.rename(out)
    total = time.perf_counter() - t_all
    print(f"\nsnapfit demo finished in {total / 60:.1f} min")
    print(f"report: {out / 'report.md'}")
    print(f"recordings: rerun {out}/*.rrd   (or `snapfit viz ... spawn=true`)")
    return {"out": str(out), "seconds": total}
