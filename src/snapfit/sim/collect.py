"""Run one data-collection trial in MuJoCo: 1 kHz physics, then 100 Hz sensor channels.

A trial: the arm rests ``pre_s``, then its impedance target moves in a straight line along
the insertion direction at the commanded speed (smooth 50 ms ramp) until the part is seated
(all latches passed, depth at the seat), or a failure: the force guard trips (premature
halt, or jam when the part landed on the rim), the part fractures, or the travel runs out.
After seating it keeps pushing for ``stop_delay_s`` (the script's reaction), then the
trajectory stops (a halt before seating instead holds the current pose) and ``post_s``
more is recorded. In the ``hold`` role the arm holds the mate still and a pusher stage
moves the part instead.

Hard-negative variants (``TrialSpec.variant``): ``aggressive_approach`` (a fast, abrupt
approach that brakes hard just before contact), ``command_change`` (the commanded speed
jumps mid-approach), ``stick_slip`` (static friction well above kinetic).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import mujoco
import numpy as np

from snapfit.sim import sensors as S
from snapfit.sim.impedance import CartesianImpedance
from snapfit.sim.latches import approach_axis, latch_facts, make_law, with_partial
from snapfit.sim.robots import sensor_layout
from snapfit.sim.trialspec import VARIANTS, Events, Timeline, TrialSpec  # noqa: F401 (re-exported)
from snapfit.sim.world import TIMESTEP, World, build_world


@lru_cache(maxsize=64)
def _world(robot: str, part: str, role: str) -> World:
    return build_world(robot, part, role)


def _speed_profile(spec: TrialSpec, t: float) -> float:
    """Commanded speed [m/s] at time t since the motion started."""
    v = spec.speed_mm_s * 1e-3
    p = spec.variant_params
    if spec.variant == "aggressive_approach":
        # fast (p["fast"] x speed), 5 ms ramp, braking hard at p["brake_s"]
        if t < p["brake_s"]:
            return v * p["fast"] * min(1.0, t / 0.005)
        return v
    ramp = 0.5 * (1 - math.cos(math.pi * min(1.0, t / 0.05)))
    if spec.variant == "command_change" and p["t0"] <= t < p["t0"] + p["dur"]:
        return v * p["factor"]
    return v * ramp


@dataclass
class RawLog:
    """The 1 kHz truth of one trial (arrays of n steps)."""

    sens: np.ndarray  # sensordata per step
    tau_applied: np.ndarray  # python-side motor torque (Coriolis + null space + drive) per step
    # columns: see PHYS_COLS
    phys: np.ndarray
    n: int
    jac: np.ndarray | None = None  # 6 x n_joints tool Jacobian at the start posture
    rot: np.ndarray | None = None  # 3 x 3 load-cell frame (columns: its axes in world)
    # (latch index, time s) of each latch's release: the end of its snap-through drop, when
    # its hook springs back (the microphone's beam click, sim/beamclick.py)
    releases: tuple[tuple[int, float], ...] = ()


#: the 1 kHz truth columns: depth x, rate v, interface force, lateral fx, fy, the world-frame
#: force on the tool from outside (interface + bumps), the grip factor (1 held, 0
#: released), the contact-tap force, the tool tip's world position
PHYS_COLS = 13
TOOL_F, GRIP, TAP, TIP = slice(5, 8), 8, 9, slice(10, 13)


def _drive(w: World, d: mujoco.MjData, K: tuple[float, ...], rng) -> tuple[np.ndarray, ...]:
    """Per-trial motor/gear ripple amplitudes and phases, and the chatter torque sd.

    Ripple: a harmonic drive's torque ripple at ``ripple_lobes`` per wave-generator turn
    (the motor turns ``gear_ratio`` times per joint turn), so its frequency follows joint
    speed; its amplitude is ``ripple_frac`` of the transmitted (gravity) torque plus a floor.
    Chatter: the 1 kHz controller's damping acts on its velocity estimate's noise
    (``chatter_vel_noise_rad_s``), so each step adds D_q * noise, D_q = diag(J^T D J) at the
    start posture (derived).
    """
    dr = w.robot.raw.get("drive", {})
    nj = w.robot.n_joints
    mujoco.mj_forward(w.model, d)
    tau_g = np.abs(d.qfrc_bias[:nj])
    amp = float(dr.get("ripple_frac", 0.0)) * tau_g + float(dr.get("ripple_floor_Nm", 0.0))
    freq = float(dr.get("ripple_lobes", 2.0)) * np.asarray(dr.get("gear_ratio", [100.0] * nj))
    phase = rng.uniform(0.0, 2 * np.pi, nj)
    J = _jacobian(w, d)
    Dc = np.concatenate([2.0 * np.sqrt(np.asarray(K[:3])), np.zeros(3)])
    Dq = np.einsum("ij,i,ij->j", J, Dc, J)
    chatter = Dq * float(dr.get("chatter_vel_noise_rad_s", 0.0))
    return amp, freq, phase, chatter


def _jacobian(w: World, d: mujoco.MjData) -> np.ndarray:
    m = w.model
    jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    mujoco.mj_jacSite(m, d, jp, jr, m.site("ee").id)
    nj = w.robot.n_joints
    return np.vstack([jp[:, :nj], jr[:, :nj]])


def _bump_forces(bumps, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Per-step bump force [N] (n, 3) on the hand housing and on the fingers/part below the
    load cell (which the cell reads), from the half-sine pulses of ``Events.bumps``."""
    hand, tool = np.zeros((n, 3)), np.zeros((n, 3))
    t = np.arange(n) * TIMESTEP
    for tb, dur, fbx, fby, fbz, *where in bumps:
        on = (t >= tb) & (t < tb + dur)
        h = np.sin(np.pi * (t[on] - tb) / dur)
        (tool if where and where[0] else hand)[on] += h[:, None] * np.array([fbx, fby, fbz])
    return hand, tool


