"""``snapfit export dataset=DIR [trial=ID|[IDS]|all] out=...``: trials -> another format.

``format=mcap`` (the default, ``out=FILE.mcap``): ROS 2 messages, below.
``format=lerobot`` (``out=DIR``): a LeRobot v3.0 dataset (``dataset/export_lerobot.py``).

The reverse of an ingest mapping (default ``paper_fr3``): every stream of the
mapping whose channels the dataset has becomes a topic of its ROS type
(JointState, WrenchStamped, Imu, Float32MultiArray, or JSON), one message
per 100 Hz sample, stamped on a ROS timeline. Snap onsets go to the mapping's
label topic (a Bool rising edge each), trial spans to its trial topic (true
while a trial runs), and each trial's metadata to an MCAP metadata record, so
``snapfit ingest mcap=FILE split.by=topic`` recovers the trials. Foxglove and
ROS 2 tools (``ros2 bag play``) open the file as is.

Not invertible: a ``norm(a, b)`` shear mapping; the magnitude is written to
``a`` and the other axes get 0.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, ListConfig

from snapfit.dataset.atomic import replace_into, temp_sibling
from snapfit.dataset.guard import check_integrity, check_out_dir, check_out_file
from snapfit.dataset.mapping import EventSpec, Expr, Mapping, StreamSpec, mapping_from_cfg
from snapfit.dataset.reader import Dataset
from snapfit.dataset.schema import META_FIELDS, SAMPLE_RATE_HZ
from snapfit.errors import SnapfitError

STEP_NS = int(round(1e9 / SAMPLE_RATE_HZ))
META_KEYS = ("trial_id", *META_FIELDS, "annotation_source")


def _set(msg: dict[str, Any], path: str, value: Any) -> None:
    keys = path.split(".")
    for k in keys[:-1]:
        msg = msg.setdefault(k, {})
    msg[keys[-1]] = value


def _plain(expr: Expr) -> Expr:
    """Where an exported value goes: a norm's magnitude goes to its first argument."""
    return expr.args[0] if expr.kind == "norm" else expr


def message_builder(
    stream: StreamSpec, present: list[str]
) -> Callable[[dict[str, float], int], dict[str, Any]]:
    """A function (channel -> value, stamp ns) -> message dict for one stream."""
    specs = [c for c in stream.channels if c.name in present]
    names: list[str] = []  # JointState-style name list, in mapping order
    arrays: dict[str, int] = {}  # array field -> length
    for c in specs:
        e = _plain(c.expr)
        if e.kind == "named" and e.name not in names:
            names.append(e.name)
        if e.kind == "index":
            arrays[e.path] = max(arrays.get(e.path, 0), e.index + 1)
    named_fields = sorted({_plain(c.expr).path for c in specs if _plain(c.expr).kind == "named"})
    zero_paths = [a.path for c in specs if c.expr.kind == "norm" for a in c.expr.args[1:]]

    fill = None if stream.encoding == "json" else math.nan  # JSON has no NaN
    from snapfit.dataset.ingest_mcap import header  # mcap: the [ingest] extra

    def build(values: dict[str, float], t_ns: int) -> dict[str, Any]:
        msg: dict[str, Any] = {}
        if stream.stamp == "header":
            msg["header"] = header(t_ns, frame_id=stream.name)
        if names:
            parent = named_fields[0].rsplit(".", 1)[0] if "." in named_fields[0] else ""
            _set(msg, f"{parent}.name" if parent else "name", list(names))
            for f in named_fields:
                _set(msg, f, [fill] * len(names))
        for path, n in arrays.items():
            _set(msg, path, [fill] * n)
        for path in zero_paths:
            _set(msg, path, 0.0)
        for c in specs:
            e = _plain(c.expr)
            v = float(values[c.name]) / c.scale
            if not math.isfinite(v):
                v = fill
            if e.kind == "path":
                _set(msg, e.path, v)
            elif e.kind == "index":
                _get_list(msg, e.path)[e.index] = v
            else:
                _get_list(msg, e.path)[names.index(e.name)] = v
        return msg

    return build


def _get_list(msg: dict[str, Any], path: str) -> list[Any]:
    for k in path.split("."):
        msg = msg[k]
    return msg  # type: ignore[return-value]


def _event_msg(ev: EventSpec, high: bool) -> dict[str, Any]:
    msg: dict[str, Any] = {}
    _set(msg, ev.expr.path, bool(high))
    return msg


