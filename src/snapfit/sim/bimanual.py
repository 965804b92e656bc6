"""Bimanual world: FR3-like arm 1 holds the mate (e.g. the eyewear frame), Heal-like arm 2
inserts the part (e.g. the lens); the arms face each other across the work cell.

Built from the sim engineer's pieces (``robots.arm_xml``, ``impedance.CartesianImpedance``,
``parts.SnapLaw``, ``sensors.JointEncoder``), nothing re-modelled here:

* both parts are free bodies that start on fixtures (a weld to the world); a grasp is a
  weld equality between the arm's load-cell body and the part, activated at pick-up while
  the fixture weld is released (``grasp``);
* conventions as in ``snapfit.sim.world``: the part body's origin is its interface point,
  the mate body's origin is the groove entry, the insertion direction ``u`` points from
  the part into the mate (here: the mate's tool axis reversed), depth
  ``x = (p_part - p_mate) . u``; the snap law's axial and lateral forces go to the two
  part bodies with ``xfrc_applied`` (equal and opposite), so the arms feel them through
  the grasp welds;
* the holding arm's joint velocities are measured the way the dataset's are
  (``JointEncoder``: first-order velocity filter, noise, latency, the same anti-alias
  decimator), streamed block by block at 100 Hz for the detector.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from snapfit.sim import sensors
from snapfit.sim.impedance import CartesianImpedance
from snapfit.sim.latches import make_law, tilt_coupling
from snapfit.sim.layout import Layout
from snapfit.sim.pad import FAR_M, PHYSICS_STEP_S, LawDamper, damper_xml, friction_xml, slide_xml
from snapfit.sim.parts import PartSpec
from snapfit.sim.robots import RobotSpec, arm_xml, load_robot

TIMESTEP = PHYSICS_STEP_S  # 1 kHz physics (design; one value for both worlds and the law)
HOLD, INSERT = 0, 1  # arm indices: arm 1 of the paper holds, arm 2 inserts
PREFIX = ("fr3/", "heal/")
# Grasp / fixture welds: the parts weigh grams, so the weld must be stiff in acceleration
# terms to keep them within ~0.1 mm under the ~10 N snap forces (assumed, tested).
WELD_SOLREF = "0.002 1"
WELD_SOLIMP = "0.99 0.999 0.001"
# A part on grasp pads (``sim/pad.py``): the body on arm 2's pad joint carries the part's
# mass, less this much that its free body keeps for the fixture phase; the grasp welds the
# two. (A light pad body welded to the part is unstable on its spring at the 1 ms step: the
# weld does not lend it the part's inertia.) So the hand carries the part's weight before
# the pick-up too (0.1 N: negligible next to the arm's); after it, the mass on the pads is
# the part's.
PART_FREE_KG = 0.001

_GEOM_TYPES = {
    int(mujoco.mjtGeom.mjGEOM_SPHERE): "sphere",
    int(mujoco.mjtGeom.mjGEOM_CAPSULE): "capsule",
    int(mujoco.mjtGeom.mjGEOM_CYLINDER): "cylinder",
    int(mujoco.mjtGeom.mjGEOM_BOX): "box",
    int(mujoco.mjtGeom.mjGEOM_ELLIPSOID): "ellipsoid",
}


def _v(x: Any) -> str:
    return " ".join(f"{float(a):.9g}" for a in x)


def perpendicular(z: np.ndarray) -> np.ndarray:
    """A unit vector perpendicular to ``z``: 'down' for a horizontal z, world +x for a
    vertical one (so a tool pointing down gets the data-collection world's TOOL_DOWN)."""
    ref = np.array([0.0, 0.0, -1.0]) if abs(z[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    x = ref - z * (ref @ z)
    return x / np.linalg.norm(x)


def quat_tool_along(direction: np.ndarray) -> np.ndarray:
    """wxyz rotating the tool z axis onto ``direction``, the tool x axis along
    :func:`perpendicular` (grippers 'upright' for a horizontal axis)."""
    z = np.asarray(direction, float) / np.linalg.norm(direction)
    x = perpendicular(z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.column_stack([x, y, z]).ravel())
    return q


def _part_body(name: str, pos: np.ndarray, quat: np.ndarray, mass: float, geoms: str) -> str:
    return (
        f'<body name="{name}" pos="{_v(pos)}" quat="{_v(quat)}"><freejoint name="{name}"/>'
        f'<inertial pos="0 0 0" mass="{mass:.9g}" diaginertia="2e-6 2e-6 2e-6"/>{geoms}</body>'
    )


def build_xml(
    hold: RobotSpec, insert: RobotSpec, part: PartSpec, lay: Layout
) -> tuple[str, np.ndarray]:
    """MJCF of the cell, plus u (the insertion direction, world)."""
    face = np.array(lay.base_insert, float) - np.array(lay.base_hold, float)
    yaw = np.arctan2(face[1], face[0])  # arm 1 faces arm 2
    if lay.insert_axis is not None:  # the part moves along u into the mate
        u = np.asarray(lay.insert_axis, float)
    else:  # along the line between the bases, from arm 2 towards arm 1
        u = -face * np.array([1.0, 1.0, 0.0])
    u = u / np.linalg.norm(u)
    q_base_hold = [np.cos(yaw / 2), 0, 0, np.sin(yaw / 2)]
    q_base_ins = [np.cos((yaw + np.pi) / 2), 0, 0, np.sin((yaw + np.pi) / 2)]
    tl = [s.gripper["tool_length"] for s in (hold, insert)]
    a1 = arm_xml(hold, PREFIX[HOLD], lay.base_hold, q_base_hold)
    pad_body = ""
    if part.pad is not None:  # arm 2's fingertips: a body on the pad joint at the tool tip
        pn = f"{PREFIX[INSERT]}pad"
        pad_body = (
            f'<body name="{pn}" pos="0 0 {tl[1]:.9g}">{slide_xml(pn, part.pad, part.mass_kg)}'
            f'<site name="{pn}_if"/>'
            f'<inertial pos="0 0 0" mass="{part.mass_kg - PART_FREE_KG:.9g}" '
            'diaginertia="2e-6 2e-6 2e-6"/></body>'
        )
    a2 = arm_xml(insert, PREFIX[INSERT], lay.base_insert, q_base_ins, payload_xml=pad_body)
    # Parts start on their fixtures, oriented like the gripper that will take them.
    q_mate = quat_tool_along(-u)  # arm 1's tool axis points at arm 2
    q_part = quat_tool_along(u)
    md = lay.mate_depth_mm * 1e-3
    # Mate (frame): its origin is the groove entry, md ahead of arm 1's tool tip; a rim of
    # four bars around the opening plus the plate the gripper holds.
    rim = "".join(
        f'<geom type="box" size="{_v(s)}" pos="{_v(p)}" contype="0" conaffinity="0" mass="0" '
        f'rgba=".15 .15 .18 1"/>'
        for s, p in (
            ((0.004, 0.024, 0.004), (0.024, 0, -0.004)),
            ((0.004, 0.024, 0.004), (-0.024, 0, -0.004)),
            ((0.024, 0.004, 0.004), (0, 0.024, -0.004)),
            ((0.024, 0.004, 0.004), (0, -0.024, -0.004)),
            ((0.006, 0.006, md / 2), (0, -0.024, -md / 2 - 0.004)),
        )
    )
    mate_pos = np.array(lay.fixture_hold) + md * (-u)
    part_geoms = (
        '<geom type="cylinder" size="0.02 0.0015" pos="0 0 -0.0015" contype="0" '
        'conaffinity="0" mass="0" rgba=".55 .75 .95 .7"/>'
    )
    if part.pad is not None:  # the law's damper acts between the part and the mate's entry,
        # its dry friction on a tendon to a site deep along u (the mate's -z: sim/pad.py)
        rim += f'<site name="mate_if"/><site name="mate_far" pos="0 0 {-FAR_M:g}"/>'
    bodies = _part_body("mate", mate_pos, q_mate, part.mate_mass_kg, rim)
    m_free = part.mass_kg if part.pad is None else PART_FREE_KG
    bodies += _part_body("part", np.array(lay.fixture_insert), q_part, m_free, part_geoms)
    stands = "".join(
        f'<geom type="cylinder" size="0.03 {h / 2:.9g}" pos="{p[0]:.9g} {p[1]:.9g} {h / 2:.9g}" '
        'contype="0" conaffinity="0" rgba=".6 .5 .4 1"/>'
        for p, h in (
            (lay.fixture_hold, lay.fixture_hold[2] - 0.03),
            (lay.fixture_insert, lay.fixture_insert[2] - 0.03),
        )
    )
    # Grasp welds: the part's pose in the load-cell frame is the tool tip (mate: its entry
    # md further along the tool axis); fixture welds keep the model's initial poses.
    if part.pad is None:
        insert_grip = f'body1="{PREFIX[INSERT]}loadcell" relpose="0 0 {tl[1]:.9g} 1 0 0 0"'
        pad_lock = ""
    else:  # on the pads: welded to the pad body, whose joint is locked until the insertion
        # phase (an empty gripper's pad, or one the weld is still pulling onto the part, is
        # too light for the 1 ms step)
        insert_grip = f'body1="{PREFIX[INSERT]}pad" relpose="0 0 0 1 0 0 0"'
        pad_lock = (
            f'<joint name="pad_lock" joint1="{PREFIX[INSERT]}pad" solref="{WELD_SOLREF}" '
            f'solimp="{WELD_SOLIMP}"/>'
        )
    eq = (
        f'<weld name="grasp_hold" body1="{PREFIX[HOLD]}loadcell" body2="mate" active="false" '
        f'relpose="0 0 {tl[0] + md:.9g} 1 0 0 0" solref="{WELD_SOLREF}" solimp="{WELD_SOLIMP}"/>'
        f'<weld name="grasp_insert" {insert_grip} body2="part" active="false" '
        f'solref="{WELD_SOLREF}" solimp="{WELD_SOLIMP}"/>'
        f'<weld name="fixture_hold" body1="mate" solref="{WELD_SOLREF}" solimp="{WELD_SOLIMP}"/>'
        f'<weld name="fixture_insert" body1="part" solref="{WELD_SOLREF}" '
        f'solimp="{WELD_SOLIMP}"/>{pad_lock}'
    )
    # u is -z of the mate's frame: the damper's gear
    damper = "" if part.pad is None else damper_xml("law_damper", f"{pn}_if", "mate_if", -1.0)
    tendon = "" if part.pad is None else friction_xml("law_friction", f"{pn}_if", "mate_far")
    xml = f"""<mujoco model="snapfit-bimanual-{part.name}">
<compiler angle="radian" autolimits="true"/>
<option timestep="{TIMESTEP}" integrator="implicitfast" gravity="0 0 -9.81">
  <flag contact="disable"/>
</option>
<worldbody>
<light pos="0.5 0 3" dir="0 0 -1"/>
<geom type="plane" size="2 2 0.1" contype="0" conaffinity="0" rgba=".85 .85 .85 1"/>
{stands}
{a1.body_xml}
{a2.body_xml}
{bodies}
</worldbody>
<equality>{eq}</equality>
{tendon}
<actuator>
{a1.actuator_xml}
{a2.actuator_xml}
{damper}
</actuator>
<sensor>
{a1.sensor_xml}
{a2.sensor_xml}
</sensor>
</mujoco>"""
    return xml, u


def solve_ik(
    model: mujoco.MjModel,
    spec: RobotSpec,
    prefix: str,
    pos: np.ndarray,
    quat: np.ndarray,
    iters: int = 500,
    seed: np.ndarray | None = None,
) -> np.ndarray:
    """Joint angles putting ``<prefix>ee`` at pose (pos, quat wxyz): damped least squares
    from ``seed`` (default ``q_ready``) with a null-space posture pull towards it, joint
    limits respected."""
    data = mujoco.MjData(model)
    n = spec.n_joints
    jid = model.joint(f"{prefix}j0").id
    qa, da = int(model.jnt_qposadr[jid]), int(model.jnt_dofadr[jid])
    site = model.site(f"{prefix}ee").id
    q_ready = np.array(spec.q_ready if seed is None else seed, float)
    q = q_ready.copy()
    lo = np.array([r[0] for r in spec.joint_range]) + 1e-3
    hi = np.array([r[1] for r in spec.joint_range]) - 1e-3
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    Rg = np.empty(9)
    mujoco.mju_quat2Mat(Rg, np.asarray(quat, float))
    Rg = Rg.reshape(3, 3)
    err = np.ones(6)
    for _ in range(iters):
        data.qpos[qa : qa + n] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        R = data.site_xmat[site].reshape(3, 3)
        e_r = 0.5 * sum(np.cross(R[:, k], Rg[:, k]) for k in range(3))
        err = np.concatenate([pos - data.site_xpos[site], e_r])
        if np.linalg.norm(err) < 1e-10:
            break
        mujoco.mj_jacSite(model, data, jacp, jacr, site)
        J = np.vstack([jacp[:, da : da + n], jacr[:, da : da + n]])
        step = np.clip(J.T @ np.linalg.solve(J @ J.T + 1e-6 * np.eye(6), err), -0.2, 0.2)
        step += (np.eye(n) - np.linalg.pinv(J) @ J) @ (0.1 * (q_ready - q))
        q = np.clip(q + step, lo, hi)
    if np.linalg.norm(err) > 1e-5:
        raise RuntimeError(f"IK for {prefix}ee did not converge (error {np.linalg.norm(err):.2e})")
    return q


class StreamingJointVel:
    """``sensors.JointEncoder``'s velocity path, causal and block-wise at 100 Hz.

    The chain is linear and causal: first-order velocity filter -> + noise -> latency
    (integer ms) -> the shared anti-alias SOS filter -> every 10th sample. Per channel it
    is one small state-space system, so a 10-sample block is two tiny matrix products
    (``P``, ``Qu``, ``Qn`` composed once), the same numbers as the batch
    ``JointEncoder.process`` up to rounding; sample n is the value at t = n/100 s.
    """

    def __init__(self, enc: sensors.JointEncoder, n: int, rng: np.random.Generator) -> None:
        self.enc, self.n, self.rng = enc, n, rng
        self._a = float(np.exp(-2 * np.pi * enc.vel_cutoff_hz / sensors.PHYS_HZ))
        self._sos = sensors.decimate.sos()
        self._lat = int(round(enc.latency_ms))
        self.ns = 1 + self._lat + 2 * len(self._sos)
        r = sensors.RATIO
        # compose the block map by linearity: apply the scalar recursion to unit inputs
        cols = [self._block(np.eye(self.ns)[k], np.zeros(r), np.zeros(r)) for k in range(self.ns)]
        self.P = np.stack([c[0] for c in cols], 1)
        self.cS = np.array([c[1] for c in cols])
        cu = [self._block(np.zeros(self.ns), np.eye(r)[k], np.zeros(r)) for k in range(r)]
        cn = [self._block(np.zeros(self.ns), np.zeros(r), np.eye(r)[k]) for k in range(r)]
        self.Qu, self.cu = np.stack([c[0] for c in cu], 1), np.array([c[1] for c in cu])
        self.Qn, self.cn = np.stack([c[0] for c in cn], 1), np.array([c[1] for c in cn])
        one = [self._step(np.eye(self.ns)[k], 0.0, 0.0)[0] for k in range(self.ns)]
        P1 = np.stack(one, 1)
        B1 = self._step(np.zeros(self.ns), 1.0, 0.0)[0]
        self._steady = np.linalg.solve(np.eye(self.ns) - P1, B1)  # state at rest on input 1
        self.S: np.ndarray | None = None

    def _step(self, S: np.ndarray, u: float, noise: float) -> tuple[np.ndarray, float]:
        """One 1 kHz sample of the chain on a state vector (scalar channel)."""
        S = S.copy()
        v = self._a * S[0] + (1 - self._a) * u  # lfilter([1-a], [1, -a])
        S[0] = v
        m = v + noise
        if self._lat:
            line = S[1 : 1 + self._lat]
            x = line[0]
            S[1 : 1 + self._lat] = np.append(line[1:], m)
        else:
            x = m
        k = 1 + self._lat
        for b0, b1, b2, _, a1, a2 in self._sos:  # transposed direct form II, like sosfilt
            z1, z2 = S[k], S[k + 1]
            y = b0 * x + z1
            S[k] = b1 * x - a1 * y + z2
            S[k + 1] = b2 * x - a2 * y
            x = y
            k += 2
        return S, float(x)

    def _block(self, S: np.ndarray, u: np.ndarray, noise: np.ndarray) -> tuple[np.ndarray, float]:
        y0 = 0.0
        for j in range(len(u)):
            S, y = self._step(S, float(u[j]), float(noise[j]))
            if j == 0:
                y0 = y
        return S, y0

    def push(self, block: np.ndarray) -> np.ndarray:
        """``block``: [10, n] true joint velocities at 1 kHz -> one 100 Hz sample [n]."""
        if self.S is None:  # start at rest on the first value, like the batch filters
            self.S = self._steady[:, None] * block[0][None, :]
        noise = self.rng.normal(0.0, self.enc.vel_noise_rad_s, block.shape)
        y = self.cS @ self.S + self.cu @ block + self.cn @ noise
        self.S = self.P @ self.S + self.Qu @ block + self.Qn @ noise
        return y


@dataclass
class Interface:
    """Relative state of the part in the mate (the snap law's inputs and outputs)."""

    depth: float = -1.0  # m
    vel: float = 0.0  # m/s
    lat: tuple[float, float] = (0.0, 0.0)  # m, part offset in the mate's x/y
    force: float = 0.0  # N, axial
    lat_force: tuple[float, float] = (0.0, 0.0)
    tilt: float = 0.0  # rad, part axis vs mate axis


@dataclass
class BimanualWorld:
    """The cell plus its two impedance controllers and the insertion's snap law."""

    part: PartSpec
    layout: Layout = field(default_factory=Layout)
    robots: tuple[str, str] = ("fr3", "heal")
    stick_slip: bool = False

    def __post_init__(self) -> None:
        self.specs = tuple(load_robot(r) for r in self.robots)
        xml, self.u = build_xml(self.specs[HOLD], self.specs[INSERT], self.part, self.layout)
        self.xml = xml
        # Tool orientations, held along the whole task: arm 1's tool axis points at arm 2.
        self.quat = (quat_tool_along(-self.u), quat_tool_along(self.u))
        self.model = mujoco.MjModel.from_xml_string(xml)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.ctl = [
            CartesianImpedance(m, self.data, self.specs[i], prefix=PREFIX[i]) for i in (0, 1)
        ]
        self.site = [m.site(f"{p}ee").id for p in PREFIX]
        self.mate, self.part_id = m.body("mate").id, m.body("part").id
        self.eq = {m.equality(i).name: i for i in range(m.neq)}
        jid = m.joint(f"{PREFIX[HOLD]}j0").id
        n = self.specs[HOLD].n_joints
        self.hold_dof = slice(int(m.jnt_dofadr[jid]), int(m.jnt_dofadr[jid]) + n)
        self.hold_qadr = slice(int(m.jnt_qposadr[jid]), int(m.jnt_qposadr[jid]) + n)
        on_pads = self.part.pad is not None
        self.law = make_law(self.part, stick_slip=self.stick_slip, dry_friction=on_pads)
        self.damper = None
        if on_pads:  # the part's mass and the law's force ride on the pads
            pn = f"{PREFIX[INSERT]}pad"
            self.damper = LawDamper.of(m, "law_damper", pn, "law_friction")
            self.part_id = m.body(pn).id  # its origin is the part's interface point
        # a multi-latch part: its latch points' depths and moment (sim/latches.py); the
        # mate's z faces the part, so its insertion axis is -z in its own frame
        self.tilted = tilt_coupling(self.law, self.part_id, self.mate, np.array([0.0, 0.0, -1.0]))
        self.iface = Interface()
        self.t = 0.0
        self.contact_on = False  # the snap law is evaluated only in the insertion phase

    # -- set-up -------------------------------------------------------------------------
    def place_arms(
        self,
        rest: tuple[np.ndarray, np.ndarray],
        work: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> None:
        """IK both arms to their rest poses (tool axes along the insertion line) and
        start the impedance targets there.

        ``work``: the poses the arms must work at (the assembly). The rest IK is then seeded
        from the work pose's solution, so each arm starts on the joint-space branch it
        inserts in. Seeded from ``q_ready`` instead, the Heal-like arm started wrist-flipped
        (forearm roll 2.0 rad, tool roll -2.2 rad), ran its tool roll into the -3.05 rad
        limit on the way and inserted ~22 mrad tilted whatever k_rot was (measured)."""
        d = self.data
        for i in (HOLD, INSERT):
            seed = None
            if work is not None:
                seed = solve_ik(
                    self.model, self.specs[i], PREFIX[i], np.asarray(work[i]), self.quat[i]
                )
            q = solve_ik(
                self.model, self.specs[i], PREFIX[i], np.asarray(rest[i]), self.quat[i], seed=seed
            )
            jid = self.model.joint(f"{PREFIX[i]}j0").id
            qa = int(self.model.jnt_qposadr[jid])
            d.qpos[qa : qa + len(q)] = q
            self.ctl[i].q_post = q.copy()  # the null-space posture: the IK solution
        mujoco.mj_forward(self.model, d)
        for c in self.ctl:
            c.hold_current()

    def grasp(self, arm: int) -> None:
        """Close the gripper: weld the part to the load cell, release the fixture."""
        name = ("hold", "insert")[arm]
        self.data.eq_active[self.eq[f"grasp_{name}"]] = 1
        self.data.eq_active[self.eq[f"fixture_{name}"]] = 0

    # -- state ----------------------------------------------------------------------------
    def ee_pos(self) -> np.ndarray:
        return np.stack([self.data.site_xpos[s] for s in self.site])

    def ee_quat(self, arm: int) -> np.ndarray:
        q = np.empty(4)
        mujoco.mju_mat2Quat(q, self.data.site_xmat[self.site[arm]])
        return q

    def hold_joint_vel(self) -> np.ndarray:
        return self.data.qvel[self.hold_dof]

    # -- physics --------------------------------------------------------------------------
    def _interface(self) -> None:
        """Snap law between part and mate, applied as equal and opposite forces."""
        d = self.data
        R = d.xmat[self.mate].reshape(3, 3)
        u = -R[:, 2]  # into the mate: against its opening (the mate's z faces the part)
        rel = d.xpos[self.part_id] - d.xpos[self.mate]
        x = float(rel @ u)
        lat_x, lat_y = float(rel @ R[:, 0]), float(rel @ R[:, 1])
        if self.damper is None:  # linear part of cvel: at the com of these free bodies
            v = float((d.cvel[self.part_id, 3:] - d.cvel[self.mate, 3:]) @ u)
        else:  # on pads: the velocity the law's damper acts on
            v = float(d.actuator_velocity[self.damper.actuator])
        # the part's axis (its z, along u when aligned) against the mate's: Whitney's tilt
        zp = d.xmat[self.part_id].reshape(3, 3)[:, 2]
        tilt = float(np.arccos(min(1.0, max(-1.0, float(zp @ u)))))
        if self.tilted is not None:
            self.tilted.before(d)
        f, fx, fy = self.law.step(x, v, lat_x, lat_y, self.t, tilt)
        if self.tilted is not None:
            self.tilted.apply(d, 1.0, mate_is_mocap=False)  # arm 1 holds the mate
        it = self.iface
        it.tilt = tilt
        # the axial force includes the dry friction (on pads: the solver's, one step late)
        f_axial = f + (self.law.dry_N if self.damper is not None else 0.0)
        it.depth, it.vel, it.lat, it.force, it.lat_force = x, v, (lat_x, lat_y), f_axial, (fx, fy)
        F = -f * u + fx * R[:, 0] + fy * R[:, 1]  # on the part: pushed back out, centred
        if self.damper is not None:  # on arm 2's pads: the law's viscous part implicit,
            # its Coulomb friction as MuJoCo's dry friction (sim/pad.py)
            F = self.damper.explicit(self.model, d, F, self.law.last_damping, u, self.law.coulomb_N)
        d.xfrc_applied[self.part_id, :3] = F
        d.xfrc_applied[self.mate, :3] = -F

    def step(self) -> None:
        """One 1 kHz physics step with both controllers and the snap law."""
        m, d = self.model, self.data
        mujoco.mj_step1(m, d)
        self.ctl[HOLD].apply()
        self.ctl[INSERT].apply()
        if self.contact_on:
            if self.damper is not None and self.data.eq_active[self.eq["pad_lock"]]:
                # the pads carry only the part's weight in transport (micrometres); their
                # joint is freed for the insertion, once the grasp weld has long settled
                self.data.eq_active[self.eq["pad_lock"]] = 0
                self.damper.weigh(m, d)  # the part is on the mate's axis now (sim/pad.py)
            self._interface()
        mujoco.mj_step2(m, d)
        if self.contact_on and self.damper is not None:
            self.law.dry_N = self.damper.dry_force(d)
        self.t += TIMESTEP

    # -- for the episode log ------------------------------------------------------------
    def logged_bodies(self) -> list[int]:
        m = self.model
        return [b for b in range(1, m.nbody) if m.body_geomnum[b] > 0 and m.body_mocapid[b] < 0]

    def geoms_of(self, body: int) -> list[dict[str, Any]]:
        m = self.model
        out = []
        for g in range(int(m.body_geomadr[body]), int(m.body_geomadr[body] + m.body_geomnum[body])):
            typ = _GEOM_TYPES.get(int(m.geom_type[g]))
            if typ is None:
                continue
            size = {"sphere": 1, "capsule": 2, "cylinder": 2}.get(typ, 3)
            out.append(
                {
                    "type": typ,
                    "size": [float(s) for s in m.geom_size[g][:size]],
                    "pos": [float(s) for s in m.geom_pos[g]],
                    "quat": [float(s) for s in m.geom_quat[g]],
                    "rgba": [float(s) for s in m.geom_rgba[g]],
                }
            )
        return out
