"""Evaluation shared by ``snapfit train`` and ``snapfit eval``: window + event metrics."""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from snapfit.errors import SnapfitError
from snapfit.loaders.windows import WindowSet, onset_rows
from snapfit.models.base import Detector
from snapfit.models.config import EventCfg
from snapfit.models.metrics import TrialEvents, detect_events, event_metrics, window_metrics
from snapfit.structured import from_node


def stream_probabilities(det: Detector, x: np.ndarray, batch: int = 4096) -> np.ndarray:
    """p[n] for a trial's raw rows as the StreamingDetector would emit it (NaN for the
    first T-1 rows), computed in batches: the streaming == batch equivalence is tested."""
    T = det.window
    p = np.full(len(x), np.nan)
    if len(x) < T:
        return p
    z = det.normalizer(x)
    view = sliding_window_view(z, T, axis=0).transpose(0, 2, 1)
    out = [
        det._proba_normed(np.ascontiguousarray(view[i : i + batch]))
        for i in range(0, len(view), batch)
    ]
    p[T - 1 :] = np.concatenate(out)
    return p


def evaluate(det: Detector, test: WindowSet, event_cfg: Any, rate_hz: float) -> dict[str, Any]:
    """Window metrics on the protocol's windows, event metrics by streaming each trial."""
    t0 = time.perf_counter()
    p = det.predict_set(test)
    window = window_metrics(test.labels, p, det.threshold)
    t1 = time.perf_counter()
    ev = from_node(EventCfg, event_cfg, "event")
    tol, early, refr = ev.tolerance_s, ev.early_s, ev.refractory_s
    trials = []
    meta = test.trials.set_index("trial_id", drop=False)
    for tid in sorted(test.trial_rows):
        x = test.trial(tid)
        ps = stream_probabilities(det, x)
        rows = detect_events(ps, det.threshold, rate_hz, refr)
        row = meta.loc[tid]
        onsets = onset_rows(row["snap_times"], rate_hz) / rate_hz
        trials.append(
            TrialEvents(
                int(tid),
                str(row["part"]),
                [float(s) for s in onsets],
                len(x) / rate_hz,
                [float(r) / rate_hz for r in rows],
            )
        )
    event = event_metrics(trials, tol, early)
    event["refractory_s"] = refr
    timing = {"window_eval_s": t1 - t0, "event_eval_s": time.perf_counter() - t1}
    return {"window": window, "event": event, "timing": timing}


def main(cfg: Any) -> dict[str, Any]:
    """``snapfit eval checkpoint=DIR dataset=... [split=...] [protocol=...] [out=FILE]``.

    Without ``protocol=`` the checkpoint's own training protocol is used; the window
    length is always the model's.
    """
    from pathlib import Path

    from omegaconf import OmegaConf

    from snapfit.dataset.atomic import write_json_atomic
    from snapfit.dataset.guard import check_out_file
    from snapfit.loaders import Protocol, SplitSpec, build_windows, split_trials
    from snapfit.loaders import open as open_dataset
    from snapfit.models import load
    from snapfit.models.results import strict_json, summary_line

    if cfg.get("out"):
        check_out_file(str(cfg.out))
    det = load(str(cfg.checkpoint))
    ds = open_dataset(str(cfg.dataset))
    missing = [c for c in det.channels if c not in ds.channel_names]
    if missing:
        raise SnapfitError(f"dataset lacks the model's channels {missing}", ds.path)
    node = cfg.get("protocol")
    proto_d = OmegaConf.to_container(node, resolve=True) if node is not None else None
    proto_d = dict(proto_d or det.meta.get("protocol") or {})
    proto_d["window"] = det.window
    proto = Protocol.from_config(proto_d)
    spec = SplitSpec.from_config(OmegaConf.to_container(cfg.split, resolve=True))
    ids = split_trials(ds.trials, spec)[str(cfg.subset)]
    test = build_windows(ds, ds.trials.loc[ids], det.channels, proto, int(cfg.seed))
    event = OmegaConf.to_container(cfg.event, resolve=True)
    result = evaluate(det, test, event, ds.sample_rate_hz)
    result["config"] = OmegaConf.to_container(cfg, resolve=True)
    result["model"] = {"name": det.name, "hparams": det.hparams, "channels": det.channels}
    result = strict_json(result)
    print(f"{det.name} on {cfg.dataset} ({cfg.subset}): {summary_line(result)}")
    if cfg.get("out"):
        out = Path(str(cfg.out))
        out.parent.mkdir(parents=True, exist_ok=True)
        write_json_atomic(out, result)
        print(f"wrote {out}")
    return result
