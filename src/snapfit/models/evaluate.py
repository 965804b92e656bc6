"""Evaluation shared by ``snapfit train`` and ``snapfit eval``: window + event metrics."""

from __future__ import annotations

import dataclasses
import json
import time
from typing import Any

from snapfit.dataset.schema import SAMPLE_RATE_HZ
from snapfit.errors import SnapfitError
from snapfit.loaders.windows import WindowSet, onset_rows
from snapfit.models.base import Detector
from snapfit.models.clickcount import (
    AudioTrials,
    acoustic_metrics,
    gate_intervals,
    part_resolution_s,
    unresolved_pairs,
    within,
)
from snapfit.models.config import ClickCountCfg, EventCfg
from snapfit.models.latchcount import LatchTrial, expected_latches, latch_events, latch_metrics
from snapfit.models.metrics import TrialEvents, detect_events, event_metrics, window_metrics
from snapfit.models.scores import (  # noqa: F401  (stream_probabilities: re-exported)
    stream_probabilities,
    trial_probabilities,
    window_probabilities,
)
from snapfit.structured import from_node


def evaluate(
    det: Detector,
    test: WindowSet,
    event_cfg: Any,
    rate_hz: float,
    audio: AudioTrials | None = None,
) -> dict[str, Any]:
    """Window metrics on the protocol's windows, event metrics by streaming each trial
    (once: the window metrics read the same streams); with ``audio`` (a dataset's
    waveforms) also the acoustic latch counter."""
    t0 = time.perf_counter()
    p = window_probabilities(det, test)
    window = window_metrics(test.labels, p, det.threshold)
    t1 = time.perf_counter()
    ev = from_node(EventCfg, event_cfg, "event")
    tol, early, refr = ev.tolerance_s, ev.early_s, ev.refractory_s
    op = (det.meta.get("operating_point") or {}).get("threshold")
    thresholds = {
        "event": det.threshold,
        **({"event_operating_point": op} if op is not None else {}),
    }
    trials: dict[str, list[TrialEvents]] = {k: [] for k in thresholds}
    latch_trials: list[LatchTrial] = []  # each latch event at the window-F1 tau (issue 16)
    acoustic = audio is not None and audio.available
    heard: dict[str, list[LatchTrial]] = {"gated": [], "ungated": []}
    pairs: dict[str, list[int]] = {}
    res_ms: dict[str, float] = {}
    meta = test.trials.set_index("trial_id", drop=False)
    for tid in sorted(test.trial_rows):
        x = test.trial(tid)
        ps = trial_probabilities(det, test, tid)
        row = meta.loc[tid]
        onsets = [float(s) for s in onset_rows(row["snap_times"], rate_hz) / rate_hz]
        latch_rows = latch_events(ps, det.threshold)
        latch_trials.append(
            LatchTrial(
                TrialEvents(
                    int(tid), str(row["part"]), onsets, len(x) / rate_hz, list(latch_rows / rate_hz)
                ),
                expected_latches(row.get("extra")),
                str(row.get("outcome", "")),
            )
        )
        if acoustic:
            part = str(row["part"])
            clicks = audio.events(int(tid), part, None)
            gate = gate_intervals(ps, det.threshold, det.window, rate_hz)
            for key, ev in (("ungated", clicks), ("gated", within(clicks, gate))):
                t = latch_trials[-1]
                heard[key].append(
                    LatchTrial(
                        dataclasses.replace(t.events, events_s=list(ev)), t.expected, t.outcome
                    )
                )
            res = part_resolution_s(part, audio.cfg)
            res_ms[part] = 1e3 * res
            close, n = unresolved_pairs(_exact_onsets(row, onsets), res)
            c = pairs.setdefault(part, [0, 0, 0, 0])  # close pairs, pairs, such trials, trials
            c[0] += close
            c[1] += n
            c[2] += int(close > 0)
            c[3] += 1
        for key, thr in thresholds.items():
            rows = detect_events(ps, thr, rate_hz, refr)
            trials[key].append(
                TrialEvents(
                    int(tid),
                    str(row["part"]),
                    onsets,
                    len(x) / rate_hz,
                    [float(r) / rate_hz for r in rows],
                )
            )
    out: dict[str, Any] = {"window": window}
    for key, thr in thresholds.items():
        out[key] = event_metrics(trials[key], tol, early)
        out[key].update(refractory_s=refr, threshold=float(thr))
    out["latches"] = latch_metrics(latch_trials, tol, early)
    if acoustic:
        out["latches"]["acoustic"] = acoustic_metrics(
            heard["gated"], heard["ungated"], pairs, res_ms, tol, early
        )
    out["timing"] = {"window_eval_s": t1 - t0, "event_eval_s": time.perf_counter() - t1}
    return out


