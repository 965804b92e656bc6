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
from dataclasses import dataclass, field
from functools import cache, lru_cache
from typing import Any

import mujoco
import numpy as np
from omegaconf import OmegaConf

from snapfit.sim import sensors as S
from snapfit.sim.impedance import CartesianImpedance
from snapfit.sim.parts import SnapLaw
from snapfit.sim.robots import conf_dir, sensor_layout
from snapfit.sim.world import TIMESTEP, World, build_world

VARIANTS = ("nominal", "aggressive_approach", "command_change", "stick_slip")


@dataclass
class TrialSpec:
    """Everything that defines one trial (drawn by the synthesiser from its seed)."""

    trial_id: int
    robot: str = "fr3"
    part: str = "marker_cap"
    role: str = "insert"
    speed_mm_s: float = 50.0
    misalign_mm: tuple[float, float] = (0.0, 0.0)
    variant: str = "nominal"
    f_peak_scale: float = 1.0  # part-to-part variation of the latch force
    friction_scale: float = 1.0
    approach_s: float = 0.8  # free-space time before first contact at the commanded speed
    pre_s: float = 0.3
    post_s: float = 0.6
    stop_delay_s: float = 0.1  # the collection script's reaction time after seating (assumed)
    stiffness: tuple[float, ...] | None = None  # None: the robot's collect_stiffness
    variant_params: dict[str, float] = field(default_factory=dict)
    seed: int = 0


@cache
def load_sensor_conf(name: str = "default") -> dict[str, Any]:
    """``conf/sensor/<name>.yaml`` as a dict (its ``defaults`` list merged first)."""
    c = OmegaConf.load(str(conf_dir() / "sensor" / f"{name}.yaml"))
    base = OmegaConf.create()
    for d in c.pop("defaults", []) or []:
        if d != "_self_":
            base = OmegaConf.merge(base, load_sensor_conf(str(d)))
    return OmegaConf.to_container(OmegaConf.merge(base, c), resolve=True)  # type: ignore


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
    tau_applied: np.ndarray  # python-side motor torque (Coriolis + null space) per step
    phys: np.ndarray  # depth x, rate v, interface force, lateral fx, fy per step
    n: int


