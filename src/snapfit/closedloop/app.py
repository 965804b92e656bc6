"""``snapfit closedloop``: jobs (one config, N trials) and sweeps (``-m``) of the closed loop.

A job writes ``summary.json``, ``trials.csv``, ``table.md|csv``, PNGs and one episode
directory per trial (``snapfit.closedloop.episode``) under its output dir; a multirun's
``SweepTable`` callback (and every finishing job) rebuilds ``table.md|csv`` and the
contact-force figure for the whole sweep, with the paper's numbers beside ours.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import Any

import numpy as np
from hydra.experimental.callback import Callback
from omegaconf import DictConfig

from snapfit.closedloop.config import CONTROLLERS, TrialCfg, cfg_doc, load_conf, trial_cfg
from snapfit.closedloop.detector import checkpoint_dir
from snapfit.closedloop.episode import save_episode
from snapfit.closedloop.figures import (
    plot_ds,
    plot_forces,
    plot_overtravel,
    plot_schedules,
    plot_success_vs,
)
from snapfit.closedloop.report import summarise, sweep_labels, write_table
from snapfit.closedloop.trial import run_trial
from snapfit.dataset.atomic import write_json_atomic, write_text_atomic
from snapfit.provenance import git_sha
from snapfit.sim.part_catalog import part_from_record
from snapfit.sim.parts import PartSpec
from snapfit.sim.robots import load_robot


def _run_one(c: TrialCfg, trial: int, ep_dir: Path | None) -> tuple[dict, np.ndarray]:
    import torch

    torch.set_num_threads(1)
    res = run_trial(c, trial)
    if ep_dir is not None:
        save_episode(res.episode, ep_dir / f"trial-{trial:03d}")
    if trial == 0 and ep_dir is not None:
        plot_ds(ep_dir.parent / "ds_tracking.png", res.episode)
    return res.metrics, res.aligned_force


def run_job(
    c: TrialCfg,
    trials: int,
    out: Path,
    workers: int = 1,
    save: bool = True,
    plots: bool = True,
    progress: bool = True,
) -> dict[str, Any]:
    out.mkdir(parents=True, exist_ok=True)
    ep_dir = out / "episodes" if save else None
    if workers > 1:
        from joblib import Parallel, delayed

        res = Parallel(n_jobs=workers)(delayed(_run_one)(c, k, ep_dir) for k in range(trials))
    else:
        res = []
        for k in range(trials):
            res.append(_run_one(c, k, ep_dir))
            if progress:
                m = res[-1][0]
                lat = "-" if m["latency_ms"] is None else f"{m['latency_ms']:.0f}"
                print(
                    f"  trial {k}: {m['outcome']:<14} F_max {m['F_max_N']:5.1f} N  "
                    f"latency {lat} ms  sim {m['sim_s']:.1f} s  RTF {m['rtf']:.1f}x",
                    flush=True,
                )
    rows = [r[0] for r in res]
    summary = summarise(rows)
    doc = {"summary": summary, "trials": rows, "config": _cfg_doc(c)}
    write_json_atomic(out / "summary.json", doc)
    np.save(out / "aligned_force.npy", np.stack([r[1] for r in res]))
    buf = io.StringIO()
    wr = csv.DictWriter(buf, fieldnames=list(rows[0]))
    wr.writeheader()
    wr.writerows(rows)
    write_text_atomic(out / "trials.csv", buf.getvalue())
    write_table(out, [summary])
    if plots:
        title = f"{c.controller.name} / {c.detector.label}"
        snapped = np.array([r["snap_s"] is not None for r in rows])
        traces = np.stack([r[1] for r in res])
        plot_forces(out / "contact_force.png", [(title, traces, snapped, c.part_spec.break_N)])
        plot_schedules(out / "vic_schedule.png", c.vic)
    return summary


def _cfg_doc(c: TrialCfg) -> dict[str, Any]:
    """The resolved trial config plus what it ran against (part constants, code version):
    the sim's catalog evolves, so a table says which physics produced it."""
    return {**cfg_doc(c), "git_sha": (git_sha() or "")[:7]}


def _job_part(doc: dict[str, Any]) -> PartSpec:
    """The part a job simulated (its ``part.*`` overrides included), from its summary."""
    return part_from_record(doc["config"]["part_spec"])


# a sweep over one of these writes success / F_max / outcomes against it
SWEEP_FIGURES = {
    "misalignment_sd_mm": "success_vs_perception_error.png",
    "k_trans": "outcomes_vs_stiffness.png",
}


