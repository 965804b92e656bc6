"""Arms built in code from ``conf/robot/<name>.yaml``: FR3-like 7-DoF and Heal-like 6-DoF.

Interface used by the data-collection world and by the bimanual closed loop:

* ``load_robot(name) -> RobotSpec``
* ``arm_xml(spec, prefix, base_pos, base_quat, payload_xml) -> ArmXml`` with
  ``(body_xml, actuator_xml, sensor_xml)``: everything named ``<prefix>...`` so two arms can
  share one world. Put ``body_xml`` inside ``<worldbody>`` (it also holds a top-level mocap
  body ``<prefix>target``), the others inside ``<actuator>`` / ``<sensor>``.

Names in an arm (``p`` = prefix):
``p j0..j{n-1}`` joints; ``p hand`` gripper body; ``p loadcell`` load-cell body (its site
``p loadcell`` carries the force/torque sensors: force of the hand on everything below it);
``p ee`` tool tip / part interface site (also where a held payload is mounted);
``p acc`` accelerometer site on the gripper body; ``p fsr0``, ``p fsr1`` finger pads;
``p mic_gripper`` and ``p mic_interface`` contact-microphone mounts; ``p target`` mocap body
with site ``p ref``: the Cartesian impedance actuators ``p imp_{x,y,z,rx,ry,rz}`` pull
``p ee`` toward it (see ``snapfit.sim.impedance``).
Sensor order in ``sensor_xml`` (``SENSOR_LAYOUT``): jointpos n, jointvel n,
jointactuatorfrc n, force 3, torque 3, accelerometer 3.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cache
from importlib.resources import files
from typing import Any

import numpy as np
from omegaconf import OmegaConf

from snapfit.errors import SnapfitError

ROBOTS = ("fr3", "heal")
IMP_AXES = ("x", "y", "z", "rx", "ry", "rz")


@dataclass(frozen=True)
class RobotSpec:
    """One arm's published/assumed numbers (see the YAML for each constant's source)."""

    name: str
    n_joints: int
    body_pos: list[list[float]]  # per joint: body offset from the previous frame
    body_quat: list[list[float]]
    axes: list[list[float]]
    flange_d: float
    link_mass: list[float]
    link_radius: list[float]
    joint_range: list[list[float]]
    torque_limit: list[float]
    damping: list[float]
    frictionloss: list[float]
    armature: list[float]
    q_ready: list[float]
    tcp_ready: list[float]
    gripper: dict[str, float]
    collision_force_N: float
    collect_stiffness: list[float]
    encoder: dict[str, float]
    torque_sensor: dict[str, float]
    raw: dict[str, Any] = field(default_factory=dict, compare=False, repr=False)


def _quat_rotx(alpha: float) -> list[float]:
    return [math.cos(alpha / 2), math.sin(alpha / 2), 0.0, 0.0]


def _from_dh(dh: list[list[float]]) -> tuple[list, list, list]:
    """Modified DH row (a, d, alpha): T = RotX(alpha) TransX(a) TransZ(d) RotZ(theta).

    RotX and TransX commute, so the child body sits at (a, -sin(alpha) d, cos(alpha) d)
    rotated by RotX(alpha) and its hinge is its own z axis.
    """
    pos, quat, axes = [], [], []
    for a, d, alpha in dh:
        pos.append([a, -math.sin(alpha) * d, math.cos(alpha) * d])
        quat.append(_quat_rotx(alpha))
        axes.append([0.0, 0.0, 1.0])
    return pos, quat, axes


def conf_dir():
    return files("snapfit") / "conf"


def load_catalog_entry(group: str, name: str, known: tuple[str, ...]) -> dict[str, Any]:
    """``conf/<group>/<name>.yaml`` resolved to a dict (robots, parts)."""
    path = conf_dir() / group / f"{name}.yaml"
    if not path.is_file():
        raise SnapfitError(f"unknown {group} {name!r}; known: {', '.join(known)}")
    c = OmegaConf.to_container(OmegaConf.load(str(path)), resolve=True)
    assert isinstance(c, dict)
    return c


@cache
def load_robot(name: str) -> RobotSpec:
    return robot_from_dict(load_catalog_entry("robot", name, ROBOTS))


def _sensor_value(v):
    """A sensor-model constant from YAML: a flag, a number, or one number per joint."""
    if isinstance(v, bool):
        return v
    if isinstance(v, (list, tuple)):
        return tuple(float(x) for x in v)
    return float(v)


def robot_from_dict(c: dict[str, Any]) -> RobotSpec:
    if "dh" in c:
        pos, quat, axes = _from_dh(c["dh"])
    else:
        pos = [list(map(float, j["pos"])) for j in c["chain"]]
        quat = [[1.0, 0.0, 0.0, 0.0] for _ in c["chain"]]
        axes = [list(map(float, j["axis"])) for j in c["chain"]]
    n = len(pos)
    for key in ("link_mass", "link_radius", "joint_range", "torque_limit", "damping"):
        if len(c[key]) != n:
            raise SnapfitError(f"robot {c['name']}: {key} has {len(c[key])} entries, need {n}")
    return RobotSpec(
        name=c["name"],
        n_joints=n,
        body_pos=pos,
        body_quat=quat,
        axes=axes,
        flange_d=float(c["flange_d"]),
        link_mass=[float(x) for x in c["link_mass"]],
        link_radius=[float(x) for x in c["link_radius"]],
        joint_range=[[float(a), float(b)] for a, b in c["joint_range"]],
        torque_limit=[float(x) for x in c["torque_limit"]],
        damping=[float(x) for x in c["damping"]],
        frictionloss=[float(x) for x in c["frictionloss"]],
        armature=[float(x) for x in c["armature"]],
        q_ready=[float(x) for x in c["q_ready"]],
        tcp_ready=[float(x) for x in c["tcp_ready"]],
        gripper={k: float(v) for k, v in c["gripper"].items()},
        collision_force_N=float(c["collision_force_N"]),
        collect_stiffness=[float(x) for x in c["collect_stiffness"]],
        encoder={k: _sensor_value(v) for k, v in c["encoder"].items()},
        torque_sensor={k: _sensor_value(v) for k, v in c["torque_sensor"].items()},
        raw=c,
    )


def _v(x) -> str:
    return " ".join(f"{float(v):.9g}" for v in x)


@dataclass(frozen=True)
class ArmXml:
    body_xml: str
    actuator_xml: str
    sensor_xml: str

    def __iter__(self):
        return iter((self.body_xml, self.actuator_xml, self.sensor_xml))


def _gripper_xml(spec: RobotSpec, p: str, payload_xml: str) -> str:
    g = spec.gripper
    hl, tl = g["hand_length"], g["tool_length"]
    # Hand (with accelerometer and gripper-mounted microphone) -> load cell -> fingers
    # + payload. The load cell body's subtree is the "tool" whose weight is removed.
    return f"""
