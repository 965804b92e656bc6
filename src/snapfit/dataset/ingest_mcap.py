"""ROS 2 message definitions (``ros2msg`` text) for the messages snapfit reads and writes.

mcap_ros2 needs each schema as its own definition followed by every nested
definition, separated by a line of ``=`` and headed ``MSG: pkg/Name`` — the
layout ``ros2 bag record`` stores. The field lists are those of ROS 2 Humble's
``sensor_msgs``, ``geometry_msgs``, ``std_msgs`` and ``builtin_interfaces``
(comments and default-less constants dropped: CDR carries fields only).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import numpy as np
from mcap.reader import make_reader
from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter
from mcap_ros2._dynamic import serialize_dynamic
from mcap_ros2.decoder import DecoderFactory

from snapfit import __version__
from snapfit.dataset.mapping import Mapping, compile_channels
from snapfit.errors import SnapfitError

_BASE: dict[str, str] = {
    "builtin_interfaces/Time": "int32 sec\nuint32 nanosec",
    "std_msgs/Header": "builtin_interfaces/Time stamp\nstring frame_id",
    "geometry_msgs/Vector3": "float64 x\nfloat64 y\nfloat64 z",
    "geometry_msgs/Quaternion": "float64 x\nfloat64 y\nfloat64 z\nfloat64 w",
    "geometry_msgs/Wrench": "geometry_msgs/Vector3 force\ngeometry_msgs/Vector3 torque",
    "std_msgs/MultiArrayDimension": "string label\nuint32 size\nuint32 stride",
    "std_msgs/MultiArrayLayout": "std_msgs/MultiArrayDimension[] dim\nuint32 data_offset",
    "sensor_msgs/JointState": (
        "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\n"
        "float64[] effort"
    ),
    "geometry_msgs/WrenchStamped": "std_msgs/Header header\ngeometry_msgs/Wrench wrench",
    "sensor_msgs/Imu": (
        "std_msgs/Header header\ngeometry_msgs/Quaternion orientation\n"
        "float64[9] orientation_covariance\ngeometry_msgs/Vector3 angular_velocity\n"
        "float64[9] angular_velocity_covariance\ngeometry_msgs/Vector3 linear_acceleration\n"
        "float64[9] linear_acceleration_covariance"
    ),
    "std_msgs/Float32MultiArray": "std_msgs/MultiArrayLayout layout\nfloat32[] data",
    "std_msgs/Bool": "bool data",
}

#: Types whose messages carry ``header.stamp`` (the others are timed by log time).
STAMPED = {"sensor_msgs/JointState", "geometry_msgs/WrenchStamped", "sensor_msgs/Imu"}


def short_name(datatype: str) -> str:
    """``sensor_msgs/msg/JointState`` -> ``sensor_msgs/JointState`` (both spellings occur)."""
    parts = datatype.split("/")
    return f"{parts[0]}/{parts[-1]}" if len(parts) >= 2 else datatype


def full_name(datatype: str) -> str:
    pkg, name = short_name(datatype).split("/")
    return f"{pkg}/msg/{name}"


def _deps(name: str, seen: list[str]) -> None:
    for line in _BASE[name].splitlines():
        ftype = line.split()[0].split("[")[0]
        if "/" in ftype and ftype not in seen:
            seen.append(ftype)
            _deps(ftype, seen)


def msgdef(datatype: str) -> str:
    """The full ros2msg text for ``datatype`` with its dependencies appended."""
    name = short_name(datatype)
    if name not in _BASE:
        raise KeyError(f"no message definition for {datatype!r}; known: {sorted(_BASE)}")
    deps: list[str] = []
    _deps(name, deps)
    sep = "\n" + "=" * 80 + "\n"
    return _BASE[name] + "".join(f"{sep}MSG: {d}\n{_BASE[d]}" for d in deps) + "\n"


def known_types() -> list[str]:
    return sorted(full_name(n) for n in _BASE if "/" in n)


# -- reading -------------------------------------------------------------------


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
    origin_ns: int
    streams: dict[str, StreamData]
    label_onsets: np.ndarray  # rising edges of the snap topic, s since origin
    label_source: str = "ingest"
    trial_marks: list[tuple[float, bool]] = field(default_factory=list)
    trial_meta: list[dict[str, str]] = field(default_factory=list)


def _stamp_ns(msg: Any) -> int:
    st = msg["header"]["stamp"] if isinstance(msg, dict) else msg.header.stamp
    if isinstance(st, dict):
        return int(st["sec"]) * 1_000_000_000 + int(st["nanosec"])
    return int(st.sec) * 1_000_000_000 + int(st.nanosec)


def _check_channel(path: Path, topic: str, want_type: str, encoding: str, schema, channel) -> None:
    """Raise one sentence naming the topic when its schema is not what the mapping expects."""
    if channel.message_encoding != encoding:
        raise SnapfitError(
            f"topic {topic!r} has message encoding {channel.message_encoding!r}, "
            f"the mapping expects {encoding!r}",
            path,
        )
    if encoding == "cdr" and (schema is None or schema.encoding != "ros2msg"):
        got = None if schema is None else schema.encoding
        raise SnapfitError(
            f"topic {topic!r} has schema encoding {got!r}; only ros2msg CDR is supported", path
        )
    got_name = "" if schema is None else schema.name
    if want_type and short_name(got_name) != short_name(want_type):
        raise SnapfitError(
            f"topic {topic!r} carries unknown schema {got_name!r}, the mapping expects "
            f"{full_name(want_type) if encoding == 'cdr' else want_type!r}",
            path,
        )


def _decoder(path: Path, topic: str, encoding: str, schema) -> Callable[[bytes], Any]:
    if encoding == "json":
        return lambda data: json.loads(data)
    try:
        fn = DecoderFactory().decoder_for("cdr", schema)
    except Exception as e:  # the library raises whatever its msg parser raises
        raise SnapfitError(
            f"topic {topic!r}: cannot parse the message definition of {schema.name!r} ({e})", path
        ) from None
    if fn is None:
        raise SnapfitError(f"topic {topic!r}: no CDR decoder for {schema.name!r}", path)
    return fn


def read_mcap(path: str | Path, mapping: Mapping) -> Recording:
    """Decode the mapped topics of one MCAP file into arrays.

    Raises SnapfitError (naming the file and, where it applies, the topic) for a
    truncated or corrupt file, an unexpected schema or a missing mapped topic.
    """
    path = Path(path)
    if not path.is_file():
        raise SnapfitError("MCAP file not found", path)
    by_topic: dict[str, tuple[str, Any]] = {s.topic: ("stream", s) for s in mapping.streams}
    if mapping.labels is not None:
        by_topic[mapping.labels.topic] = ("labels", mapping.labels)
    if mapping.trials is not None:
        by_topic[mapping.trials.topic] = ("trials", mapping.trials)
    times: dict[str, list[int]] = {t: [] for t in by_topic}
    rows: dict[str, list[list[float]]] = {t: [] for t in by_topic}
    fns = {
        t: compile_channels(spec.channels)
        if kind == "stream"
        else (lambda fn: lambda msg: [fn(msg)])(spec.expr.compile())
        for t, (kind, spec) in by_topic.items()
    }
    metadata: list[dict[str, str]] = []
    seen: dict[str, Callable[[bytes], Any]] = {}
    first_msg: dict[str, Any] = {}  # kept to name what a stream held when it yields nothing
    first_log = None  # the recording's origin: its first log time, as viewers show it
    topic = None
    try:
        with open(path, "rb") as f:
            reader = make_reader(f)
            summary = reader.get_summary()
            if summary is not None:
                present = {ch.topic for ch in summary.channels.values()}
                _check_topics(path, mapping, present)
            for schema, channel, message in reader.iter_messages(
                topics=list(by_topic), log_time_order=False
            ):
                topic = channel.topic
                kind, spec = by_topic[topic]
                if topic not in seen:
                    _check_channel(path, topic, spec.type, spec.encoding, schema, channel)
                    seen[topic] = _decoder(path, topic, spec.encoding, schema)
                msg = seen[topic](message.data)
                if first_log is None or message.log_time < first_log:
                    first_log = message.log_time
                if kind == "stream" and spec.stamp == "header":
                    stamp = _stamp_ns(msg)
                else:  # Bool and Float32MultiArray carry no header
                    stamp = message.log_time
                rows[topic].append(fns[topic](msg))
                times[topic].append(stamp)
                if topic not in first_msg:
                    first_msg[topic] = msg
            topic = None
            metadata = [dict(m.metadata) for m in reader.iter_metadata() if m.name == TRIAL_META]
    except SnapfitError:
        raise
    except Exception as e:  # mcap/CDR raise many types on a damaged file; all mean the same
        where = f" while reading topic {topic!r}" if topic else ""
        detail = str(e).splitlines()[0] if str(e) else e.__class__.__name__
        raise SnapfitError(f"truncated or corrupt MCAP{where} ({detail})", path) from None
    if summary is None:
        _check_topics(path, mapping, {t for t, v in times.items() if v})
    for s in mapping.streams:
        if not times[s.topic] and not s.optional:
            raise SnapfitError(
                f"mapped topic {s.topic!r} (stream {s.name!r}) has no messages", path
            )
    if first_log is None:
        raise SnapfitError("no messages on any mapped topic", path)
    origin = int(first_log)

    def secs(topic: str, offset: float) -> np.ndarray:
        return (np.asarray(times[topic], np.int64) - origin) / 1e9 - offset

    streams = {}
    for s in mapping.streams:
        x = np.asarray(rows[s.topic], np.float64).reshape(-1, len(s.channels))
        if len(x) and np.isnan(x).all():
            _no_data(path, s, first_msg.get(s.topic))
        streams[s.name] = StreamData(
            s.name, [c.name for c in s.channels], secs(s.topic, s.clock_offset_s), x
        )
    rec = Recording(str(path), origin, streams, np.empty(0), trial_meta=metadata)
    if mapping.labels is not None:
        lt = secs(mapping.labels.topic, mapping.labels.clock_offset_s)
        rec.label_onsets = rising_edges(lt, np.asarray(rows[mapping.labels.topic]).ravel())
        rec.label_source = mapping.labels.source
    if mapping.trials is not None:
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


def _check_topics(path: Path, mapping: Mapping, present: set[str]) -> None:
    for s in mapping.streams:
        if s.topic not in present and not s.optional:
            raise SnapfitError(
                f"mapped topic {s.topic!r} (stream {s.name!r}) is not in the recording "
                f"(topics: {sorted(present)})",
                path,
            )


def rising_edges(t: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Times where a Bool topic goes true (the first message counts if it is true)."""
    if len(t) == 0:
        return np.empty(0)
    order = np.argsort(t, kind="stable")
    t, high = t[order], high[order] > 0.5
    prev = np.concatenate([[False], high[:-1]])
    return t[high & ~prev]