def simulate(spec: TrialSpec) -> tuple[RawLog, dict[str, Any], World]:
    """Run the physics; returns the 1 kHz log and the outcome facts."""
    w = _world(spec.robot, spec.part, spec.role)
    m = w.model
    d = mujoco.MjData(m)
    nj = w.robot.n_joints
    part = w.part.scaled(f_peak=spec.f_peak_scale, friction=spec.friction_scale)
    if spec.variant == "stick_slip":
        part = part.scaled(
            friction_over={"static_ratio": spec.variant_params.get("static_ratio", 3.0)}
        )
    law = SnapLaw(part)
    K = tuple(spec.stiffness or w.robot.collect_stiffness)

    d.qpos[:nj] = w.q_ready
    mujoco.mj_forward(m, d)
    ctl = CartesianImpedance(m, d, w.robot, stiffness=K)
    ctl.hold_current()
    tip0, quat0 = ctl.ee_pose()
    zt = d.site_xmat[ctl.site].reshape(3, 3)[:, 2].copy()  # tool axis (down)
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
        d.qpos[m.jnt_qposadr[m.joint("pusher").id]] = 0.0
    mujoco.mj_forward(m, d)

    # the target may run ahead of the tool by the impedance lag at the guard force
    end_mm = part.end.get("bottom_mm", part.end["at_mm"])
    travel = gap + end_mm * 1e-3 + w.robot.collision_force_N / K[2] + 0.003
    t_motion_max = travel / v_nom + 1.0
    n_max = int((spec.pre_s + t_motion_max + spec.post_s) / TIMESTEP) + 2
    ns = m.nsensordata
    sens = np.zeros((n_max, ns))
    tau_app = np.zeros((n_max, nj))
    phys = np.zeros((n_max, 5))

    xp = d.xpos
    xf = d.xfrc_applied
    pb, mb = w.part_body, w.mate_body
    ux, uy, uz = (float(c) for c in u)
    guard = w.robot.collision_force_N
    lay = sensor_layout(nj)
    fsl = lay["force"]
    gsl = slice(w.n_arm_sensors, w.n_arm_sensors + 9)
    mg = w.tool_mass * 9.81
    pusher_ctrl = w.pusher_act
    s_cmd = 0.0  # commanded travel along u [m]
    x_prev = None
    stop_k = None
    seated_k = None
    k_delay = int(round(spec.stop_delay_s / TIMESTEP))
    outcome = None
    halt_force = 0.0
    k_pre = int(spec.pre_s / TIMESTEP)
    k_end = n_max
    for k in range(n_max):
        t = k * TIMESTEP
        if stop_k is None and k >= k_pre and s_cmd < travel:
            s_cmd += _speed_profile(spec, t - spec.pre_s) * TIMESTEP
            if insert:
                d.mocap_pos[ctl.mocap] = tip0 + u * s_cmd
            else:
                d.ctrl[pusher_ctrl] = s_cmd
        mujoco.mj_step1(m, d)
        # interface kinematics (positions are current after step1)
        rx = xp[pb, 0] - xp[mb, 0]
        ry = xp[pb, 1] - xp[mb, 1]
        rz = xp[pb, 2] - xp[mb, 2]
        x = rx * ux + ry * uy + rz * uz
        v = 0.0 if x_prev is None else (x - x_prev) / TIMESTEP
        x_prev = x
        f_ax, fx, fy = law.step(x, v, rx - x * ux, ry - x * uy, t)
        # force on the part: axial resistance against u, lateral centring
        fpx = -f_ax * ux + fx
        fpy = -f_ax * uy + fy
        fpz = -f_ax * uz
        xf[pb, 0] = fpx
        xf[pb, 1] = fpy
        xf[pb, 2] = fpz
        if not insert:
            xf[mb, 0] = -fpx
            xf[mb, 1] = -fpy
            xf[mb, 2] = -fpz
        ctl.apply()
        mujoco.mj_step2(m, d)
        sens[k] = d.sensordata
        tau_app[k] = d.qfrc_applied[:nj]
        row = phys[k]
        row[0] = x
        row[1] = v
        row[2] = f_ax
        row[3] = fx
        row[4] = fy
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
                    halt = True
                else:
                    stop_k = k  # already seated: just stop pushing (no reflex release)
            elif seated_k is None and law.latched and x >= part.seat_mm * 1e-3:
                # seated: the script keeps pushing for its reaction time, then stops
                seated_k = k
                outcome = "success"
            elif seated_k is not None and k - seated_k >= k_delay:
                stop_k = k  # trajectory stops; the impedance keeps its residual push
            elif t - spec.pre_s > t_motion_max:
                outcome = "premature_halt" if law.n_passed else "no_engagement"
                halt = True
            if halt:
                stop_k = k
                if insert:  # a halted robot holds the pose it is in (reflex stop)
                    ctl.set_target(d.site_xpos[ctl.site].copy())
            if stop_k is not None:
                k_end = min(n_max, k + int(spec.post_s / TIMESTEP) + 1)
        elif outcome == "success" and law.broken:
            outcome = "fracture"  # seated, then the residual/overshoot force cracked it
        if k + 1 >= k_end:
            break
    n = min(k + 1, n_max)
    n -= n % S.RATIO
    if outcome is None:
        outcome = "no_engagement"
    facts = {
        "outcome": outcome,
        # passed latches only: a latch that broke before its snap-through is no snap
        "snap_times": [float(t) for t in law.onsets],
        "latch_times_all": [float(t) for t in law.onsets],
        "snap_through_end_times": [float(t) for t in law.passed_times],
        "f_max_N": float(law.f_max),
        "jammed": bool(law.jammed),
        "jam_kind": law.jam_reason,
        "fracture_time": law.fracture_time,
        "fracture_force_N": float(law.fracture_force),
        "halt_force_N": float(halt_force),
        "stop_time": None if stop_k is None else stop_k * TIMESTEP,
        "seated_time": None if seated_k is None else seated_k * TIMESTEP,
        "insertion_dir": [ux, uy, uz],
    }
    return RawLog(sens[:n], tau_app[:n], phys[:n], n), facts, w