def aggregate_sweep(sweep_dir: Path) -> Path | None:
    """Rebuild the sweep's table and contact-force figure from every finished job."""
    jobs = sorted(
        (p.parent for p in Path(sweep_dir).glob("*/summary.json")),
        key=lambda j: (int(j.name) if j.name.isdigit() else 1 << 62, j.name),  # job order
    )
    if not jobs:
        return None
    sums, groups = [], []
    docs = [json.loads((j / "summary.json").read_text()) for j in jobs]
    labels = sweep_labels([d["config"] for d in docs])
    for j, doc, label in zip(jobs, docs, labels, strict=True):
        s = summarise(doc["trials"])  # from the per-trial rows: one definition of every column
        s["sweep"] = label
        # the swept perception error and stiffness, as configured (for the sweep figures)
        s["misalignment_sd_mm"] = doc["config"]["misalignment_mm"]
        s["seed"] = doc["config"]["seed"]  # rows compared with impedance on the same draws
        s["k_trans"] = doc["config"]["controller"]["k_trans"]
        s["guard_N"] = load_robot(doc["config"]["robots"][1]).collision_force_N
        sums.append(s)
        f = j / "aligned_force.npy"
        if f.is_file():
            title = f"{s['controller']} / {s['detector']}"
            if s["controller"] == "vic":
                title += f" ({s['vic_schedule']})"
            snapped = np.array([r["snap_s"] is not None for r in doc["trials"]])
            groups.append((title, np.load(f), snapped, _job_part(doc).break_N))
    path = write_table(Path(sweep_dir), sums)
    if groups:
        plot_forces(Path(sweep_dir) / "contact_force.png", groups)
    for key, name in SWEEP_FIGURES.items():
        # swept within one scheme (k_trans differs between schemes anyway)
        if any(len({s[key] for s in sums if s["controller"] == c}) > 1 for c in CONTROLLERS):
            plot_success_vs(Path(sweep_dir) / name, sums, key)
    if len({s["overtravel_mm"] for s in sums}) > 1:
        part = _job_part(json.loads((jobs[0] / "summary.json").read_text()))
        plot_overtravel(Path(sweep_dir) / "fmax_vs_overtravel.png", sums, part)
    return path


class SweepTable(Callback):
    """A hydra callback so `-m` sweeps end with one table for all their jobs."""

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        path = aggregate_sweep(Path(config.hydra.sweep.dir))
        if path is not None:
            print(f"sweep table: {path}")


def _output_dir(cfg: DictConfig) -> tuple[Path, Path | None]:
    """(job dir, sweep dir or None)."""
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    try:
        hc = HydraConfig.get()
    except ValueError:
        return Path(cfg.out), None
    if hc.mode == RunMode.MULTIRUN:
        return Path(hc.runtime.output_dir), Path(hc.sweep.dir)
    return Path(cfg.out), None


def main(cfg: DictConfig) -> dict[str, Any]:
    from snapfit.dataset.guard import check_out_dir
    from snapfit.dataset.store import check_new_dataset_dir

    conf = load_conf(cfg)  # types and ranges (also checked at compose time by snapfit.app)
    c = trial_cfg(conf)
    if c.detector.name == "checkpoint":
        checkpoint_dir(c.detector.path)
    trials = conf.trials
    out, sweep = _output_dir(cfg)
    check_out_dir(out)  # before the episodes run, not when the table is written
    if conf.save_dataset is not None:
        check_new_dataset_dir(conf.save_dataset)  # before the episodes run, too
    print(
        f"closedloop: {c.part} controller={c.controller.name} detector={c.detector.label} "
        f"trials={trials} -> {out}",
        flush=True,
    )
    s = run_job(c, trials, out, conf.workers, conf.save_episodes, conf.plots)
    print(
        f"{s['controller']}/{s['detector']}: success {s['successes']}/{s['trials']}, "
        f"F_max {s['F_max_mean_N']:.1f} +- {s['F_max_std_N']:.1f} N, detected "
        f"{s['detected']}/{s['trials']}, latency {s['latency_mean_ms']:.0f} ms, false "
        f"triggers {s['false_triggers']} (+{s['alarms_outside_gate']} outside the gate), "
        f"eps_sync {s['eps_sync_mean_mm']:.1f} mm, eps_dec "
        f"{s['eps_dec_mean_mm']:.1f} mm, RTF {s['rtf']:.1f}x"
    )
    if sweep is not None:
        aggregate_sweep(sweep)
    print(f"table: {out / 'table.md'}")
    if conf.save_dataset is not None:
        from snapfit.closedloop.loopdata import job_to_dataset

        info = job_to_dataset(out, conf.save_dataset, conf.save_dataset_onsets)
        n = info["counts"]
        print(f"dataset: {conf.save_dataset} ({n['trials']} trials, {n['by_outcome']})")
    return s
