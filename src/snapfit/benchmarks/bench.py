"""``snapfit bench`` — the paper's tables as hydra multiruns.

Two ways in, both real hydra multiruns:

* ``snapfit bench -m table=sensor_modalities`` (or any hand-written sweep, e.g.
  ``snapfit bench -m modality=joint_velocity,joint_effort model=cnn1d``): every
  hydra job trains and evaluates one configuration and writes
  ``<sweep dir>/<job>/result.json``; the :class:`AggregateCallback` turns the
  sweep into ``tables/`` and ``plots/`` when the last job ends. A table's sweep
  lives in ``conf/table/<name>.yaml`` as ``hydra.sweeper.params``.
* ``snapfit bench preset=quick|paper`` (no ``-m``): runs the preset's tables one
  after another, each as the ``snapfit bench -m table=<name> ...`` multirun it
  prints, into ``out/<table>/``, then aggregates ``out/`` and prints the wall time.
  Without ``dataset=`` it first synthesises the preset's dataset into a cache
  (see :mod:`snapfit.benchmarks.datasets`), once for all tables. See
  :mod:`snapfit.benchmarks.preset`.

A job never raises: an exception becomes a ``status=failed`` record (hydra's
sweeper would otherwise abort the remaining jobs), so the tables show a failed row.
"""

from __future__ import annotations

import importlib
import json
import resource
import time
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

from snapfit.benchmarks.datasets import ensure_dataset
from snapfit.benchmarks.records import (
    GROUPS,
    RECORD_VERSION,
    cell_key,
    dataset_fingerprint,
    error_record,
    provenance,
    source_digest,
    write_record,
)
from snapfit.dataset.atomic import write_json_atomic
from snapfit.dataset.guard import check_integrity
from snapfit.dataset.reader import Dataset
from snapfit.errors import SnapfitError

#: the parts of the bench config a runner sees (the same groups as `snapfit train`)
RUNNER_KEYS = ("model", "modality", "protocol", "split", "train", "event")
#: nodes whose defaults come from `snapfit train`'s own config, bench values on top
TRAIN_DEFAULTS = ("train", "event")


def main(cfg: DictConfig) -> dict[str, Any]:
    if cfg.get("dataset") and Path(str(cfg.dataset)).expanduser().is_dir():
        check_integrity(Path(str(cfg.dataset)).expanduser())  # fail the run, not each job
    if HydraConfig.get().mode == RunMode.MULTIRUN:
        return run_job(cfg)
    from snapfit.benchmarks.preset import run_preset

    return run_preset(cfg)


# -- one job ----------------------------------------------------------------------------------
def load_runner(target: str):
    module, _, func = target.partition(":")
    try:
        return getattr(importlib.import_module(module), func)
    except (ImportError, AttributeError) as e:
        raise SnapfitError(f"cannot load the benchmark runner {target!r} ({e})") from None


@cache
def _train_defaults() -> DictConfig:
    text = resources.files("snapfit.conf").joinpath("train.yaml").read_text()
    return OmegaConf.create(text)


def job_config(cfg: DictConfig, dataset: Path) -> dict[str, Any]:
    """The runner's config: the bench's groups, and `train`/`event` over train.yaml's."""
    out: dict[str, Any] = {"dataset": str(dataset)}
    for key in RUNNER_KEYS:
        node = cfg.get(key)
        if node is not None:  # resolve here: interpolations point into the bench config
            node = OmegaConf.to_container(node, resolve=True)
        if key in TRAIN_DEFAULTS:
            merged = OmegaConf.merge(_train_defaults().get(key) or {}, node or {})
            node = OmegaConf.to_container(merged, resolve=True)
        if node is not None:
            out[key] = node
    return out


