"""MCAP writing for ``snapfit export`` (CDR through rosbags, JSON channels, trial metadata).

Reading every recording format (ROS 1 bag, rosbag2 db3/mcap, MCAP) lives in
``dataset/bags.py``; the message definitions and (de)serialisation in ``dataset/rosmsg.py``.
The names below are re-exported so existing imports keep working.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import IO, Any

from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter

from snapfit import __version__
from snapfit.dataset.bags import (  # noqa: F401  (re-exported)
    TRIAL_META,
    Recording,
    StreamData,
    read_recording,
    rising_edges,
)
from snapfit.dataset.rosmsg import (  # noqa: F401  (re-exported)
    STAMPED,
    full_name,
    known_types,
    msgdef,
    serialize,
    short_name,
)

read_mcap = read_recording  # the name before ROS 1 / rosbag2 support


# -- writing ---------------------------------------------------------------------


class McapOut:
    """An MCAP writer for CDR (ros2msg) and JSON channels in one file.

    CDR messages are serialised by rosbags (``rosmsg.serialize``) from plain dicts;
    mcap_ros2's own decoder reads them back (``tests/ingest/test_export_roundtrip.py``).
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

            def enc(msg: Any, name: str = name) -> bytes:
                return serialize(name, msg)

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
