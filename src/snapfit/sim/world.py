"""Single-arm data-collection world: one arm, one part/mate pair, role insert or hold.

* ``insert`` (the paper's data): the arm holds the part; the mate is fixed (a mocap body).
* ``hold``: the arm holds the mate; an external pusher (a stiff linear stage: slide joint +
  position servo) drives the part into it — for studying a detector's domain shift.

Both: the part body's origin is its interface point, the mate body's origin its entry, and
the insertion direction ``u`` points from the part into the mate, so the depth is
``x = (p_part - p_mate) . u`` (0 at first contact). The snap law's forces are applied with
``xfrc_applied`` to the part and, reversed, to the mate.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import mujoco
import numpy as np

from snapfit.sim.pad import PHYSICS_STEP_S, LawDamper, damper_xml, friction_xml, slide_xml
from snapfit.sim.part_catalog import load_part
from snapfit.sim.parts import PartSpec
from snapfit.sim.robots import RobotSpec, arm_xml, load_robot, sensor_count

TIMESTEP = PHYSICS_STEP_S  # 1 kHz physics (design; one value for both worlds and the law)
PUSHER_KP = 3.0e4  # linear stage servo stiffness [N/m], assumed
PUSHER_MASS = 0.3  # stage carriage [kg], assumed
TOOL_DOWN = np.array([0.0, 1.0, 0.0, 0.0])  # quat: rotation pi about x -> tool z points down


@dataclass
class World:
    robot: RobotSpec
    part: PartSpec
    role: str
    model: mujoco.MjModel
    q_ready: np.ndarray
    tcp_ready: np.ndarray
    part_body: int
    mate_body: int
    mate_mocap: int  # -1 in the hold role
    pusher_mocap: int  # -1 in the insert role
    pusher_act: int
    loadcell_site: int
    tool_mass: float  # subtree mass below the load cell (removed from its reading)
    n_arm_sensors: int
    # role insert, a part on grasp pads (sim/pad.py): the law's viscous part, implicit
    damper: LawDamper | None = None


def _payload(
    name: str, mass: float, radius: float, tool_length: float, rgba: str, joint: str = ""
) -> str:
    # The body origin is the interface point; the mass sits there too so that
    # xfrc_applied (applied at the body's centre of mass) acts at the interface.
    return (
        f'<body name="{name}" pos="0 0 {tool_length:.9g}">{joint}'
        f'<inertial pos="0 0 0" mass="{mass:.9g}" diaginertia="1e-6 1e-6 1e-6"/>'
        f'<geom type="cylinder" size="{radius} 0.01" pos="0 0 -0.01" contype="0" '
        f'conaffinity="0" mass="0" rgba="{rgba}"/></body>'
    )


def build_xml(robot: RobotSpec, part: PartSpec, role: str) -> str:
    tl = robot.gripper["tool_length"]
    extra_act = tendon = mate_far = ""
    if role == "insert":
        # held on the grasp pads (if the part has them): a slide joint along the tool axis
        joint = ""
        if part.pad is not None:  # its site carries the law's damper (the mate is fixed)
            joint = slide_xml("pad", part.pad, part.mass_kg) + '<site name="part_if"/>'
            extra_act = damper_xml("law_damper", "part_if", None, 1.0)
            # its dry friction: a tendon to a site FAR_M along u in the mate (the trial
            # places it: ``LawDamper.aim``; sim/pad.py)
            tendon = friction_xml("law_friction", "part_if", "mate_far")
            mate_far = '<site name="mate_far"/>'
        payload = _payload("part", part.mass_kg, 0.008, tl, ".9 .3 .2 1", joint)
        other = (
            '<body name="mate" mocap="true"><geom type="cylinder" size="0.012 0.02" '
            f'pos="0 0 -0.02" contype="0" conaffinity="0" rgba=".2 .7 .3 1"/>{mate_far}</body>'
        )
    else:
        payload = _payload("mate", part.mate_mass_kg, 0.012, tl, ".2 .7 .3 1")
        other = (
            '<body name="pusher_base" mocap="true">'
            f'<body name="pusher"><joint name="pusher" type="slide" axis="0 0 1" '
            'damping="0"/>'
            f'<geom type="box" size="0.01 0.01 0.04" pos="0 0 -0.05" mass="{PUSHER_MASS}" '
            'contype="0" conaffinity="0"/>'
            f'<body name="part"><inertial pos="0 0 0" mass="{part.mass_kg:.9g}" '
            'diaginertia="1e-6 1e-6 1e-6"/></body></body></body>'
        )
        kv = 2.0 * np.sqrt(PUSHER_KP * (PUSHER_MASS + part.mass_kg))
        extra_act = f'<position name="pusher" joint="pusher" kp="{PUSHER_KP}" kv="{kv:.6g}"/>'
    body, act, sens = arm_xml(robot, "", payload_xml=payload)
    # world z of the load-cell frame, for removing the tool weight from its reading
    sens += (
        '\n<framexaxis objtype="site" objname="loadcell"/>'
        '<frameyaxis objtype="site" objname="loadcell"/>'
        '<framezaxis objtype="site" objname="loadcell"/>'
    )
    return f"""<mujoco model="snapfit-{robot.name}-{part.name}-{role}">
