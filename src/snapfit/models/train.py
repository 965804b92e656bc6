"""``snapfit train``: cut windows, fit a detector, calibrate tau, evaluate, write results.

``run(cfg, out_dir)`` is the in-process entry the benchmark calls from each hydra
job; ``main(cfg)`` is the CLI command. Outputs (written to temp names, then renamed):
``out_dir/metrics.json`` and ``out_dir/checkpoint/``.
"""

from __future__ import annotations

import os
import platform
import shutil
import time
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from snapfit.dataset.atomic import replace_dir, replace_into, temp_sibling, to_json
from snapfit.dataset.guard import check_out_dir
from snapfit.errors import SnapfitError
from snapfit.loaders import Protocol, SplitSpec, build_windows, split_trials
from snapfit.loaders import open as open_dataset
from snapfit.models import get
from snapfit.models.base import TrainConfig
from snapfit.models.clickcount import AudioTrials
from snapfit.models.config import ClickCountCfg
from snapfit.models.evaluate import evaluate, heard_counts
from snapfit.models.latchcount import expected_latches
from snapfit.models.results import strict_json, summary_line
from snapfit.models.runlog import open_log
from snapfit.models.verify import verify
from snapfit.structured import from_node


def _node(cfg: Any, key: str) -> dict[str, Any]:
    v = cfg.get(key) if hasattr(cfg, "get") else None
    if v is None:
        return {}
    return OmegaConf.to_container(v, resolve=True) if isinstance(v, DictConfig) else dict(v)


def _multi_latch(ws: Any) -> bool:
    """Whether a split holds trials of a part with several latches."""
    extras = ws.trials["extra"] if ws.trials is not None and "extra" in ws.trials else []
    return any(expected_latches(e) > 1 for e in extras)


def as_config(cfg: Any) -> DictConfig:
    """Accept a DictConfig (hydra) or a plain dict (Python callers)."""
    return cfg if isinstance(cfg, DictConfig) else OmegaConf.create(cfg)


def model_spec(cfg: Any) -> tuple[str, dict[str, Any]]:
    node = _node(cfg, "model")
    name = node.pop("name", None)
    node.pop("_target_", None)
    if not name:
        raise SnapfitError("config lacks model.name")
    return str(name), node


def prepare(cfg: Any) -> dict[str, Any]:
    """Dataset, channels, protocol, split and the three WindowSets a run needs."""
    cfg = as_config(cfg)
    ds = open_dataset(str(cfg.dataset))
    modality = _node(cfg, "modality").get("name", "joint_velocity")
    channels = _node(cfg, "modality").get("channels") or ds.modality_channels(modality)
    proto = Protocol.from_config(_node(cfg, "protocol"))
    spec = SplitSpec.from_config(_node(cfg, "split"))
    tcfg = TrainConfig.from_config(_node(cfg, "train"))
    ids = split_trials(ds.trials, spec)
    sets = {}
    for k, v in ids.items():
        # resample: the whole training pool is kept and each epoch draws its own cap
        cap = tcfg.max_windows if k == "train" and not tcfg.resample else None
        # the training seed draws the training windows only: validation and test windows
        # stay the same across seeds, so a multi-seed table compares like with like
        seed = tcfg.seed if k == "train" else 0
        sets[k] = build_windows(ds, ds.trials.loc[v], channels, proto, seed, cap)
    return {
        "dataset": ds,
        "modality": modality,
        "channels": list(channels),
        "protocol": proto,
        "split": spec,
        "train": tcfg,
        "ids": ids,
        "sets": sets,
    }