def heard_counts(
    det: Detector,
    ws: WindowSet,
    audio: AudioTrials | None,
    rate_hz: float,
) -> dict[int, int]:
    """Per multi-latch trial of ``ws`` (``verify`` scores no other): the latch events the
    counter hears (the acoustic counter in the detector's snap windows where the dataset
    has waveforms, else the hysteresis events of the probability); trials ``evaluate``
    streamed are not streamed again."""
    out = {}
    meta = ws.trials.set_index("trial_id")
    parts = meta["part"]
    extras = meta.get("extra")
    for tid in sorted(ws.trial_rows):
        # single-latch trials: streaming them (the whole training split, for rows verify
        # drops) was a third of the Table III jobs' time (MiniRocket streams slowly)
        if extras is None or expected_latches(extras.loc[tid]) < 2:
            continue
        ps = trial_probabilities(det, ws, tid)
        if audio is not None and audio.available:
            part = str(parts.loc[tid])
            gate = gate_intervals(ps, det.threshold, det.window, rate_hz)
            out[int(tid)] = len(audio.events(int(tid), part, gate))
        else:
            out[int(tid)] = len(latch_events(ps, det.threshold))
    return out


def _exact_onsets(row: Any, labelled: list[float]) -> list[float]:
    """The simulation's own onsets (``extra.sim_snap_times``, before the annotation
    jitter) where the trial has them, else its labels."""
    e = row.get("extra")
    e = json.loads(e) if isinstance(e, str) else (e or {})
    return [float(s) for s in e.get("sim_snap_times", labelled)]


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
        raise SnapfitError(
            f"dataset lacks {len(missing)} of the checkpoint's {len(det.channels)} channels "
            f"{missing} (it has {ds.channel_names}); map them at ingest or train on its channels",
            ds.path,
        )
    want_hz = float(det.meta.get("sample_rate_hz", SAMPLE_RATE_HZ))
    if float(ds.sample_rate_hz) != want_hz:
        raise SnapfitError(
            f"dataset is sampled at {ds.sample_rate_hz} Hz, the checkpoint expects {want_hz} Hz",
            ds.path,
        )
    node = cfg.get("protocol")
    proto_d = OmegaConf.to_container(node, resolve=True) if node is not None else None
    proto_d = dict(proto_d or det.meta.get("protocol") or {})
    proto_d["window"] = det.window
    proto = Protocol.from_config(proto_d)
    spec = SplitSpec.from_config(OmegaConf.to_container(cfg.split, resolve=True))
    if str(cfg.subset) == "all":  # every trial: a foreign dataset needs no split
        ids = ds.trials["trial_id"].to_numpy()
    else:
        ids = split_trials(ds.trials, spec)[str(cfg.subset)]
    test = build_windows(ds, ds.trials.loc[ids], det.channels, proto, int(cfg.seed))
    event = OmegaConf.to_container(cfg.event, resolve=True)
    counter = AudioTrials(ds, from_node(ClickCountCfg, cfg.get("latch_counter"), "latch_counter"))
    result = evaluate(det, test, event, ds.sample_rate_hz, counter)
    if cfg.get("curve"):
        from snapfit.models import operating

        ev = from_node(EventCfg, event, "event")
        rows = operating.curve(
            det, test, ds.sample_rate_hz, ev.tolerance_s, ev.early_s, ev.refractory_s
        )
        chosen = operating.choose(rows, ev.min_recall, ev.max_fa_per_min, ev.min_onsets)
        csv, png = operating.write(rows, chosen, Path(str(cfg.curve)))
        result["operating_curve"] = {"subset": str(cfg.subset), "chosen": chosen, "rows": rows}
        print(f"wrote {csv} and {png} (rule's threshold on {cfg.subset}: {chosen['threshold']})")
    result["config"] = OmegaConf.to_container(cfg, resolve=True)
    result["model"] = {"name": det.name, "hparams": det.hparams, "channels": det.channels}
    result = strict_json(result)
    print(f"{det.name} on {cfg.dataset} ({cfg.subset}, {len(ids)} trials): {summary_line(result)}")
    for part, m in (result["event"].get("per_part") or {}).items():
        print(
            f"  {part}: "
            + ", ".join(f"{k} {v}" for k, v in m.items() if not isinstance(v, dict | list))
        )
    if cfg.get("out"):
        out = Path(str(cfg.out))
        out.parent.mkdir(parents=True, exist_ok=True)
        write_json_atomic(out, result)
        print(f"wrote {out}")
    return result
