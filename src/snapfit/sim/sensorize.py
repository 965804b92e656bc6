"""1 kHz truth of a simulated trial -> the 100 Hz channels every real sensor would log.

``sim.collect.simulate`` runs the physics; ``sensorize`` passes its log through the sensor
models of ``sim.sensors``, with this trial's couplings (``TrialSpec.nuisance``) and the
arm's elastic mode, so each nuisance reaches every channel it would reach on a robot.
"""

from __future__ import annotations

from functools import cache
from typing import Any

import numpy as np
from omegaconf import OmegaConf

from snapfit.sim import sensors as S
from snapfit.sim.beamclick import beam_clicks
from snapfit.sim.collect import GRIP, TIP, TOOL_F, RawLog, TrialSpec
from snapfit.sim.robots import conf_dir, sensor_layout
from snapfit.sim.world import World

#: The accelerometer chip's axes in the tool (site) frame. The tool frame's z is the insertion
#: axis and points down at the part, so MuJoCo's accelerometer, which reads specific force in
#: the site frame, gives -9.81 on z at rest. The chip is mounted turned 180 deg about tool x
#: (x along tool x, y = -tool y, z = -tool z, still right-handed): at the start pose its z
#: points up and it reads +9.81 m/s^2 on z at rest, as a ROS sensor_msgs/Imu does (REP 145,
#: specific force; REP 103, z up). A diagonal of +-1: a rotation, so norms are unchanged.
ACC_MOUNT = np.array([1.0, -1.0, -1.0])


@cache
def load_sensor_conf(name: str = "default") -> dict[str, Any]:
    """``conf/sensor/<name>.yaml`` as a dict (its ``defaults`` list merged first)."""
    c = OmegaConf.load(str(conf_dir() / "sensor" / f"{name}.yaml"))
    base = OmegaConf.create()
    for d in c.pop("defaults", []) or []:
        if d != "_self_":
            base = OmegaConf.merge(base, load_sensor_conf(str(d)))
    return OmegaConf.to_container(OmegaConf.merge(base, c), resolve=True)  # type: ignore


def _make(cls, cfg: dict[str, Any]):
    """A sensor model from its config block; keys that are not its fields (the ranges of
    per-trial draws, read by the synthesiser) are left out."""
    return cls(**{k: v for k, v in cfg.items() if k in cls.__dataclass_fields__})


def _draw(nuis: dict[str, float], key: str, default: float) -> float:
    return float(nuis.get(key, default))


def sensorize(log: RawLog, w: World, spec: TrialSpec, sensor_cfg: dict[str, Any], rng):
    """1 kHz truth -> 100 Hz channels of ``standard_channels()`` (+ optional waveforms).

    Per-trial couplings (``spec.nuisance``, drawn by the synthesiser; missing keys take
    the nominal value) scale what reaches each sensor; the arm's elastic mode
    (``StructuralMode``) adds to every channel the tool's external forces excite.
    """
    nj = w.robot.n_joints
    lay = sensor_layout(nj)
    nu = spec.nuisance
    s = log.sens
    q, qd = s[:, lay["qpos"]], s[:, lay["qvel"]].copy()
    tau_motor = s[:, lay["tau_act"]] + log.tau_applied
    acc_true = s[:, lay["acc"]].copy()
    g0 = w.n_arm_sensors
    # world z in the load-cell frame = z components of the cell's x, y, z axes
    gz = s[:, [g0 + 2, g0 + 5, g0 + 8]]
    f_meas = s[:, lay["force"]].copy()
    tq = s[:, lay["torque"]]
    struct = w.robot.raw.get("structure")
    R = log.rot if log.rot is not None else np.eye(3)  # the tool keeps its orientation
    if struct is not None and log.jac is not None:
        mode = S.StructuralMode(**struct)
        _, yd, ydd = mode.response(log.phys[:, TOOL_F])
        acc_true += ydd @ R  # world -> sensor frame (R's columns: sensor axes in world)
        f_meas += w.tool_mass * (ydd @ R)
        if mode.link_side:  # sensors after the gear see its deflection; motor-side do not
            Jp = log.jac[:3]
            qd += yd @ np.linalg.pinv(Jp).T
            tau_motor -= mode.m_eff_kg * (ydd @ Jp)  # the joints carry the mode's inertia
    # the cell reads the hand's force on the tool; remove the tool's weight (+m g up) with
    # the nominal tool mass and the cell's nominal orientation: both are a little off
    m_err = _draw(nu, "tool_mass_error", 0.0)
    gz_est = gz @ S.small_rotation(rng, _draw(nu, "cell_tilt_rad", 0.0)).T
    f_cell = f_meas - w.tool_mass * (1.0 + m_err) * 9.81 * gz_est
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
    lc_cfg = sensor_cfg["load_cell"]
    lc = _make(S.LoadCell, lc_cfg)
    axial, shear = f_cell[:, 2].copy(), f_cell[:, 0].copy()
    # crosstalk between the axes, side-load error and the drag of the cable as the tool moves
    axial += _draw(nu, "crosstalk_axial", 0.0) * shear
    axial += _draw(nu, "side_load", 0.0) * np.hypot(f_cell[:, 0], f_cell[:, 1])
    shear += _draw(nu, "crosstalk_shear", 0.0) * f_cell[:, 2]
    k_cab = _draw(nu, "cable_N_m", 0.0)
    if k_cab:
        disp = (log.phys[:, TIP] - log.phys[0, TIP]) @ R  # tool travel in the cell frame
        axial += k_cab * disp[:, 2]
        shear += k_cab * disp[:, 0]
    # compression (the mate pushing back on the part) is positive axial force
    data["load_axial"] = lc.process(axial, rng, aa)
    data["load_shear"] = lc.process(shear, rng, aa)
    acc = _make(S.Accelerometer, sensor_cfg["accelerometer"])
    acc_rot = S.small_rotation(rng, _draw(nu, "acc_tilt_rad", 0.0))
    a = acc.process((acc_true * ACC_MOUNT) @ acc_rot.T, rng, aa)
    for i, ax in enumerate("xyz"):
        data[f"acc_{ax}"] = a[:, i]
    data.update(_microphones(log, w, spec, sensor_cfg, rng, qd))
    waves = data.pop("_waves")
    fc = dict(sensor_cfg["fsr"])
    grip = fc.pop("grip_N")
    coup = _draw(nu, "fsr_axial_coupling", fc.pop("axial_coupling"))
    sep = fc.pop("pad_separation_m")
    lever = _draw(nu, "grasp_lever_scale", 1.0)
    grip_f = log.phys[:, GRIP]
    # pad pressure: grasp + a share of the axial load; the moment about the cell's x axis
    # (lateral load at the tip) shifts pressure from one pad to the other
    shift = lever * tq[:, 0] / sep
    for k, sign in enumerate((1.0, -1.0)):
        fc["gain"] = _draw(nu, f"fsr_gain_{k}", 1.0)
        fc["area_sat_N"] = nu.get(f"fsr_area_sat_{k}")
        pad = _make(S.FSRPad, fc)
        data[f"tactile_{k}"] = pad.process(
            grip_f * (grip + coup * np.abs(f_cell[:, 2]) + sign * shift), rng, aa
        )
    n_out = log.n // S.RATIO
    for key in list(data):
        data[key] = np.asarray(data[key][:n_out], np.float32)
    return data, waves


