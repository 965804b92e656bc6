"""Robot recordings as labs have them -> arrays: ROS 1 ``.bag``, rosbag2 (``.db3`` / ``.mcap``,
a bag directory or its storage file) and plain MCAP.

Decoding is one code path: every message is deserialised by a ``rosbags`` typestore
built from the definitions the recording stores (ROS 1 wire format for ``.bag``, CDR
otherwise). Only the *container* differs: a ``.mcap`` file is walked with the ``mcap``
library, because MCAP may also hold JSON channels and snapfit's trial-metadata
records (``snapfit export`` writes both), which rosbags does not expose; everything
else is walked by ``rosbags.highlevel.AnyReader``.

Reading is in two steps so that ingest can plan before it works: ``inventory`` lists
topics, types and counts from the file's index (cheap); ``read_recording`` decodes
the mapped topics.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from snapfit.dataset.mapping import Mapping, compile_channels
from snapfit.dataset.rosmsg import full_name, short_name, typestore_from
from snapfit.errors import SnapfitError

#: file suffixes that are recordings; a directory with metadata.yaml is a rosbag2 bag
SUFFIXES = (".bag", ".mcap", ".db3")
TRIAL_META = "snapfit_trial"  # MCAP metadata record written per exported trial


def is_recording(p: Path) -> bool:
    return (p.is_file() and p.suffix in SUFFIXES) or (
        p.is_dir() and (p / "metadata.yaml").is_file()
    )


def recording_paths(value: Any) -> list[Path]:
    """``bag=`` as given: a recording, a folder of recordings, a glob or a list of them.

    A rosbag2 directory (with metadata.yaml) is one recording; a ``.db3``/``.mcap``
    inside it is not listed again.
    """
    import glob

    from omegaconf import ListConfig

    items = list(value) if isinstance(value, list | tuple | ListConfig) else [value]
    out: list[Path] = []
    for item in items:
        p = Path(str(item))
        if any(ch in str(item) for ch in "*?["):
            out += sorted(Path(x) for x in glob.glob(str(item)) if is_recording(Path(x)))
        elif is_recording(p):
            out.append(p)
        elif p.is_dir():
            out += sorted(q for q in p.iterdir() if is_recording(q))
        elif not p.exists():
            raise SnapfitError("recording not found", p)
        else:
            raise SnapfitError(f"not a recording (expected {', '.join(SUFFIXES)} or a bag dir)", p)
    if not out:
        raise SnapfitError(f"no recordings ({', '.join(SUFFIXES)} or rosbag2 dirs) in {value!r}")
    return out


# -- what a recording holds ----------------------------------------------------------


@dataclass(frozen=True)
class TopicInfo:
    topic: str
    type: str  # as the recording spells it (pkg/msg/Name for ROS 2, pkg/Name for ROS 1)
    count: int
    encoding: str = "cdr"  # cdr | ros1 | json


@dataclass
class Inventory:
    path: Path
    topics: dict[str, TopicInfo]
    start_ns: int | None  # the recording's first message (log time): "recording start"
    end_ns: int | None

    def describe(self) -> str:
        return ", ".join(
            f"{t.topic} ({short_name(t.type)}, {t.count} msgs)" for t in self.topics.values()
        )


def _mcap_inventory(path: Path) -> Inventory:
    from mcap.reader import make_reader

    try:
        with open(path, "rb") as f:
            reader = make_reader(f)
            summary = reader.get_summary()
            if summary is not None and summary.statistics is not None:
                counts = summary.statistics.channel_message_counts
                topics = {}
                for cid, ch in sorted(summary.channels.items()):
                    sc = summary.schemas.get(ch.schema_id)
                    name = sc.name if sc is not None else ""
                    enc = "json" if ch.message_encoding == "json" else "cdr"
                    topics[ch.topic] = TopicInfo(ch.topic, name, int(counts.get(cid, 0)), enc)
                st = summary.statistics
                return Inventory(path, topics, st.message_start_time, st.message_end_time)
            # no summary (a recorder that was killed): scan the messages themselves
            counts_by: dict[str, list] = {}
            lo = hi = None
            for schema, channel, message in reader.iter_messages(log_time_order=False):
                enc = "json" if channel.message_encoding == "json" else "cdr"
                entry = counts_by.setdefault(channel.topic, [schema.name if schema else "", 0, enc])
                entry[1] += 1
                lo = message.log_time if lo is None else min(lo, message.log_time)
                hi = message.log_time if hi is None else max(hi, message.log_time)
    except Exception as e:  # mcap raises many types on a damaged file; all mean the same
        raise SnapfitError(f"truncated or corrupt MCAP ({_first_line(e)})", path) from None
    topics = {t: TopicInfo(t, v[0], v[1], v[2]) for t, v in sorted(counts_by.items())}
    return Inventory(path, topics, lo, hi)


def _rosbags_reader(path: Path):
    from rosbags.highlevel import AnyReader

    return AnyReader([path])


def _rosbags_inventory(path: Path) -> Inventory:
    try:
        with _rosbags_reader(path) as r:
            enc = "cdr" if r.is2 else "ros1"
            topics = {
                name: TopicInfo(name, info.msgtype or "", int(info.msgcount), enc)
                for name, info in sorted(r.topics.items())
            }
            start, end = (r.start_time, r.end_time) if r.message_count else (None, None)
    except Exception as e:  # rosbags raises its own error types per storage backend
        raise SnapfitError(f"unreadable or corrupt bag ({_first_line(e)})", path) from None
    return Inventory(path, topics, start, end)


def inventory(path: Path) -> Inventory:
    """Topics, their types and message counts, from the recording's index."""
    path = Path(path)
    if path.is_file() and path.suffix == ".mcap":
        return _mcap_inventory(path)
    return _rosbags_inventory(path)