# -- writing ---------------------------------------------------------------------


TRIAL_META = "snapfit_trial"  # MCAP metadata record written per exported trial


class McapOut:
    """An MCAP writer for CDR (ros2msg) and JSON channels in one file.

    mcap_ros2's own Writer only does CDR; this registers schemas itself and uses
    the same CDR encoder the library's writer uses.
    """

    def __init__(self, stream: IO[bytes]) -> None:
        self._w = McapWriter(stream, chunk_size=1 << 20, compression=CompressionType.ZSTD)
        self._w.start(profile="ros2", library=f"snapfit {__version__}")
        self._channels: dict[str, tuple[int, Callable[[Any], bytes]]] = {}

    def channel(self, topic: str, datatype: str, encoding: str = "cdr") -> None:
        if topic in self._channels:
            return
        if encoding == "cdr":
            name, text = full_name(datatype), msgdef(datatype)
            sid = self._w.register_schema(name, "ros2msg", text.encode())
            enc = serialize_dynamic(name, text)[name]
        else:
            schema = json.dumps({"title": datatype, "type": "object"}).encode()
            sid = self._w.register_schema(datatype, "jsonschema", schema)

            def enc(msg: Any) -> bytes:
                return json.dumps(msg, sort_keys=True, allow_nan=False).encode()

        cid = self._w.register_channel(topic=topic, message_encoding=encoding, schema_id=sid)
        self._channels[topic] = (cid, enc)

    def write(self, topic: str, message: Any, log_time_ns: int, sequence: int = 0) -> None:
        cid, enc = self._channels[topic]
        self._w.add_message(
            channel_id=cid,
            log_time=int(log_time_ns),
            publish_time=int(log_time_ns),
            sequence=sequence,
            data=enc(message),
        )

    def metadata(self, name: str, data: dict[str, str]) -> None:
        self._w.add_metadata(name, {k: str(v) for k, v in data.items()})

    def finish(self) -> None:
        self._w.finish()


def header(t_ns: int, frame_id: str = "") -> dict[str, Any]:
    return {
        "stamp": {"sec": int(t_ns // 1_000_000_000), "nanosec": int(t_ns % 1_000_000_000)},
        "frame_id": frame_id,
    }