def _microphones(log: RawLog, w: World, spec: TrialSpec, sensor_cfg, rng, qd) -> dict:
    """Both contact microphones: the part's modes, the hand's modes, the motors, the room."""
    mc = sensor_cfg["microphone"]
    nu, ev = spec.nuisance, spec.events
    fs = int(mc["fs"])
    force = log.phys[:, 2]
    slide = np.abs(log.phys[:, 1]) * np.abs(force)
    modal, fric = S.modal_sound(
        force, slide, w.part.modes, rng, fs, mc["excite_gain"], mc["friction_gain"]
    )
    # each cantilever hook's spring-back click at its release, through the same coupling
    latches = w.part.latches
    beams = sorted(
        ((t, latches[i].beam) for i, t in log.releases if latches[i].beam is not None),
        key=lambda b: b[0],
    )
    modal = modal + beam_clicks(len(modal), fs, beams, mc["excite_gain"])
    hand = np.zeros_like(modal)
    if mc.get("hand_modes"):
        # every force on the tool from outside rings the hand's housing
        f_tool = np.linalg.norm(log.phys[:, TOOL_F], axis=1)
        hand, _ = S.modal_sound(
            f_tool, np.zeros_like(f_tool), mc["hand_modes"], rng, fs, mc["excite_gain"], 0.0
        )
    speed = np.abs(qd).sum(axis=1)
    n16 = len(modal)
    up = fs // int(S.PHYS_HZ)
    # the gripper's own motor while it opens or re-grips, a neighbour's motors in bursts
    grip_f = log.phys[:, GRIP]
    grip_motor = (np.abs(np.gradient(grip_f)) > 1e-6).astype(float)
    grip_motor = np.repeat(grip_motor, up)
    burst = np.zeros(n16)
    for t0, dur, gain in ev.noise_bursts:
        burst[int(t0 * fs) : int((t0 + dur) * fs)] += gain
    click = S.clicks(n16, fs, ev.clicks, rng)
    out: dict[str, Any] = {"_waves": {}}
    room = _draw(nu, "room_gain", 1.0)
    for mount in ("interface", "gripper"):
        m = dict(mc[mount])
        hand_c = m.pop("hand_coupling", 0.0)
        grip_c = m.pop("gripper_motor_gain", 0.0)
        click_c = m.pop("click_coupling", 0.0)
        m["coupling"] *= _draw(nu, f"mic_coupling_{mount}", 1.0)
        m["room_rms"] *= room
        mic = S.ContactMicrophone(fs=fs, **m)
        wave = mic.waveform(modal, fric, speed, rng)
        motor = S._motor_noise(n16, fs, rng)
        wave = (
            wave
            + m["coupling"] * hand_c * hand
            + (grip_c * grip_motor + m["motor_gain"] * burst) * motor
            + click_c * click
        )
        out["_waves"][mount] = wave.astype(np.float32)
        out[f"mic_{mount}"] = mic.envelope(wave)
    return out