def _first_line(e: Exception) -> str:
    return str(e).splitlines()[0] if str(e) else e.__class__.__name__


# -- decoding ----------------------------------------------------------------------


@dataclass
class StreamData:
    """One mapped stream as arrays: time (s since the recording origin, clock
    offset removed) and one column per channel (NaN = the message lacked it)."""

    name: str
    channels: list[str]
    t: np.ndarray
    x: np.ndarray


@dataclass
class Recording:
    """Everything ingest needs from one source file, before splitting and resampling."""

    source: str
    origin_ns: int  # the recording start (first message's log time), ROS ns
    streams: dict[str, StreamData]
    label_onsets: np.ndarray  # rising edges of the snap topic, s since origin
    label_source: str = "ingest"
    trial_marks: list[tuple[float, bool]] = field(default_factory=list)
    trial_meta: list[dict[str, str]] = field(default_factory=list)


Message = tuple[str, int, Any]  # topic, log time ns, decoded message


def _check_type(path: Path, topic: str, got: str, want: str, encoding: str) -> None:
    if want and short_name(got) != short_name(want):
        raise SnapfitError(
            f"topic {topic!r} carries unknown schema {got!r}, the mapping expects "
            f"{full_name(want) if encoding == 'cdr' else want!r}",
            path,
        )


def _mcap_messages(path: Path, wanted: dict[str, tuple[str, str]]) -> Iterator[Message]:
    """Decoded messages of the ``wanted`` topics ({topic: (type, encoding)}) of an MCAP file."""
    from mcap.reader import make_reader

    decoders: dict[str, Callable[[bytes], Any]] = {}
    topic = None
    try:
        with open(path, "rb") as f:
            reader = make_reader(f)
            for schema, channel, message in reader.iter_messages(
                topics=list(wanted), log_time_order=False
            ):
                topic = channel.topic
                if topic not in decoders:
                    decoders[topic] = _mcap_decoder(path, topic, wanted[topic], schema, channel)
                yield topic, int(message.log_time), decoders[topic](message.data)
            topic = None
    except SnapfitError:
        raise
    except Exception as e:  # mcap/CDR raise many types on a damaged file; all mean the same
        where = f" while reading topic {topic!r}" if topic else ""
        raise SnapfitError(f"truncated or corrupt MCAP{where} ({_first_line(e)})", path) from None