def sensorize(log: RawLog, w: World, spec: TrialSpec, sensor_cfg: dict[str, Any], rng):
    """1 kHz truth -> 100 Hz channels of ``standard_channels()`` (+ optional waveforms)."""
    nj = w.robot.n_joints
    lay = sensor_layout(nj)
    s = log.sens
    q, qd = s[:, lay["qpos"]], s[:, lay["qvel"]]
    tau_motor = s[:, lay["tau_act"]] + log.tau_applied
    g0 = w.n_arm_sensors
    # world z in the load-cell frame = z components of the cell's x, y, z axes
    gz = s[:, [g0 + 2, g0 + 5, g0 + 8]]
    # the cell reads the hand's force on the tool; remove the tool's weight (+m g up)
    f_cell = s[:, lay["force"]] - w.tool_mass * 9.81 * gz
    tq = s[:, lay["torque"]]
    data: dict[str, np.ndarray] = {}
    aa = S.AntiAlias(**sensor_cfg["anti_alias"])
    enc = S.JointEncoder(**w.robot.encoder)
    qm, vm = enc.process(q, qd, rng, aa)
    tsen = S.JointTorqueSensor(**w.robot.torque_sensor)
    eff = tsen.process(tau_motor, qd, np.array(w.robot.armature), np.array(w.robot.damping), rng)
    for j in range(nj):
        data[f"joint_pos_{j}"] = qm[:, j]
        data[f"joint_vel_{j}"] = vm[:, j]
        data[f"joint_effort_{j}"] = eff[:, j]
    lc = S.LoadCell(**sensor_cfg["load_cell"])
    # compression (the mate pushing back on the part) is positive axial force
    data["load_axial"] = lc.process(f_cell[:, 2], rng, aa)
    data["load_shear"] = lc.process(f_cell[:, 0], rng, aa)
    acc = S.Accelerometer(**sensor_cfg["accelerometer"])
    a = acc.process(s[:, lay["acc"]], rng, aa)
    for i, ax in enumerate("xyz"):
        data[f"acc_{ax}"] = a[:, i]
    mc = sensor_cfg["microphone"]
    force = log.phys[:, 2]
    slide = np.abs(log.phys[:, 1]) * np.abs(force)
    modal, fric = S.modal_sound(
        force, slide, w.part.modes, rng, mc["fs"], mc["excite_gain"], mc["friction_gain"]
    )
    speed = np.abs(qd).sum(axis=1)
    waves = {}
    for mount in ("interface", "gripper"):
        mic = S.ContactMicrophone(fs=mc["fs"], **mc[mount])
        wave = mic.waveform(modal, fric, speed, rng)
        waves[mount] = wave.astype(np.float32)
        data[f"mic_{mount}"] = mic.envelope(wave)
    fc = dict(sensor_cfg["fsr"])
    grip = fc.pop("grip_N")
    coup = fc.pop("axial_coupling")
    sep = fc.pop("pad_separation_m")
    pad = S.FSRPad(**fc)
    # pad pressure: grasp + a share of the axial load; the moment about the cell's x axis
    # (lateral load at the tip) shifts pressure from one pad to the other
    shift = tq[:, 0] / sep
    for k, sign in enumerate((1.0, -1.0)):
        data[f"tactile_{k}"] = pad.process(
            grip + coup * np.abs(f_cell[:, 2]) + sign * shift, rng, aa
        )
    n_out = log.n // S.RATIO
    for key in list(data):
        data[key] = np.asarray(data[key][:n_out], np.float32)
    return data, waves