<compiler angle="radian" inertiafromgeom="true" autolimits="true"/>
<option timestep="{TIMESTEP}" integrator="implicitfast" gravity="0 0 -9.81">
  <flag contact="disable"/>
</option>
<worldbody>
<light pos="0 0 3" dir="0 0 -1"/>
<geom type="plane" size="2 2 0.1" contype="0" conaffinity="0" rgba=".8 .8 .8 1"/>
{body}
{other}
</worldbody>
{tendon}
<actuator>
{act}
{extra_act}
</actuator>
<sensor>
{sens}
</sensor>
</mujoco>"""


def solve_ready(
    model: mujoco.MjModel,
    spec: RobotSpec,
    prefix: str = "",
    tcp: np.ndarray | None = None,
    axis: np.ndarray | None = None,
) -> np.ndarray:
    """Joint angles putting ``<prefix>ee`` at ``tcp`` (base frame; default ``tcp_ready``)
    with the tool axis along ``axis`` (world; default straight down), by damped least
    squares from ``q_ready``, posture-regularised."""
    data = mujoco.MjData(model)
    n = spec.n_joints
    jid = model.joint(f"{prefix}j0").id
    qa, da = int(model.jnt_qposadr[jid]), int(model.jnt_dofadr[jid])
    site = model.site(f"{prefix}ee").id
    base = model.body(f"{prefix}base").id
    q = np.array(spec.q_ready, float)
    R_goal = np.empty(9)
    mujoco.mju_quat2Mat(R_goal, TOOL_DOWN)
    z_goal = R_goal.reshape(3, 3)[:, 2] if axis is None else np.asarray(axis, float)
    tcp_goal = np.array(spec.tcp_ready if tcp is None else tcp, float)
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    lo = np.array([r[0] for r in spec.joint_range])
    hi = np.array([r[1] for r in spec.joint_range])
    for _ in range(300):
        data.qpos[qa : qa + n] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        goal = data.xpos[base] + data.xmat[base].reshape(3, 3) @ tcp_goal
        e_p = goal - data.site_xpos[site]
        R = data.site_xmat[site].reshape(3, 3)
        # only the tool axis is constrained (roll about it is free: a 6-DoF arm's wrist
        # limits may not allow an arbitrary roll)
        e_r = np.cross(R[:, 2], z_goal)
        err = np.concatenate([e_p, e_r])
        if np.linalg.norm(err) < 1e-9:
            break
        mujoco.mj_jacSite(model, data, jacp, jacr, site)
        J = np.vstack([jacp[:, da : da + n], jacr[:, da : da + n]])
        dq = J.T @ np.linalg.solve(J @ J.T + 1e-6 * np.eye(6), err)
        # posture term in the null space keeps the arm near its usual elbow configuration
        N = np.eye(n) - np.linalg.pinv(J) @ J
        dq += N @ (0.1 * (np.array(spec.q_ready) - q))
        q = np.clip(q + dq, lo + 1e-3, hi - 1e-3)
    return q


@cache
def _ready(robot_name: str) -> tuple[np.ndarray, np.ndarray]:
    spec = load_robot(robot_name)
    m = mujoco.MjModel.from_xml_string(build_xml(spec, load_part("marker_cap"), "insert"))
    q = solve_ready(m, spec)
    d = mujoco.MjData(m)
    d.qpos[: spec.n_joints] = q
    mujoco.mj_kinematics(m, d)
    return q, d.site_xpos[m.site("ee").id].copy()


def build_world(robot: str | RobotSpec, part: str | PartSpec, role: str = "insert") -> World:
    spec = load_robot(robot) if isinstance(robot, str) else robot
    pspec = load_part(part) if isinstance(part, str) else part
    if role not in ("insert", "hold"):
        raise ValueError(f"role must be insert or hold, not {role!r}")
    model = mujoco.MjModel.from_xml_string(build_xml(spec, pspec, role))
    q, tcp = _ready(spec.name)
    pb, mb = model.body("part").id, model.body("mate").id
    lc = model.body("loadcell").id
    return World(
        robot=spec,
        part=pspec,
        role=role,
        model=model,
        q_ready=q,
        tcp_ready=tcp,
        part_body=pb,
        mate_body=mb,
        mate_mocap=int(model.body_mocapid[mb]),
        pusher_mocap=int(model.body_mocapid[model.body("pusher_base").id])
        if role == "hold"
        else -1,
        pusher_act=model.actuator("pusher").id if role == "hold" else -1,
        loadcell_site=model.site("loadcell").id,
        tool_mass=float(model.body_subtreemass[lc]),
        n_arm_sensors=sensor_count(spec.n_joints),
        damper=LawDamper.of(model, "law_damper", "part", "law_friction")
        if role == "insert" and pspec.pad is not None
        else None,
    )