def _mcap_decoder(path: Path, topic: str, want: tuple[str, str], schema, channel):
    want_type, encoding = want
    if channel.message_encoding != encoding:
        raise SnapfitError(
            f"topic {topic!r} has message encoding {channel.message_encoding!r}, "
            f"the mapping expects {encoding!r}",
            path,
        )
    if encoding == "json":
        _check_type(path, topic, "" if schema is None else schema.name, want_type, "json")
        return json.loads
    if schema is None or schema.encoding != "ros2msg":
        got = None if schema is None else schema.encoding
        raise SnapfitError(
            f"topic {topic!r} has schema encoding {got!r}; only ros2msg CDR is supported", path
        )
    _check_type(path, topic, schema.name, want_type, "cdr")
    name = full_name(schema.name)
    try:
        ts = typestore_from({schema.name: schema.data.decode()})
    except Exception as e:  # the msg parser raises its own error types
        raise SnapfitError(
            f"topic {topic!r}: cannot parse the message definition of {schema.name!r} ({e})", path
        ) from None
    return lambda data: ts.deserialize_cdr(data, name)


def _rosbags_messages(path: Path, wanted: dict[str, tuple[str, str]]) -> Iterator[Message]:
    topic = None
    try:
        with _rosbags_reader(path) as r:
            conns = [c for c in r.connections if c.topic in wanted]
            for c in conns:
                _check_type(path, c.topic, c.msgtype, wanted[c.topic][0], "cdr")
            for conn, stamp, raw in r.messages(connections=conns):
                topic = conn.topic
                yield topic, int(stamp), r.deserialize(raw, conn.msgtype)
            topic = None
    except SnapfitError:
        raise
    except Exception as e:  # rosbags raises its own error types per storage backend
        where = f" while reading topic {topic!r}" if topic else ""
        raise SnapfitError(f"unreadable or corrupt bag{where} ({_first_line(e)})", path) from None


def _mcap_trial_meta(path: Path) -> list[dict[str, str]]:
    from mcap.reader import make_reader

    try:
        with open(path, "rb") as f:
            reader = make_reader(f)
            return [dict(m.metadata) for m in reader.iter_metadata() if m.name == TRIAL_META]
    except Exception:  # a file without a summary has no metadata index: nothing exported
        return []


def _stamp_ns(msg: Any) -> int:
    st = msg["header"]["stamp"] if isinstance(msg, dict) else msg.header.stamp
    if isinstance(st, dict):
        return int(st["sec"]) * 1_000_000_000 + int(st["nanosec"])
    return int(st.sec) * 1_000_000_000 + int(st.nanosec)