<body name="{p}hand" pos="0 0 {spec.flange_d:.9g}" gravcomp="1">
  <geom type="box" size="0.03 0.09 0.025" pos="0 0 {hl / 2:.9g}" mass="{g["hand_mass"]:.9g}"
        contype="0" conaffinity="0" rgba=".9 .9 .9 1"/>
  <site name="{p}acc" pos="0.032 0 {hl * 0.6:.9g}" size="0.005"/>
  <site name="{p}mic_gripper" pos="-0.032 0 {hl * 0.6:.9g}" size="0.005"/>
  <body name="{p}loadcell" pos="0 0 {hl:.9g}" gravcomp="1">
    <site name="{p}loadcell" pos="0 0 0" size="0.006"/>
    <geom type="cylinder" size="0.018 0.006" pos="0 0 0.006" mass="{g["loadcell_mass"]:.9g}"
          contype="0" conaffinity="0" rgba=".2 .4 .8 1"/>
    <geom type="box" size="0.005 0.010 {tl / 2:.9g}" pos="0 0.013 {tl / 2:.9g}"
          mass="{g["finger_mass"]:.9g}" contype="0" conaffinity="0" rgba=".3 .3 .3 1"/>
    <geom type="box" size="0.005 0.010 {tl / 2:.9g}" pos="0 -0.013 {tl / 2:.9g}"
          mass="{g["finger_mass"]:.9g}" contype="0" conaffinity="0" rgba=".3 .3 .3 1"/>
    <site name="{p}fsr0" pos="0 0.008 {tl * 0.8:.9g}" size="0.004"/>
    <site name="{p}fsr1" pos="0 -0.008 {tl * 0.8:.9g}" size="0.004"/>
    <site name="{p}mic_interface" pos="0 0 {tl * 0.9:.9g}" size="0.004"/>
    <site name="{p}ee" pos="0 0 {tl:.9g}" size="0.004"/>
    {payload_xml}
  </body>