def export_trials(
    ds: Dataset,
    trial_ids: list[int],
    out: Path,
    mapping: Mapping,
    start_time_s: float = 1.7e9,
    gap_s: float = 1.0,
) -> dict[str, Any]:
    from snapfit.dataset.ingest_mcap import TRIAL_META, McapOut  # mcap: the [ingest] extra

    streams = [s for s in mapping.streams if any(c.name in ds.channel_names for c in s.channels)]
    if not streams:
        raise SnapfitError(
            f"the dataset has none of the channels of mapping {mapping.name}", ds.path
        )
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = temp_sibling(out)
    t0 = int(round(start_time_s * 1e9))
    n_msgs = 0
    try:
        with open(tmp, "wb") as f:
            w = McapOut(f)
            for s in streams:
                w.channel(s.topic, s.type or s.name, s.encoding)
            for ev in (mapping.labels, mapping.trials):
                if ev is not None:
                    w.channel(ev.topic, ev.type, ev.encoding)
            builders = {s.name: message_builder(s, ds.channel_names) for s in streams}
            for tid in trial_ids:
                meta = ds.meta(tid)
                _, x, names = ds.read_arrays(tid)
                col = {n: k for k, n in enumerate(names)}
                n = len(x)
                end = t0 + (n - 1) * STEP_NS
                if mapping.trials is not None:
                    w.write(mapping.trials.topic, _event_msg(mapping.trials, True), t0)
                if mapping.labels is not None:
                    w.write(mapping.labels.topic, _event_msg(mapping.labels, False), t0)
                for i in range(n):
                    t_ns = t0 + i * STEP_NS
                    row = {name: x[i, k] for name, k in col.items()}
                    for s in streams:
                        w.write(s.topic, builders[s.name](row, t_ns), t_ns, sequence=i)
                        n_msgs += 1
                if mapping.labels is not None:
                    for st in meta.snap_times:
                        on = t0 + int(round(st * 1e9))
                        w.write(mapping.labels.topic, _event_msg(mapping.labels, True), on)
                        off = min(on + STEP_NS, end)
                        w.write(mapping.labels.topic, _event_msg(mapping.labels, False), off)
                if mapping.trials is not None:
                    w.write(mapping.trials.topic, _event_msg(mapping.trials, False), end)
                record = {k: getattr(meta, k) for k in META_KEYS}
                record.update(
                    start_ns=t0,
                    snap_times=json.dumps(meta.snap_times),
                    dataset=str(ds.path),
                    extra=json.dumps(meta.extra, sort_keys=True),
                )
                w.metadata(TRIAL_META, record)
                t0 = end + int(round(gap_s * 1e9))
            w.finish()
        replace_into(tmp, out)
    finally:
        tmp.unlink(missing_ok=True)
    return {"trials": len(trial_ids), "messages": n_msgs, "topics": [s.topic for s in streams]}


def _trial_ids(ds: Dataset, trial: Any) -> list[int]:
    if isinstance(trial, str) and trial == "all":
        return [int(t) for t in ds.trials.index]
    items = list(trial) if isinstance(trial, list | tuple | ListConfig) else [trial]
    try:
        ids = [int(t) for t in items]
    except (TypeError, ValueError):
        raise SnapfitError(f"trial must be an id, a list of ids or 'all', got {trial!r}") from None
    missing = [t for t in ids if t not in ds.trials.index]
    if missing:
        raise SnapfitError(f"no trial(s) {missing} in the dataset", ds.path)
    return ids


FORMATS = ("mcap", "lerobot")


def main(cfg: DictConfig) -> None:
    fmt = str(cfg.format)
    if fmt not in FORMATS:
        raise SnapfitError(f"format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    if fmt == "lerobot":
        return lerobot_main(cfg)
    out = Path(cfg.out)
    if out.suffix != ".mcap":
        raise SnapfitError("the output must be a .mcap file", out)
    check_out_file(out)
    check_integrity(cfg.dataset)  # exporting corrupt samples would hide the corruption
    ds = Dataset(cfg.dataset)
    ids = _trial_ids(ds, cfg.trial)
    mapping = mapping_from_cfg(cfg)
    r = export_trials(ds, ids, out, mapping, float(cfg.start_time_s), float(cfg.gap_s))
    dur = sum(int(ds.trials.loc[t, "n_samples"]) for t in ids) / SAMPLE_RATE_HZ
    print(
        f"exported {r['trials']} trial(s) ({dur:.1f} s, {r['messages']} messages) to {out}: "
        f"topics {', '.join(r['topics'])}"
        + (f", labels {mapping.labels.topic}" if mapping.labels else "")
        + (f", trials {mapping.trials.topic}" if mapping.trials else "")
    )


def lerobot_main(cfg: DictConfig) -> None:
    from snapfit.dataset.export_lerobot import export_lerobot

    out = Path(cfg.out)
    check_out_dir(out)
    check_integrity(cfg.dataset)
    ds = Dataset(cfg.dataset)
    ids = _trial_ids(ds, cfg.trial)
    r = export_lerobot(ds, ids, out)
    print(
        f"exported {r['episodes']} trial(s) as LeRobot v3.0 episodes ({r['frames']} frames at "
        f"{SAMPLE_RATE_HZ:g} fps, {r['tasks']} task(s)) to {out}"
    )
