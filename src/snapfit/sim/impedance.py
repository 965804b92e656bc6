"""Cartesian impedance control of one arm in a (possibly two-arm) MuJoCo model.

tau = J^T (K e - D v)  +  g(q)  +  C(q, qd) qd  +  N^T tau_posture,  |tau_i| <= limit_i

Why it is fast (design target: a controlled step within 3x of a bare ``mj_step``): the
``J^T (K e - D v)`` term is computed inside MuJoCo by six ``general`` actuators with a
site transmission (``<prefix>ee`` relative to ``<prefix>ref``, the mocap target frame):
their length is the pose error in the target frame and their bias ``-kp*length - kv*vel``
is exactly the per-axis spring/damper, so K and D are model parameters
(``actuator_biasprm``) that can be changed at run time, and ``implicitfast`` integrates
the damping implicitly. Gravity is compensated by MuJoCo's ``gravcomp`` routed through the
actuators (``actuatorgravcomp``), so the joints' ``actuatorfrcrange`` clamps the sum of
impedance and gravity torque to the torque limits. Python only adds the Coriolis part of
``qfrc_bias`` (``qfrc_bias - qfrc_gravcomp``), the null-space posture torque and the joint
friction feed-forward, the last two refreshed every ``ns_every`` steps.

Joint friction feed-forward (``friction_comp``, from the robot YAML): the controller adds
``friction_comp * (f_c tanh(qd_ref / W_S) + b qd_ref)`` with the robot's Coulomb ``f_c``
(``frictionloss``) and viscous ``b`` (``damping``) and the joint velocity the reference
motion asks for, ``qd_ref = J^+ [v_ref; 0]`` (``set_ref_velocity``). Why it matters: the
Heal-like arm's tool posture for a horizontal insertion is poorly conditioned (smallest
singular value of J ~0.09), so its 0.6-1.2 N m joint friction, uncompensated, reads as a
Cartesian wrench ~tau/sigma: 120-160 mrad of tool tilt at k_rot = 30 and mm of lateral
lag (measured, ``tests/sim/test_tracking.py``). A reference velocity, not the measured one,
drives it: feed-forward cannot destabilise the loop.

Use in any world::

    ctl = CartesianImpedance(model, data, spec, prefix="L_")
    ctl.set_stiffness([2000, 2000, 2000, 30, 30, 30])          # D = alpha*sqrt(K) by default
    ctl.set_target(pos, quat)                                    # world frame
    mujoco.mj_step1(model, data); ctl.apply(); mujoco.mj_step2(model, data)
    # (or ctl.step() in a single-arm world)
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from snapfit.sim.robots import IMP_AXES, RobotSpec

# velocity scale of the Coulomb feed-forward's sign (rad/s): well below the ~1e-3 rad/s a
# 1 mm/s tool motion turns the joints at, so a quasi-static push is still compensated (assumed)
W_S = 2.0e-4


class CartesianImpedance:
    """Per-axis stiffness/damping in the target frame; set at run time (VIC changes K(t))."""

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        spec: RobotSpec,
        prefix: str = "",
        stiffness: Sequence[float] = (2000.0, 2000.0, 2000.0, 30.0, 30.0, 30.0),
        damping: Sequence[float] | None = None,
        alpha: float = 2.0,
        rot_damping: float = 1.5,
        posture_k: float = 5.0,
        posture_d: float = 0.3,
        ns_every: int = 10,
        coriolis: bool = True,
        friction_comp: float | None = None,
    ) -> None:
        self.m, self.d, self.spec, self.prefix = model, data, spec, prefix
        self.alpha, self.rot_damping = alpha, rot_damping
        n = spec.n_joints
        jids = [model.joint(f"{prefix}j{j}").id for j in range(n)]
        dofs = [int(model.jnt_dofadr[j]) for j in jids]
        if dofs != list(range(dofs[0], dofs[0] + n)):
            raise ValueError("arm joints must be consecutive dofs")
        self.dof = slice(dofs[0], dofs[0] + n)
        self.qadr = slice(int(model.jnt_qposadr[jids[0]]), int(model.jnt_qposadr[jids[0]]) + n)
        self.act = [model.actuator(f"{prefix}imp_{a}").id for a in IMP_AXES]
        self.act0 = self.act[0]
        if self.act != list(range(self.act0, self.act0 + 6)):
            raise ValueError("impedance actuators must be consecutive")
        self.site = model.site(f"{prefix}ee").id
        self.mocap = int(model.body_mocapid[model.body(f"{prefix}target").id])
        self.q_post = np.array(spec.q_ready)
        self.posture_k, self.posture_d = posture_k, posture_d
        self.ns_every = max(1, int(ns_every))
        self.coriolis = coriolis
        # fraction of the joint friction model fed forward (None: the robot YAML's value)
        fc = spec.raw.get("friction_comp", 0.0) if friction_comp is None else friction_comp
        self.friction_comp = float(fc)
        self._fc = self.friction_comp * np.asarray(spec.frictionloss, float)
        self._fb = self.friction_comp * np.asarray(spec.damping, float)
        self._v_ref = np.zeros(6)
        self._tau_ff = np.zeros(n)
        # preallocated work arrays (no allocation in the 1 kHz path)
        self._jacp = np.zeros((3, model.nv))
        self._jacr = np.zeros((3, model.nv))
        self._tau_ns = np.zeros(n)
        self._k = 0
        self.K = np.zeros(6)
        self.D = np.zeros(6)
        self.set_stiffness(stiffness, damping)

    # -- gains ---------------------------------------------------------------------
    def set_stiffness(self, K: Sequence[float], D: Sequence[float] | None = None) -> None:
        """Per-axis K [N/m, N*m/rad] and D; D defaults to alpha*sqrt(K) (translation, the
        paper's D = alpha sqrt(K)) and ``rot_damping`` (rotation)."""
        K = np.asarray(K, float)
        if D is None:
            D = np.concatenate([self.alpha * np.sqrt(K[:3]), np.full(3, self.rot_damping)])
        D = np.asarray(D, float)
        self.K[:] = K
        self.D[:] = D
        a = self.act0
        self.m.actuator_biasprm[a : a + 6, 1] = -K
        self.m.actuator_biasprm[a : a + 6, 2] = -D

    def set_axis(self, axis: int, k: float, d: float | None = None) -> None:
        """Change one axis (0..5) only: two array writes, cheap enough for every step."""
        self.K[axis] = k
        self.D[axis] = self.alpha * np.sqrt(k) if d is None else d
        self.m.actuator_biasprm[self.act0 + axis, 1] = -k
        self.m.actuator_biasprm[self.act0 + axis, 2] = -self.D[axis]

    # -- target --------------------------------------------------------------------
    def set_target(self, pos: Sequence[float], quat: Sequence[float] | None = None) -> None:
        """Target pose of ``<prefix>ee`` in the world frame (quat: w x y z)."""
        self.d.mocap_pos[self.mocap] = pos
        if quat is not None:
            self.d.mocap_quat[self.mocap] = quat

    def ee_pose(self) -> tuple[np.ndarray, np.ndarray]:
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, self.d.site_xmat[self.site])
        return self.d.site_xpos[self.site].copy(), quat

    def set_ref_velocity(self, v: Sequence[float]) -> None:
        """World-frame linear velocity of the reference (m/s) for the friction feed-forward."""
        self._v_ref[:3] = v

    def hold_current(self) -> None:
        """Target := current tool pose (zero error), e.g. at the start of a trial."""
        pos, quat = self.ee_pose()
        self.set_target(pos, quat)

    # -- per step ------------------------------------------------------------------
    def _nullspace(self) -> None:
        m, d, sl = self.m, self.d, self.dof
        mujoco.mj_jacSite(m, d, self._jacp, self._jacr, self.site)
        J = np.vstack([self._jacp[:, sl], self._jacr[:, sl]])
        tau0 = self.posture_k * (self.q_post - d.qpos[self.qadr]) - self.posture_d * d.qvel[sl]
        # N^T tau0 = tau0 - J^T (J J^T + eps)^-1 J tau0 (damped, robust near singularities)
        JJ = J @ J.T + 1e-4 * np.eye(6)
        y = np.linalg.solve(JJ, J @ tau0)
        self._tau_ns[:] = tau0 - J.T @ y
        if self.friction_comp:
            qd_ref = J.T @ np.linalg.solve(JJ, self._v_ref)
            self._tau_ff[:] = self._fc * np.tanh(qd_ref / W_S) + self._fb * qd_ref

    def apply(self) -> None:
        """Call between ``mj_step1`` and ``mj_step2``: writes this arm's qfrc_applied."""
        if self._k % self.ns_every == 0:
            self._nullspace()
        self._k += 1
        d, sl = self.d, self.dof
        if self.coriolis:
            np.subtract(d.qfrc_bias[sl], d.qfrc_gravcomp[sl], out=d.qfrc_applied[sl])
            d.qfrc_applied[sl] += self._tau_ns
        else:
            d.qfrc_applied[sl] = self._tau_ns
        if self.friction_comp:
            d.qfrc_applied[sl] += self._tau_ff

    def step(self) -> None:
        mujoco.mj_step1(self.m, self.d)
        self.apply()
        mujoco.mj_step2(self.m, self.d)