</body>"""


def arm_xml(
    spec: RobotSpec,
    prefix: str = "",
    base_pos=(0.0, 0.0, 0.0),
    base_quat=(1.0, 0.0, 0.0, 0.0),
    payload_xml: str = "",
) -> ArmXml:
    """MJCF fragments of one arm (see the module docstring for the names).

    ``payload_xml`` (a held part or mate) is placed inside the load-cell body, whose frame
    has z along the tool axis; the tool tip ``<prefix>ee`` is at
    ``(0, 0, spec.gripper["tool_length"])`` in that frame.
    """
    p = prefix
    n = spec.n_joints
    lines = [f'<body name="{p}base" pos="{_v(base_pos)}" quat="{_v(base_quat)}">']
    lines.append(
        '<geom type="cylinder" size="0.08 0.03" pos="0 0 0.03" mass="4" contype="0" '
        'conaffinity="0" rgba=".5 .5 .5 1"/>'
    )
    depth = 1
    for j in range(n):
        nxt = spec.body_pos[j + 1] if j + 1 < n else [0.0, 0.0, spec.flange_d]
        r = spec.link_radius[j]
        lo, hi = spec.joint_range[j]
        lines.append(
            f'<body name="{p}link{j}" pos="{_v(spec.body_pos[j])}" '
            f'quat="{_v(spec.body_quat[j])}" gravcomp="1">'
        )
        lines.append(
            f'<joint name="{p}j{j}" type="hinge" axis="{_v(spec.axes[j])}" '
            f'range="{lo:.9g} {hi:.9g}" limited="true" damping="{spec.damping[j]:.9g}" '
            f'frictionloss="{spec.frictionloss[j]:.9g}" armature="{spec.armature[j]:.9g}" '
            f'actuatorfrcrange="{-spec.torque_limit[j]:.9g} {spec.torque_limit[j]:.9g}" '
            'actuatorgravcomp="true"/>'
        )
        length = float(np.linalg.norm(nxt))
        if length > 1e-6:
            geom = f'type="capsule" fromto="0 0 0 {_v(nxt)}" size="{r:.9g}"'
        else:
            geom = f'type="sphere" size="{r:.9g}"'
        lines.append(
            f'<geom {geom} mass="{spec.link_mass[j]:.9g}" contype="0" conaffinity="0" '
            'rgba=".95 .95 .95 1"/>'
        )
        depth += 1
    lines.append(_gripper_xml(spec, p, payload_xml))
    lines += ["</body>"] * depth
    # Mocap target frame of the Cartesian impedance (moved by the controller).
    lines.append(
        f'<body name="{p}target" mocap="true"><site name="{p}ref" size="0.004" '
        'rgba="1 0 0 .3"/></body>'
    )
    body = "\n".join(lines)

    acts = []
    for k, ax in enumerate(IMP_AXES):
        gear = [0.0] * 6
        gear[k] = 1.0
        # unit gains at build time; CartesianImpedance writes the real kp/kv at run time.
        acts.append(
            f'<general name="{p}imp_{ax}" site="{p}ee" refsite="{p}ref" gear="{_v(gear)}" '
            'dyntype="none" gaintype="fixed" biastype="affine" gainprm="1" biasprm="0 -1 -1"/>'
        )
    sens = [f'<jointpos joint="{p}j{j}"/>' for j in range(n)]
    sens += [f'<jointvel joint="{p}j{j}"/>' for j in range(n)]
    sens += [f'<jointactuatorfrc joint="{p}j{j}"/>' for j in range(n)]
    sens += [
        f'<force site="{p}loadcell"/>',
        f'<torque site="{p}loadcell"/>',
        f'<accelerometer site="{p}acc"/>',
    ]
    return ArmXml(body, "\n".join(acts), "\n".join(sens))


def sensor_layout(n_joints: int) -> dict[str, slice]:
    """Slices of one arm's block in ``data.sensordata`` (order of ``arm_xml``'s sensors)."""
    n = n_joints
    return {
        "qpos": slice(0, n),
        "qvel": slice(n, 2 * n),
        "tau_act": slice(2 * n, 3 * n),
        "force": slice(3 * n, 3 * n + 3),
        "torque": slice(3 * n + 3, 3 * n + 6),
        "acc": slice(3 * n + 6, 3 * n + 9),
    }


def sensor_count(n_joints: int) -> int:
    return 3 * n_joints + 9