def _start_posture(w: World, spec: TrialSpec) -> np.ndarray:
    """Joint angles of this trial's start pose (the world's ready pose unless varied)."""
    if not any(spec.tcp_offset_m) and not any(spec.tilt_rad):
        return w.q_ready
    from snapfit.sim.world import solve_ready

    tcp = np.asarray(w.robot.tcp_ready) + np.asarray(spec.tcp_offset_m)
    rv = np.array([spec.tilt_rad[0], spec.tilt_rad[1], 0.0])
    quat = np.empty(4)
    mujoco.mju_axisAngle2Quat(quat, rv / (np.linalg.norm(rv) or 1.0), float(np.linalg.norm(rv)))
    axis = np.empty(3)
    mujoco.mju_rotVecQuat(axis, np.array([0.0, 0.0, -1.0]), quat)
    return solve_ready(w.model, w.robot, tcp=tcp, axis=axis)


def simulate(spec: TrialSpec) -> tuple[RawLog, dict[str, Any], World]:
    """Run the physics; returns the 1 kHz log and the outcome facts."""
    w = _world(spec.robot, spec.part, spec.role)
    m = w.model
    d = mujoco.MjData(m)
    nj = w.robot.n_joints
    part = w.part.scaled(f_peak=spec.f_peak_scale, friction=spec.friction_scale)
    stick_slip = spec.variant == "stick_slip"
    ratio = spec.variant_params.get("static_ratio", 3.0) if stick_slip else spec.static_ratio
    if ratio is not None:
        part = part.scaled(friction_over={"static_ratio": ratio})
    seated_already = spec.variant == "already_seated"
    law = make_law(
        part, pre_seated=seated_already, tap=spec.contact_tap, dry_friction=w.damper is not None
    )
    K = tuple(spec.stiffness or w.robot.collect_stiffness)
    rng = np.random.default_rng([spec.seed, spec.trial_id, 3])
    tl, ev = spec.timeline, spec.events

    d.qpos[:nj] = _start_posture(w, spec)
    mujoco.mj_forward(m, d)
    ctl = CartesianImpedance(m, d, w.robot, stiffness=K)
    ctl.q_post = d.qpos[:nj].copy()  # the null-space posture is this trial's start pose
    ctl.hold_current()
    tip0, quat0 = ctl.ee_pose()
    zt = d.site_xmat[ctl.site].reshape(3, 3)[:, 2].copy()  # tool axis (down)
    jac0 = _jacobian(w, d)
    rot0 = d.site_xmat[w.loadcell_site].reshape(3, 3).copy()
    if spec.drive_nuisance:
        r_amp, r_freq, r_phase, chatter = _drive(w, d, K, rng)
        # the arm at rest has settled against its ripple: count it from the start pose
        r_zero = r_amp * np.sin(r_freq * d.qpos[:nj] + r_phase)
    insert = spec.role == "insert"
    u = zt if insert else -zt  # insertion direction of the part
    v_nom = spec.speed_mm_s * 1e-3
    gap = v_nom * spec.approach_s
    lat = np.array([spec.misalign_mm[0], spec.misalign_mm[1], 0.0]) * 1e-3
    lat -= u * (lat @ u)
    if insert:
        d.mocap_pos[w.mate_mocap] = tip0 + u * gap - lat
    else:
        d.mocap_pos[w.pusher_mocap] = tip0 - u * gap + lat
        # the stage drives along the insertion axis (its slide is its frame's z): left
        # world-aligned, a tilted posture (scenario tilt_rad, up to ~0.14 rad) sent the part
        # gap * sin(tilt), millimetres, off the mate's axis onto the rim
        mujoco.mju_quatZ2Vec(d.mocap_quat[w.pusher_mocap], u)
        d.qpos[m.jnt_qposadr[m.joint("pusher").id]] = 0.0
    mujoco.mj_forward(m, d)
    if w.damper is not None:  # the dry-friction tendon along u, weighed (sim/pad.py)
        w.damper.aim(m, d, u)
    tilted = approach_axis(law, d, w, u, spec.approach_tilt_rad)  # None: the 1-D law

    # the target may run ahead of the tool by the impedance lag at the guard force
    end_mm = part.end.get("bottom_mm", part.end["at_mm"])
    travel = gap + end_mm * 1e-3 + w.robot.collision_force_N / K[2] + 0.003
    if spec.variant == "short_stroke":  # the stroke ends in the lead-in/engagement
        la = part.latches[0]
        travel = gap + spec.variant_params["depth_frac"] * (la.start_mm + la.engage_mm) * 1e-3
    t_motion_max = travel / v_nom + 1.0
    t_tail = tl.dwell_s + (
        tl.release_s + tl.retract_pause_s + tl.retract_mm / tl.retract_speed_mm_s
        if tl.release
        else 0.0
    )
    n_max = int((spec.pre_s + t_motion_max + t_tail + spec.post_s) / TIMESTEP) + 2
    ns = m.nsensordata
    sens = np.zeros((n_max, ns))
    tau_app = np.zeros((n_max, nj))
    phys = np.zeros((n_max, PHYS_COLS))
    bump_hand, bump_tool = _bump_forces(ev.bumps, n_max)
    if spec.drive_nuisance:  # drawn in one go: the same stream as one draw per step
        chatter_steps = chatter * rng.standard_normal((n_max, nj))

    xp = d.xpos
    xf = d.xfrc_applied
    pb, mb = w.part_body, w.mate_body
    hand = m.body("hand").id
    cell = m.body("loadcell").id
    ux, uy, uz = (float(c) for c in u)
    guard = w.robot.collision_force_N
    lay = sensor_layout(nj)
    fsl = lay["force"]
    gsl = slice(w.n_arm_sensors, w.n_arm_sensors + 9)
    mg = w.tool_mass * 9.81
    pusher_ctrl = w.pusher_act
    s_cmd = 0.0  # commanded travel along u [m]
    s_prev = 0.0
    x_prev = None
    stop_k = None
    seated_k = None
    k_delay = int(round(spec.stop_delay_s / TIMESTEP))
    outcome = None
    halt_force = 0.0
    k_pre = int(spec.pre_s / TIMESTEP)
    k_end = n_max
    k_release = k_retract = None
    held_pos = None  # where a halted arm holds (the reflex stop)
    retract_v = tl.retract_speed_mm_s * 1e-3
    retract_end = None
    grip = 1.0
    switches = sorted(ev.gain_switches)
    regrips = sorted(ev.regrips)
    grip_nominal = 1.0
    for k in range(n_max):
        t = k * TIMESTEP
        if k_retract is not None and k == k_retract and held_pos is not None:
            # a halted arm retracts from where it stopped, not from its old target
            s_cmd = float((held_pos - tip0) @ u)
            retract_end = s_cmd - tl.retract_mm * 1e-3
            held_pos = None
        if stop_k is None and k >= k_pre and s_cmd < travel:
            s_cmd += _speed_profile(spec, t - spec.pre_s) * TIMESTEP
        elif k_retract is not None and k >= k_retract:
            s_cmd = max(s_cmd - retract_v * TIMESTEP, retract_end)
        if held_pos is None:
            if insert:
                d.mocap_pos[ctl.mocap] = tip0 + u * s_cmd
                # the reference's velocity drives the joint friction feed-forward
                ctl.set_ref_velocity(u * ((s_cmd - s_prev) / TIMESTEP))
            else:
                d.ctrl[pusher_ctrl] = s_cmd
        else:
            ctl.set_ref_velocity((0.0, 0.0, 0.0))
        s_prev = s_cmd
        while switches and t >= switches[0][0]:
            f = switches.pop(0)[1]
            ctl.set_stiffness([K[0] * f, K[1] * f, K[2] * f, K[3], K[4], K[5]])
        while regrips and t >= regrips[0][0]:
            grip_nominal = regrips.pop(0)[1]
        if k == k_release:
            # the script takes the push off (target := where the tool is) before it opens the
            # gripper, or the arm would lunge by the impedance lag once the part lets go
            if insert:
                held_pos = d.site_xpos[ctl.site].copy()
                ctl.set_target(held_pos)
            else:
                s_cmd = float(d.qpos[m.jnt_qposadr[m.joint("pusher").id]])
                d.ctrl[pusher_ctrl] = s_cmd
                retract_end = s_cmd - tl.retract_mm * 1e-3
        released = k_release is not None and k >= k_release
        if released:
            grip = max(0.0, 1.0 - (k - k_release) * TIMESTEP / tl.release_s)
        else:
            grip = grip_nominal
        mujoco.mj_step1(m, d)
        # interface kinematics (positions are current after step1)
        rx = xp[pb, 0] - xp[mb, 0]
        ry = xp[pb, 1] - xp[mb, 1]
        rz = xp[pb, 2] - xp[mb, 2]
        x = rx * ux + ry * uy + rz * uz
        if w.damper is not None:  # on grasp pads: the velocity the law's damper acts on
            v = float(d.actuator_velocity[w.damper.actuator])
        else:
            v = 0.0 if x_prev is None else (x - x_prev) / TIMESTEP
        x_prev = x
        if not released or grip > 0.0:
            if tilted is not None:
                tilted.before(d)
            f_ax, fx, fy = law.step(x, v, rx - x * ux, ry - x * uy, t)
        else:
            f_ax = fx = fy = 0.0
        held = grip if released else 1.0  # the released part pushes nothing
        fpx = (-f_ax * ux + fx) * held
        fpy = (-f_ax * uy + fy) * held
        fpz = -f_ax * uz * held
        if w.damper is not None:  # on grasp pads: the law's viscous part implicit (sim/pad.py)
            f_part = np.array((fpx, fpy, fpz))
            xf[pb, :3] = w.damper.explicit(
                m, d, f_part, law.last_damping * held, u, law.coulomb_N * held
            )
        else:
            xf[pb, 0] = fpx
            xf[pb, 1] = fpy
            xf[pb, 2] = fpz
        if tilted is not None:
            tilted.apply(d, held, insert)  # the latch points' moment (sim/latches.py)
        if not insert:
            xf[mb, 0] = -fpx
            xf[mb, 1] = -fpy
            xf[mb, 2] = -fpz
        xf[hand, :3] = bump_hand[k]
        xf[cell, :3] = bump_tool[k]
        ctl.apply()
        if spec.drive_nuisance:
            q = d.qpos[:nj]
            d.qfrc_applied[:nj] += r_amp * np.sin(r_freq * q + r_phase) - r_zero
            d.qfrc_applied[:nj] += chatter_steps[k]
        mujoco.mj_step2(m, d)
        if w.damper is not None:  # the dry friction the solver applied (sim/pad.py)
            law.dry_N = w.damper.dry_force(d)
            f_ax += law.dry_N / held if held > 0.0 else 0.0  # logged with the law's force
            fpx, fpy, fpz = fpx - law.dry_N * ux, fpy - law.dry_N * uy, fpz - law.dry_N * uz
        sens[k] = d.sensordata
        tau_app[k] = d.qfrc_applied[:nj]
        row = phys[k]
        row[0] = x
        row[1] = v
        row[2] = f_ax * held
        row[3] = fx
        row[4] = fy
        # force on the tool from outside: the part's reaction (role insert) or the mate's
        tool_f = (fpx, fpy, fpz) if insert else (-fpx, -fpy, -fpz)
        row[TOOL_F] = tool_f
        row[TOOL_F] += bump_hand[k] + bump_tool[k]
        row[GRIP] = grip
        row[TAP] = law.last_tap
        row[TIP] = d.site_xpos[ctl.site]
        if stop_k is None:
            # the robot's force guard: compensated axial load-cell force (as on the robot)
            sd = d.sensordata
            f_axial = sd[fsl.start + 2] - mg * sd[gsl.start + 8]
            halt = False
            if law.broken:
                # a part that landed on the rim and broke there failed by jamming first
                outcome = "jam" if law.jammed else "fracture"
                halt = True
            elif abs(f_axial) > guard:
                halt_force = abs(f_axial)
                if seated_k is None:
                    outcome = "jam" if law.jammed else "premature_halt"
                    if seated_already:
                        outcome = "no_engagement"  # nothing left to engage: no snap
                    halt = True
                else:
                    stop_k = k  # already seated: just stop pushing (no reflex release)
            elif seated_k is None and law.latched and x >= part.seat_mm * 1e-3:
                # seated: the script keeps pushing for its reaction time, then stops
                seated_k = k
                outcome = "success"
            elif seated_k is not None and k - seated_k >= k_delay:
                stop_k = k  # trajectory stops; the impedance keeps its residual push
            elif s_cmd >= travel and spec.variant == "short_stroke":
                outcome = "short_stroke"  # decided below: the tool may touch while it settles
                stop_k = k  # the stroke is over: the arm stays where its target is
            elif t - spec.pre_s > t_motion_max:
                outcome = "premature_halt" if law.n_passed else "no_engagement"
                halt = True
            if halt:
                stop_k = k
                held_pos = d.site_xpos[ctl.site].copy()
                if insert:  # a halted robot holds the pose it is in (reflex stop)
                    ctl.set_target(held_pos)
                else:
                    held_pos = None
            if stop_k is not None:
                k_dwell = k + int(tl.dwell_s / TIMESTEP)
                if tl.release:
                    k_release = k_dwell
                    k_retract = k_release + int((tl.release_s + tl.retract_pause_s) / TIMESTEP)
                    k_tail = k_retract + int(tl.retract_mm * 1e-3 / retract_v / TIMESTEP)
                else:
                    k_tail = k_dwell
                k_end = min(n_max, k_tail + int(spec.post_s / TIMESTEP) + 1)
        elif outcome == "success" and law.broken:
            outcome = "fracture"  # seated, then the residual/overshoot force cracked it
        if k + 1 >= k_end:
            break
    n = min(k + 1, n_max)
    n -= n % S.RATIO
    if outcome is None:
        outcome = "no_engagement"
    elif outcome == "short_stroke":
        outcome = "premature_halt" if law.contact else "no_engagement"
    outcome = with_partial(outcome, law)  # k of n latches seated (sim/latches.py)
    facts = {
        "outcome": outcome,
        # passed latches only: a latch that broke before its snap-through is no snap
        "snap_times": [float(t) for t in law.onsets],
        "latch_times_all": [float(t) for t in law.onsets],
        "snap_through_end_times": [float(t) for t in law.passed_times],
        "contact_time": law.contact_time,
        "contact_lateral_mm": law.contact_lateral_mm,  # what the rim / wedging tests saw
        "f_max_N": float(law.f_max),
        "jammed": bool(law.jammed),
        "jam_kind": law.jam_reason,
        "fracture_time": law.fracture_time,
        "fracture_force_N": float(law.fracture_force),
        "halt_force_N": float(halt_force),
        "stop_time": None if stop_k is None else stop_k * TIMESTEP,
        "seated_time": None if seated_k is None else seated_k * TIMESTEP,
        "release_time": None if k_release is None else k_release * TIMESTEP,
        "retract_time": None if k_retract is None else k_retract * TIMESTEP,
        "insertion_dir": [ux, uy, uz],
        **latch_facts(law, outcome),
    }
    releases = tuple(
        (int(e["index"]), float(e["seated_s"]))
        for e in facts["latches"]
        if e["seated_s"] is not None
    )
    return RawLog(sens[:n], tau_app[:n], phys[:n], n, jac0, rot0, releases), facts, w