def run_job(cfg: DictConfig) -> dict[str, Any]:
    hc = HydraConfig.get()
    job_dir = Path(hc.runtime.output_dir)
    started = time.time()
    t0, cpu0 = time.perf_counter(), _cpu_s()
    record: dict[str, Any] = {
        "record": RECORD_VERSION,
        "status": "running",
        "choices": {g: hc.runtime.choices.get(g) for g in GROUPS},
        "job": {
            "num": hc.job.num,
            "overrides": list(hc.overrides.task),
            "sweep_dir": str(hc.sweep.dir),
        },
        "runner": cfg.runner,
        "provenance": provenance(),
        "timing": {"started_unix": round(started, 3)},
    }
    write_record(job_dir, record)
    try:
        dataset = ensure_dataset(cfg, Path(hc.sweep.dir))
        record["dataset"] = dataset_fingerprint(dataset)
        jcfg = job_config(cfg, dataset)
        record["config"] = jcfg
        # the preset run pins the code digest it started with, so that a file saved in
        # the tree mid-run does not make later tables retrain what earlier ones did
        record["provenance"]["source_sha256"] = source_digest()
        code = cfg.bench.get("code") or record["provenance"]["source_sha256"]
        key = cell_key(cfg.runner, jcfg, record["dataset"]["sha256"], code)
        record["cell"] = key
        reused = _reuse(cfg, key)
        if reused is not None:
            record["metrics"], record["reused_from"] = reused["metrics"], reused["from"]
        else:
            runner = load_runner(cfg.runner)
            metrics = runner(OmegaConf.create(jcfg), job_dir / "run")
            record["metrics"] = _annotate_robots(_plain(metrics), dataset)
            _remember(cfg, key, record["metrics"], job_dir)
        record["status"] = "ok"
    except Exception as e:  # noqa: BLE001 - every failure must become a row, see module doc
        record["status"] = "failed"
        record["error"] = error_record(e)
        print(f"bench job {hc.job.num} failed: {record['error']['message']}", flush=True)
    record["timing"]["wall_s"] = round(time.perf_counter() - t0, 3)
    # CPU seconds of this job (all its threads): a cost that, unlike wall time, does not
    # grow with other users' load on a shared machine
    record["timing"]["cpu_s"] = round(_cpu_s() - cpu0, 3)
    write_record(job_dir, record)
    return {"status": record["status"], "job": hc.job.num}


def _cpu_s() -> float:
    ru = resource.getrusage(resource.RUSAGE_SELF)
    return ru.ru_utime + ru.ru_stime


def _plain(metrics: Any) -> dict[str, Any]:
    """Runner output as JSON (a DictConfig or numpy scalars become plain values)."""
    if isinstance(metrics, DictConfig):
        metrics = OmegaConf.to_container(metrics, resolve=True)
    return json.loads(json.dumps(metrics, default=lambda o: getattr(o, "item", lambda: str(o))()))


def _annotate_robots(metrics: dict[str, Any], dataset: Path) -> dict[str, Any]:
    """Tag each streamed test trial with its robot, so the per-part tables can count
    FR3-like and Heal-like trials apart even when one dataset holds both."""
    per_trial = (metrics.get("event") or {}).get("per_trial") or []
    if per_trial:
        robots = Dataset(dataset).trials["robot"].to_dict()
        for row in per_trial:
            row.setdefault("robot", robots.get(int(row["trial_id"])))
    return metrics


def _reuse(cfg: DictConfig, key: str) -> dict[str, Any] | None:
    """A finished identical job (same runner, config, data and code) from another table."""
    reuse = cfg.bench.get("reuse")
    if not reuse:
        return None
    path = Path(reuse) / f"{key}.json"
    return json.loads(path.read_text()) if path.is_file() else None


def _remember(cfg: DictConfig, key: str, metrics: dict[str, Any], job_dir: Path) -> None:
    reuse = cfg.bench.get("reuse")
    if reuse:
        Path(reuse).mkdir(parents=True, exist_ok=True)
        write_json_atomic(Path(reuse) / f"{key}.json", {"metrics": metrics, "from": str(job_dir)})