def read_recording(path: str | Path, mapping: Mapping, inv: Inventory | None = None) -> Recording:
    """Decode the mapped topics of one recording into arrays.

    Raises SnapfitError (naming the file and, where it applies, the topic) for a
    truncated or corrupt file, an unexpected message type or a mapped topic
    without messages. Missing topics are found before, by ``plan.check``.
    """
    path = Path(path)
    inv = inv or inventory(path)
    by_topic: dict[str, tuple[str, Any]] = {s.topic: ("stream", s) for s in mapping.streams}
    if mapping.labels is not None:
        by_topic[mapping.labels.topic] = ("labels", mapping.labels)
    if mapping.trials is not None:
        by_topic[mapping.trials.topic] = ("trials", mapping.trials)
    by_topic = {t: v for t, v in by_topic.items() if t in inv.topics}
    times: dict[str, list[int]] = {t: [] for t in by_topic}
    rows: dict[str, list[list[float]]] = {t: [] for t in by_topic}
    fns = {
        t: compile_channels(spec.channels)
        if kind == "stream"
        else (lambda fn: lambda msg: [fn(msg)])(spec.expr.compile())
        for t, (kind, spec) in by_topic.items()
    }
    wanted = {t: (spec.type, spec.encoding) for t, (_, spec) in by_topic.items()}
    mcap = path.is_file() and path.suffix == ".mcap"
    messages = _mcap_messages(path, wanted) if mcap else _rosbags_messages(path, wanted)
    first_msg: dict[str, Any] = {}  # kept to name what a stream held when it yields nothing
    first_log = None
    for topic, log_ns, msg in messages:
        kind, spec = by_topic[topic]
        first_log = log_ns if first_log is None else min(first_log, log_ns)
        # Bool and Float32MultiArray carry no header: they are timed by log time
        stamp = _stamp_ns(msg) if kind == "stream" and spec.stamp == "header" else log_ns
        rows[topic].append(fns[topic](msg))
        times[topic].append(stamp)
        first_msg.setdefault(topic, msg)
    for s in mapping.streams:
        if s.topic in by_topic and not times[s.topic] and not s.optional:
            raise SnapfitError(
                f"mapped topic {s.topic!r} (stream {s.name!r}) has no messages", path
            )
    if first_log is None:
        raise SnapfitError("no messages on any mapped topic", path)
    # the origin is the recording start as bag viewers show it: the first message of any topic
    origin = int(inv.start_ns if inv.start_ns is not None else first_log)

    def secs(topic: str, offset: float) -> np.ndarray:
        return (np.asarray(times[topic], np.int64) - origin) / 1e9 - offset

    streams = {}
    for s in mapping.streams:
        if s.topic not in by_topic:
            continue  # an optional stream the recording lacks: its channels are null
        x = np.asarray(rows[s.topic], np.float64).reshape(-1, len(s.channels))
        if len(x) and np.isnan(x).all():
            _no_data(path, s, first_msg.get(s.topic))
        streams[s.name] = StreamData(
            s.name, [c.name for c in s.channels], secs(s.topic, s.clock_offset_s), x
        )
    meta = _mcap_trial_meta(path) if mcap else []
    rec = Recording(str(path), origin, streams, np.empty(0), trial_meta=meta)
    if mapping.labels is not None and mapping.labels.topic in by_topic:
        lt = secs(mapping.labels.topic, mapping.labels.clock_offset_s)
        rec.label_onsets = rising_edges(lt, np.asarray(rows[mapping.labels.topic]).ravel())
        rec.label_source = mapping.labels.source
    if mapping.trials is not None and mapping.trials.topic in by_topic:
        tt = secs(mapping.trials.topic, mapping.trials.clock_offset_s)
        order = np.argsort(tt, kind="stable")
        vals = np.asarray(rows[mapping.trials.topic]).ravel()
        rec.trial_marks = [(float(tt[i]), bool(vals[i])) for i in order]
    return rec


def _no_data(path: Path, stream: Any, msg: Any) -> None:
    """A mapped stream whose messages yield no value at all: say what was expected
    and what the messages hold (typically JointState names of another robot)."""
    named = [c.expr for c in stream.channels if c.expr.kind == "named"]
    if named and msg is not None:
        parent = named[0].path.rsplit(".", 1)[0] if "." in named[0].path else ""
        try:
            found = list(_get_path(msg, f"{parent}.name" if parent else "name"))
        except (KeyError, AttributeError, TypeError):
            found = []
        want = sorted({e.name for e in named})
        raise SnapfitError(
            f"stream {stream.name!r} (topic {stream.topic!r}) matches no mapped joint: "
            f"expected names {want}, found {found[:12]}",
            path,
        )
    raise SnapfitError(
        f"stream {stream.name!r} (topic {stream.topic!r}) yields no values for its channels "
        f"{[c.name for c in stream.channels][:8]}",
        path,
    )


def _get_path(msg: Any, path: str) -> Any:
    for key in path.split("."):
        msg = msg[key] if isinstance(msg, dict) else getattr(msg, key)
    return msg


def rising_edges(t: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Times where a Bool topic goes true (the first message counts if it is true)."""
    if len(t) == 0:
        return np.empty(0)
    order = np.argsort(t, kind="stable")
    t, high = t[order], high[order] > 0.5
    prev = np.concatenate([[False], high[:-1]])
    return t[high & ~prev]


def first_message(path: Path, topic: str) -> Any:
    """The first decoded message of ``topic`` (for a suggested mapping), or None."""
    path = Path(path)
    mcap = path.is_file() and path.suffix == ".mcap"
    try:
        gen = (_mcap_messages if mcap else _rosbags_messages)(path, {topic: ("", "cdr")})
        for _, _, msg in gen:
            gen.close()
            return msg
    except SnapfitError:
        return None
    return None
