"""Known-signal recordings written with rosbags' own writers: ROS 1 ``.bag``, rosbag2 with
sqlite3 (``.db3``) or MCAP storage.

The signals are ``ingest_recording.truth`` (true time tau in 0..DURATION s): 1 kHz
JointState with 0.1 ms timestamp jitter and a 30 ms dropout (bridged), 500 Hz
WrenchStamped with a 0.3 s gap (null), 400 Hz Imu, 100 Hz and 50 Hz
Float32MultiArray. ``late`` delays a stream's first message (a sensor node that came
up late): the trial is cropped to where every stream has data, which must not move
the labels relative to the signals.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from ingest_recording import DURATION, JOINT_DROP, JOINTS, RATES, WRENCH_GAP, truth
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2
from rosbags.typesys import Stores, get_typestore

from snapfit.dataset.rosmsg import build

TOPICS = {
    "/joint_states": "sensor_msgs/msg/JointState",
    "/load_cell/wrench": "geometry_msgs/msg/WrenchStamped",
    "/imu/data": "sensor_msgs/msg/Imu",
    "/contact_mic/envelope": "std_msgs/msg/Float32MultiArray",
    "/tactile/fsr": "std_msgs/msg/Float32MultiArray",
}


def _header(ns: int) -> dict:
    return {"stamp": {"sec": ns // 10**9, "nanosec": ns % 10**9}, "frame_id": "base"}


def messages(base_ns: int, seed: int, late: dict[str, float]):
    """(topic, log time ns, dict message) of every stream, in no particular order."""
    rng = np.random.default_rng(seed)

    def ns(t: float) -> int:
        return base_ns + int(round(t * 1e9))

    def times(rate: float, jitter: float, start: float) -> np.ndarray:
        tau = np.arange(0.0, DURATION + 1e-9, 1.0 / rate)
        tau = np.clip(tau + rng.normal(0, jitter, len(tau)), 0.0, DURATION)
        return tau[tau >= start]

    tau = times(RATES["joints"], 1e-4, late.get("joints", 0.0))
    tau = tau[(tau < JOINT_DROP[0]) | (tau >= JOINT_DROP[1])]
    tr = truth(tau)
    for k, t in enumerate(tau):
        yield (
            "/joint_states",
            ns(t + 0.0005),
            {
                "header": _header(ns(t)),
                "name": JOINTS,
                "position": [float(tr[f"joint_pos_{j}"][k]) for j in range(7)],
                "velocity": [float(tr[f"joint_vel_{j}"][k]) for j in range(7)],
                "effort": [float(tr[f"joint_effort_{j}"][k]) for j in range(7)],
            },
        )
    tau = times(RATES["load_cell"], 1e-4, late.get("load_cell", 0.0))
    tau = tau[(tau < WRENCH_GAP[0]) | (tau >= WRENCH_GAP[1])]
    tr = truth(tau)
    for k, t in enumerate(tau):
        force = {"x": float(tr["load_shear"][k]), "y": 0.3, "z": float(tr["load_axial"][k])}
        yield (
            "/load_cell/wrench",
            ns(t + 0.001),
            {
                "header": _header(ns(t)),
                "wrench": {"force": force},
            },
        )
    tau = times(RATES["imu"], 1e-4, late.get("imu", 0.0))
    tr = truth(tau)
    for k, t in enumerate(tau):
        acc = {a: float(tr[f"acc_{a}"][k]) for a in "xyz"}
        yield "/imu/data", ns(t + 0.001), {"header": _header(ns(t)), "linear_acceleration": acc}
    for topic, names, rate, key in (
        ("/contact_mic/envelope", ["mic_interface", "mic_gripper"], 100.0, "microphones"),
        ("/tactile/fsr", ["tactile_0", "tactile_1"], 50.0, "tactile"),
    ):
        tau = np.arange(0.0, DURATION + 1e-9, 1.0 / rate)
        tau = tau[tau >= late.get(key, 0.0)]
        tr = truth(tau)
        for k, t in enumerate(tau):
            yield topic, ns(t), {"data": [float(tr[n][k]) for n in names]}


def write_bag(
    path: Path,
    fmt: str,
    base_ns: int,
    seed: int = 0,
    late: dict[str, float] | None = None,
    topics: dict[str, str] | None = None,
) -> Path:
    """``fmt``: bag (ROS 1 file ``path``), db3 or mcap (rosbag2 directory ``path``).

    ``topics`` renames topics ({recorded name: the name in TOPICS}) for mapping tests.
    """
    rename = {v: k for k, v in (topics or {}).items()}
    msgs = sorted(messages(base_ns, seed, late or {}), key=lambda m: m[1])
    if fmt == "bag":
        ts, writer, ser = get_typestore(Stores.ROS1_NOETIC), Writer1(path), "serialize_ros1"
    else:
        plugin = StoragePlugin.SQLITE3 if fmt == "db3" else StoragePlugin.MCAP
        writer = Writer2(path, version=9, storage_plugin=plugin)
        ts, ser = get_typestore(Stores.ROS2_HUMBLE), "serialize_cdr"
    with writer:
        conns = {
            t: writer.add_connection(rename.get(t, t), typ, typestore=ts)
            for t, typ in TOPICS.items()
        }
        for topic, log_ns, value in msgs:
            typ = TOPICS[topic]
            data = getattr(ts, ser)(build(ts, typ, value), typ)
            writer.write(conns[topic], log_ns, data)
    return path


#: the README walk-through's folder: one recording per insertion, three formats
LAB_MANIFEST = """file,part,outcome,speed_mm_s,robot,split,operator
insert_01.bag,usb_c,,40,fr3,,anna
insert_02,marker_cap,,,fr3,test,ben
insert_03,lens_frame,,,,,
"""
LAB_LABELS = """file,onset_s,source,outcome
insert_01.bag,2.0037,manual,
insert_02,,manual,jam
insert_03,2.0037,manual,
"""


def write_lab_folder(root: Path) -> Path:
    """``root/lab_bags``: insert_01.bag (ROS 1), insert_02/ (rosbag2 sqlite3, the load cell
    0.5 s late), insert_03/ (rosbag2 MCAP, the IMU 1 s late), manifest.csv, labels.csv."""
    d = root / "lab_bags"
    d.mkdir(parents=True)
    write_bag(d / "insert_01.bag", "bag", 1_700_000_000_000_000_000, seed=1)
    write_bag(d / "insert_02", "db3", 1_700_000_100_000_000_000, seed=2, late={"load_cell": 0.5})
    write_bag(d / "insert_03", "mcap", 1_700_000_200_000_000_000, seed=3, late={"imu": 1.0})
    (d / "manifest.csv").write_text(LAB_MANIFEST)
    (d / "labels.csv").write_text(LAB_LABELS)
    return d
