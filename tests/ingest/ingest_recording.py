"""A synthetic ROS 2 recording with known signals, written as real CDR with mcap_ros2's writer.

True time tau runs from 0 to DURATION s. Each stream samples known functions
of tau at its own rate with timestamp jitter, a constant clock offset
(stamps = tau + offset) and, for the load cell, a dropped-message gap.
Streams faster than 100 Hz carry an extra tone above 50 Hz that a naive
decimation would alias into the band; the ingest must remove it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from mcap_ros2.writer import Writer

from snapfit.dataset.ingest_mcap import msgdef

BASE_NS = 1_700_000_000_000_000_000  # ROS time of tau = 0
DURATION = 4.0
SNAP_TAU = 2.0037  # the snap button press (not on the 100 Hz grid)
PULSE_TAU = 2.0  # the transient itself
OFFSETS = {"joints": 0.0, "load_cell": 0.012, "imu": -0.007}
RATES = {"joints": 1000.0, "load_cell": 500.0, "imu": 400.0}
TONES = {"joints": 180.0, "load_cell": 230.0, "imu": 170.0}  # Hz, aliased by naive decimation
WRENCH_GAP = (3.0, 3.3)  # tau range with no wrench messages (longer than max_gap_s)
JOINT_DROP = (1.0, 1.03)  # a short dropout, shorter than max_gap_s: bridged
JOINTS = [f"fr3_joint{j + 1}" for j in range(7)]


def pulse(tau: np.ndarray) -> np.ndarray:
    return np.exp(-0.5 * ((tau - PULSE_TAU) / 0.03) ** 2)


def truth(tau: np.ndarray) -> dict[str, np.ndarray]:
    """The band-limited signal each channel should show on the 100 Hz grid."""
    out = {}
    for j in range(7):
        out[f"joint_pos_{j}"] = 0.3 * np.sin(2 * np.pi * 0.5 * tau + j)
        out[f"joint_vel_{j}"] = 0.05 * (1 + 0.2 * j) * pulse(tau) + 0.01 * np.sin(2 * np.pi * tau)
        out[f"joint_effort_{j}"] = 2.0 * np.cos(2 * np.pi * 1.3 * tau + j)
    out["load_axial"] = 5.0 + 10.0 * pulse(tau)
    out["load_shear"] = 1.5 * np.sin(2 * np.pi * 2.0 * tau)
    out["acc_x"] = 0.5 * np.sin(2 * np.pi * 3.0 * tau)
    out["acc_y"] = 0.2 * np.cos(2 * np.pi * 4.0 * tau)
    out["acc_z"] = 9.81 + 2.0 * pulse(tau)
    out["mic_interface"] = -60.0 + 30.0 * pulse(tau)
    out["mic_gripper"] = -70.0 + 5.0 * pulse(tau)
    out["tactile_0"] = 1.0 + 0.5 * np.sin(2 * np.pi * 0.7 * tau)
    out["tactile_1"] = 0.8 + 0.3 * np.cos(2 * np.pi * 0.9 * tau)
    return out


def _times(rate: float, rng: np.random.Generator, jitter: float) -> np.ndarray:
    tau = np.arange(0.0, DURATION + 1e-9, 1.0 / rate)
    return np.clip(tau + rng.normal(0, jitter, len(tau)), 0.0, DURATION)


def _header(stamp_ns: int) -> dict:
    return {"stamp": {"sec": stamp_ns // 10**9, "nanosec": stamp_ns % 10**9}, "frame_id": "base"}


def _ns(seconds: float) -> int:
    return BASE_NS + int(round(seconds * 1e9))


def write_recording(path: Path, seed: int = 0, snap_topic: bool = True) -> Path:
    rng = np.random.default_rng(seed)
    with open(path, "wb") as f, Writer(f) as w:
        s_js = w.register_msgdef("sensor_msgs/msg/JointState", msgdef("sensor_msgs/msg/JointState"))
        s_wr = w.register_msgdef(
            "geometry_msgs/msg/WrenchStamped", msgdef("geometry_msgs/msg/WrenchStamped")
        )
        s_imu = w.register_msgdef("sensor_msgs/msg/Imu", msgdef("sensor_msgs/msg/Imu"))
        s_arr = w.register_msgdef(
            "std_msgs/msg/Float32MultiArray", msgdef("std_msgs/msg/Float32MultiArray")
        )
        s_bool = w.register_msgdef("std_msgs/msg/Bool", msgdef("std_msgs/msg/Bool"))

        tau = _times(RATES["joints"], rng, 1e-4)  # 0.1 ms jitter on a 1 ms period
        tau = tau[(tau < JOINT_DROP[0]) | (tau >= JOINT_DROP[1])]
        tr = truth(tau)
        tone = 0.02 * np.sin(2 * np.pi * TONES["joints"] * tau)
        for k, t in enumerate(tau):
            msg = {
                "header": _header(_ns(t + OFFSETS["joints"])),
                "name": JOINTS,
                "position": [float(tr[f"joint_pos_{j}"][k]) for j in range(7)],
                "velocity": [float(tr[f"joint_vel_{j}"][k] + tone[k]) for j in range(7)],
                "effort": [float(tr[f"joint_effort_{j}"][k]) for j in range(7)],
            }
            # the bag's log time is when the recorder got it: a little later than the stamp
            w.write_message("/joint_states", s_js, msg, log_time=_ns(t + 0.0005))

        tau = _times(RATES["load_cell"], rng, 1e-4)
        tau = tau[(tau < WRENCH_GAP[0]) | (tau >= WRENCH_GAP[1])]
        tr = truth(tau)
        tone = 0.5 * np.sin(2 * np.pi * TONES["load_cell"] * tau)
        for k, t in enumerate(tau):
            msg = {
                "header": _header(_ns(t + OFFSETS["load_cell"])),
                "wrench": {
                    "force": {
                        "x": float(tr["load_shear"][k]),
                        "y": 0.3,
                        "z": float(tr["load_axial"][k] + tone[k]),
                    },
                    "torque": {"x": 0.0, "y": 0.0, "z": 0.0},
                },
            }
            w.write_message("/load_cell/wrench", s_wr, msg, log_time=_ns(t + 0.001))

        tau = _times(RATES["imu"], rng, 1e-4)
        tr = truth(tau)
        tone = 0.1 * np.sin(2 * np.pi * TONES["imu"] * tau)
        for k, t in enumerate(tau):
            msg = {
                "header": _header(_ns(t + OFFSETS["imu"])),
                "linear_acceleration": {
                    "x": float(tr["acc_x"][k]),
                    "y": float(tr["acc_y"][k] + tone[k]),
                    "z": float(tr["acc_z"][k]),
                },
            }
            w.write_message("/imu/data", s_imu, msg, log_time=_ns(t + 0.001))

        for topic, names, rate in (
            ("/contact_mic/envelope", ["mic_interface", "mic_gripper"], 100.0),
            ("/tactile/fsr", ["tactile_0", "tactile_1"], 50.0),  # slower than the grid
        ):
            tau = np.arange(0.0, DURATION + 1e-9, 1.0 / rate)
            tr = truth(tau)
            for k, t in enumerate(tau):
                msg = {"data": [float(tr[n][k]) for n in names]}
                w.write_message(topic, s_arr, msg, log_time=_ns(t))

        if snap_topic:
            for t in np.arange(0.0, DURATION, 0.1):
                w.write_message("/snap", s_bool, {"data": False}, log_time=_ns(t))
            w.write_message("/snap", s_bool, {"data": True}, log_time=_ns(SNAP_TAU))
            w.write_message("/snap", s_bool, {"data": False}, log_time=_ns(SNAP_TAU + 0.05))
    return path