def run(cfg: Any, out_dir: Path) -> dict[str, Any]:
    """Train and evaluate one configuration; write metrics.json + checkpoint/ in out_dir."""
    cfg = as_config(cfg)
    out_dir = Path(out_dir)
    t0 = time.perf_counter()
    prep = prepare(cfg)
    sets, tcfg = prep["sets"], prep["train"]
    t_windows = time.perf_counter() - t0
    name, hparams = model_spec(cfg)
    det = get(name, **hparams)
    det.meta.update(
        modality=prep["modality"],
        protocol=vars(prep["protocol"]),
        # by fingerprint, not path: a run's dataset often lies in a temporary directory
        dataset=prep["dataset"].fingerprint(),
    )
    log = open_log(tcfg.logger, out_dir)  # before training: a missing package says so now
    t1 = time.perf_counter()
    try:
        history = det.fit(sets["train"], sets["val"], tcfg, test=sets["test"], log=log)
    finally:
        if log is not None:
            log.close()
    t_fit = time.perf_counter() - t1
    op = operating_point(det, sets["val"], _node(cfg, "event"), prep["dataset"].sample_rate_hz)
    counter = AudioTrials(
        prep["dataset"], from_node(ClickCountCfg, _node(cfg, "latch_counter"), "latch_counter")
    )
    rate = prep["dataset"].sample_rate_hz
    result = evaluate(det, sets["test"], _node(cfg, "event"), rate, counter)
    if _multi_latch(sets["test"]):  # assembly verification from the post-insertion state
        result["latches"]["verify"] = verify(
            prep["dataset"],
            heard_counts(det, sets["train"], counter, rate),
            heard_counts(det, sets["test"], counter, rate),
        )
    epochs = [h for h in history if "train_s" in h]
    result["history"] = history
    result["operating_point"] = op
    result["counts"] = {
        k: {"trials": len(prep["ids"][k]), "windows": len(s), "positives": s.positives}
        for k, s in sets.items()
    }
    result["config"] = (
        OmegaConf.to_container(cfg, resolve=True) if isinstance(cfg, DictConfig) else cfg
    )
    result["model"] = {"name": name, "hparams": det.hparams, "channels": det.channels}
    result["timing"].update(
        windows_s=t_windows,
        fit_s=t_fit,
        epochs=len(epochs),
        best_epoch=det.meta.get("best_epoch"),
        train_s_per_epoch=sum(h["train_s"] for h in epochs) / max(len(epochs), 1),
        total_s=time.perf_counter() - t0,
        threads=tcfg.threads,
        host=platform.node(),
        load_avg=list(os.getloadavg()),
    )
    result = strict_json(result)
    _write_results(det, result, out_dir)
    return result


def operating_point(det: Any, val: Any, event_cfg: Any, rate_hz: float) -> dict[str, Any]:
    """The threshold the rule picks from the validation trials' latency vs false-alarm
    curve (``models/operating.py``), stored in the checkpoint's ``meta.operating_point``
    (what the closed loop uses by default); returns the chosen point and the curve."""
    from snapfit.models import operating
    from snapfit.models.config import EventCfg
    from snapfit.structured import from_node

    ev = from_node(EventCfg, event_cfg, "event")
    rows = operating.curve(det, val, rate_hz, ev.tolerance_s, ev.early_s, ev.refractory_s)
    picked = operating.choose(rows, ev.min_recall, ev.max_fa_per_min, ev.min_onsets)
    chosen = {**picked, "subset": "val"}
    det.meta["operating_point"] = chosen
    return {"chosen": chosen, "curve": rows}


def _write_results(det: Any, result: dict[str, Any], out_dir: Path) -> None:
    """checkpoint/ and metrics.json, both written in full under temp names before either
    is renamed into place: a failed write (full disk, file size limit) leaves neither and
    no temp file, and says so in one line."""
    tmp_ck = out_dir / f".checkpoint.tmp-{os.getpid()}"
    tmp_metrics = temp_sibling(out_dir / "metrics.json")
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        shutil.rmtree(tmp_ck, ignore_errors=True)
        det.save(tmp_ck)
        tmp_metrics.write_text(to_json(result))
        replace_dir(tmp_ck, out_dir / "checkpoint")
        replace_into(tmp_metrics, out_dir / "metrics.json")
    except (OSError, RuntimeError) as e:  # torch/safetensors report a short write as either
        shutil.rmtree(tmp_ck, ignore_errors=True)
        tmp_metrics.unlink(missing_ok=True)
        why = getattr(e, "strerror", None) or (str(e).strip().splitlines() or ["?"])[0]
        raise SnapfitError(
            f"cannot write the results (disk full or file size limit? {why})", out_dir
        ) from None


def main(cfg: DictConfig) -> dict[str, Any]:
    out = check_out_dir(Path(str(cfg.out)))  # before training, not after
    result = run(cfg, out)
    print(f"{result['model']['name']} on {cfg.dataset}: {summary_line(result)}")
    print(f"wrote {out / 'metrics.json'} and {out / 'checkpoint'}")
    return result
