"""``snapfit closedloop``: bimanual pick / transport / insert with a detector in the loop.

One trial (``run_trial``): the DS planner (``snapfit.sim.ds``) drives both arms at 100 Hz
through the three phases; its velocity command is integrated into each arm's Cartesian
impedance reference (x_ref, with D x_ref' as feed-forward), the 1 kHz physics runs the
snap law between the parts, and the holding arm's measured joint velocities stream to the
detector at 100 Hz (gated to the insertion phase, as the paper recommends). Controllers:

* ``position`` — stiff Cartesian servo on both arms (``controller.k_trans``);
* ``impedance`` — fixed Cartesian impedance K0 on both arms;
* ``vic`` — K0 until the first detection t_s; then the holding arm's insertion-axis
  stiffness follows the VIC schedule with D = alpha sqrt(K) (lateral axes keep K0) and
  the inserting arm stops (the DS stops commanding it: its reference freezes).

A job writes ``summary.json``, ``trials.csv``, ``table.md|csv``, PNGs and one episode
directory per trial (``snapfit.sim.episode``) under its output dir; a multirun's
``SweepTable`` callback (and every finishing job) rebuilds ``table.md|csv`` and the
contact-force figure for the whole sweep, with the paper's numbers beside ours.

The snap event. ``SnapLaw.onsets`` (the dataset's label) is the moment the depth crosses
the latch's peak, where the negative-stiffness branch starts. In the data-collection
world (20-100 mm/s pushes) the snap-through follows within milliseconds; in this closed
loop the DS push is quasi-static (sub-mm/s near the latch) and the two arms' inertia and
the Heal-like arm's joint friction make the snap-through itself come ~0.1-0.7 s later.
What a detector can see, and what the oracle and the latency refer to, is the
snap-through: ``snap_s`` = the first time the latch is passed (end of its drop). Both
times are recorded (``snap_s``, ``onset_label_s``).
"""

from __future__ import annotations

import csv
import io
import json
import os
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf

from snapfit.errors import SnapfitError
from snapfit.sim import sensors
from snapfit.sim.bimanual import (
    HOLD,
    INSERT,
    PREFIX,
    BimanualWorld,
    Layout,
    StreamingJointVel,
    perpendicular,
    solve_ik,
)
from snapfit.sim.ds import BimanualDS, DSParams
from snapfit.sim.episode import Episode, save_episode
from snapfit.sim.parts import draw_f_peak_scale, load_part
from snapfit.sim.vic import StiffnessSchedule, VICParams, plot_schedules

CONTROLLERS = ("position", "impedance", "vic")
DETECTORS = ("oracle", "none", "checkpoint")
# The paper's Table "Ablation on insertion scheme" (lens-frame, 15 trials) and DS table.
PAPER_SCHEMES = {
    "position": ("6/15 (40%)", "25.1 +- 3.8"),
    "impedance": ("11/15 (73%)", "22.4 +- 4.2"),
    "vic": ("15/15 (100%)", "16.3 +- 3.1"),
}
PAPER_DS = {"eps_sync_mm": "2.1 +- 0.9", "eps_dec_mm": "2.6 +- 1.1"}
INSERT_AXIS = 2  # the impedance target frame's z is the tool (= insertion) axis


@dataclass(frozen=True)
class ControllerCfg:
    name: str
    k_trans: float  # N/m, all three translational axes of both arms
    k_rot: float  # N m/rad
    d_rot: float  # N m s/rad

    def __post_init__(self) -> None:
        if self.name not in CONTROLLERS:
            raise SnapfitError(f"controller must be one of {CONTROLLERS}, got {self.name!r}")


@dataclass(frozen=True)
class DetectorCfg:
    name: str
    delay_ms: float = 20.0  # oracle: true onset + this delay
    path: str | None = None  # checkpoint directory (or a train out dir holding checkpoint/)
    label: str = ""  # how tables call it (snapnet, cnn1d ...)
    refractory_s: float = 1.0
    tolerance_s: float = 0.3  # a detection later than onset + this is a miss
    # Gate (paper, Discussion: restrict detection to the final insertion / mating region):
    # "phase3" = the whole insertion phase; "approach" = in phase 3 once arm 2 has moved to
    # within gate_mm of where the plan expects contact (its own state and plan only).
    gate: str = "approach"
    gate_mm: float = 2.0
    threshold: float | None = None  # alarm threshold on p (None: the checkpoint's own tau)

    def __post_init__(self) -> None:
        if self.gate not in ("phase3", "approach"):
            raise SnapfitError(f"detector.gate must be phase3 or approach, got {self.gate!r}")


@dataclass(frozen=True)
class TrialCfg:
    part: str
    controller: ControllerCfg
    detector: DetectorCfg
    ds: DSParams
    vic: VICParams
    layout: Layout
    misalignment_mm: float
    seed: int
    depth_error_mm: float = 0.0  # axial perception error: uniform in +- this (mm)
    robots: tuple[str, str] = ("fr3", "heal")
    settle_s: float = 1.0
    phase3_timeout_s: float = 40.0
    hold_lock_mm: float = 1.0  # arm 1 stops converging this far before the planned contact
    max_s: float = 150.0


def trial_cfg(cfg: DictConfig) -> TrialCfg:
    c = OmegaConf.to_container(cfg, resolve=True)
    assert isinstance(c, dict)
    ctl, det = c["controller"], c["detector"]
    if det.get("name") not in DETECTORS:
        raise SnapfitError(f"detector must be one of {DETECTORS} (or a checkpoint preset)")
    try:
        return TrialCfg(
            part=str(c["part"]["name"] if isinstance(c["part"], dict) else c["part"]),
            controller=ControllerCfg(
                str(ctl["name"]), float(ctl["k_trans"]), float(ctl["k_rot"]), float(ctl["d_rot"])
            ),
            detector=DetectorCfg(
                name=str(det["name"]),
                delay_ms=float(det.get("delay_ms", 20.0)),
                path=det.get("path"),
                label=str(det.get("label") or det["name"]),
                refractory_s=float(det.get("refractory_s", 1.0)),
                tolerance_s=float(det.get("tolerance_s", 0.3)),
                gate=str(det.get("gate", "approach")),
                gate_mm=float(det.get("gate_mm", 2.0)),
                threshold=None if det.get("threshold") is None else float(det["threshold"]),
            ),
            ds=DSParams(**c["ds"]),
            vic=VICParams(**c["vic"]),
            layout=Layout.from_dict(c["layout"]),
            misalignment_mm=float(c["misalignment_mm"]),
            seed=int(c["seed"]),
            depth_error_mm=float(c.get("depth_error_mm", 0.0)),
            robots=tuple(c["robots"]),  # type: ignore[arg-type]
            settle_s=float(c["episode"]["settle_s"]),
            phase3_timeout_s=float(c["episode"]["phase3_timeout_s"]),
            hold_lock_mm=float(c["episode"].get("hold_lock_mm", 1.0)),
            max_s=float(c["episode"]["max_s"]),
        )
    except (TypeError, ValueError) as e:
        raise SnapfitError(f"bad closedloop config: {e}") from None


# -- detectors -------------------------------------------------------------------------------
def checkpoint_dir(path: str | None) -> Path:
    if not path or path == "???":
        raise SnapfitError("detector=checkpoint needs detector.path=DIR (a model checkpoint)")
    from snapfit.models import checkpoint_path

    p = checkpoint_path(path)
    if not (p / "config.json").is_file():
        raise SnapfitError("no model checkpoint here (train one with `snapfit train`)", p)
    return p


class _Detector:
    """Uniform wrapper: ``step(t, sample, gate_open, onset) -> (p, event, step_seconds)``."""

    def __init__(self, cfg: DetectorCfg, n_joints: int) -> None:
        self.cfg = cfg
        self.threshold = float("nan")
        self.stream = None
        self.index: np.ndarray | None = None
        if cfg.name == "checkpoint":
            import torch

            from snapfit.models import StreamingDetector, load

            torch.set_num_threads(1)  # one core for the whole loop (the benchmark's premise)

            det = load(checkpoint_dir(cfg.path))
            names = [f"joint_vel_{j}" for j in range(n_joints)]
            missing = [c for c in det.channels if c not in names]
            if missing:
                raise SnapfitError(
                    f"detector needs channels {missing}; the closed loop feeds the holding "
                    f"arm's joint velocities ({names[0]}..{names[-1]}) as in the paper",
                    cfg.path,
                )
            self.index = np.array([names.index(c) for c in det.channels])
            self.threshold = float(det.threshold if cfg.threshold is None else cfg.threshold)
            self.stream = StreamingDetector(
                det, threshold=self.threshold, refractory_s=cfg.refractory_s
            )
        self.fired = False
        self.armed = False

    def step(
        self, t: float, sample: np.ndarray, gate_open: bool, onset: float | None
    ) -> tuple[float, bool, float]:
        if self.cfg.name == "none":
            return float("nan"), False, 0.0
        if self.cfg.name == "oracle":
            hit = onset is not None and gate_open and not self.fired
            hit = hit and t >= onset + self.cfg.delay_ms * 1e-3 - 1e-9
            self.fired |= hit
            return float(hit), hit, 0.0
        assert self.stream is not None and self.index is not None
        # Armed only once p has been below threshold with the gate open: an event is an
        # onset, and a p already high when listening starts (the holding arm still settling
        # from transport) is not one. Without this, a checkpoint fired on the first gated
        # sample (p 0.89 at the gate opening, 0.002 a quarter second later; trial 0).
        out = self.stream.step(
            sample[self.index].astype(np.float32), gate_open=gate_open and self.armed
        )
        if gate_open and out.p < self.threshold:
            self.armed = True
        return float(out.p), bool(out.event), float(out.latency_s)


# -- one trial -------------------------------------------------------------------------------
def _perception_error(rng: np.random.Generator, radius_mm: float, u: np.ndarray) -> np.ndarray:
    """Uniform in a disc of ``radius_mm`` perpendicular to the insertion axis (m)."""
    # horizontal axis: (u x z, u x (u x z)); vertical: (x, u x x)
    a = np.cross(u, [0.0, 0.0, 1.0]) if abs(u[2]) < 0.9 else perpendicular(u)
    a /= np.linalg.norm(a)
    b = np.cross(u, a)
    r = radius_mm * 1e-3 * np.sqrt(rng.uniform())
    th = rng.uniform(0, 2 * np.pi)
    return r * (np.cos(th) * a + np.sin(th) * b)


def keyframes(w: BimanualWorld, delta: np.ndarray) -> list[np.ndarray]:
    """p^(1..4) of both arms' tool tips ("Experimental Setup"): rest, grasp, staging,
    hold (arm 1, = staging) / end of insertion (arm 2). Arm 2's staging and end carry the
    perception error ``delta`` (where it believes the mate is: lateral and along the axis)."""
    L = w.layout
    u = w.u
    entry = np.array(L.assembly) - L.mate_depth_mm * 1e-3 * u  # groove entry at staging
    stage2 = entry - L.approach_gap_mm * 1e-3 * u + delta
    end2 = entry + (w.part.seat_mm + L.overtravel_mm) * 1e-3 * u + delta
    k1 = np.array([L.rest_hold, L.fixture_hold, L.assembly, L.assembly], float)
    k2 = np.array([L.rest_insert, L.fixture_insert, stage2, end2], float)
    return [k1, k2]


def check_reach(w: BimanualWorld, kf: list[np.ndarray]) -> None:
    """Every keyframe must be reachable with the task's tool orientation: an unreachable
    one leaves the arm at its joint limits with the tool tilted (at assembly z = 0.40 m the
    FR3 sat 118 mrad off, which moved the groove entry ~0.9 mm sideways: jams)."""
    for i in (HOLD, INSERT):
        for j in range(4):
            try:
                solve_ik(w.model, w.specs[i], PREFIX[i], kf[i][j], w.quat[i])
            except RuntimeError as e:
                raise SnapfitError(
                    f"keyframe p{i + 1}^({j + 1}) {np.round(kf[i][j], 3).tolist()} is out of "
                    f"{w.robots[i]}'s reach with the tool along the insertion axis ({e})"
                ) from None


@dataclass
class TrialResult:
    metrics: dict[str, Any]
    episode: Episode
    aligned_force: np.ndarray  # contact force on a fixed grid around the snap onset


ALIGN_T = np.arange(-20.0, 25.0, 0.02)  # s around the snap-through, for the force figure


def run_trial(c: TrialCfg, trial: int) -> TrialResult:
    """Simulate one pick-transport-insert episode; deterministic for (c, trial)."""
    wall0 = time.perf_counter()
    rng = np.random.default_rng([c.seed, trial])
    # this trial's part: the synthesis's part-to-part spread of the latch force
    f_scale = draw_f_peak_scale(np.random.default_rng([c.seed, trial, 2]))
    part = load_part(c.part).scaled(f_peak=f_scale)
    w = BimanualWorld(part, c.layout, c.robots)
    lateral = _perception_error(rng, c.misalignment_mm, w.u)
    along = rng.uniform(-1.0, 1.0) * c.depth_error_mm * 1e-3
    delta = lateral + along * w.u
    kf = keyframes(w, delta)
    check_reach(w, kf)
    w.place_arms((kf[HOLD][0], kf[INSERT][0]))
    quats = [np.tile(w.quat[i], (4, 1)) for i in (HOLD, INSERT)]
    ds = BimanualDS(kf, quats, c.ds)
    ctl = c.controller
    for arm in w.ctl:
        arm.alpha = c.vic.alpha
        arm.rot_damping = ctl.d_rot
        arm.set_stiffness([ctl.k_trans] * 3 + [ctl.k_rot] * 3)
    sched = StiffnessSchedule(c.vic)
    spec = w.specs[HOLD]
    n = spec.n_joints
    enc = sensors.JointEncoder(**spec.encoder)
    sensor = StreamingJointVel(enc, n, np.random.default_rng([c.seed, trial, 1]))
    det = _Detector(c.detector, n)
    sub = int(round(1.0 / (c.ds.rate_hz * w.model.opt.timestep)))
    block = np.empty((sub, n))
    x_ref = w.ee_pos().copy()
    bodies = w.logged_bodies()
    act0 = [a.act0 for a in w.ctl]
    R = np.empty(9)

    log: dict[str, list] = {
        k: []
        for k in (
            "t",
            "pos",
            "quat",
            "force",
            "K",
            "z",
            "err",
            "p",
            "phase",
            "depth",
            "gate",
            "xref",
            "qd",
        )
    }
    detections: list[float] = []
    det_lat: list[float] = []
    gated_events: list[float] = []
    t_end = c.max_s
    t_phase3: float | None = None
    t_trigger: float | None = None
    t_snap: float | None = None  # snap-through: the first latch passed (see module doc)
    sync_err: list[float] = []
    dec_err: list[float] = []
    n_ticks = int(round(c.max_s * c.ds.rate_hz))
    setup_s = time.perf_counter() - wall0  # world build, IK, model load: not sim time
    loop0 = time.perf_counter()
    for _ in range(n_ticks):
        pos = w.ee_pos()
        cmd = ds.step(pos)
        if cmd.switched:
            if cmd.phase == 2:  # pick-up done: close both grippers
                w.grasp(HOLD)
                w.grasp(INSERT)
            elif cmd.phase == 3:
                # The holding arm holds its posture too: null-space target := its joints now.
                # Left at the rest pose's IK (place_arms), the 7-DoF arm's posture spring
                # drags its redundant joints (0, 2, 3, 5, 6) at 1-2 mrad/s through the whole
                # hold, 10-20x the encoder noise; the dataset's arms sit at their posture
                # target and never do that, so the detector took the drift for an event.
                w.ctl[HOLD].q_post = w.data.qpos[w.hold_qadr].copy()
                w.contact_on = True
                t_phase3 = w.t
                t_end = min(t_end, w.t + c.phase3_timeout_s)
            elif cmd.phase == 4:
                t_end = min(t_end, w.t + c.settle_s)
        if cmd.phase in (1, 2):
            sync_err.append(float(cmd.err.mean()))
        elif cmd.phase == 3 and t_trigger is None:
            dec_err.append(float(cmd.err[INSERT]))
        x_ref += cmd.vel / c.ds.rate_hz
        for i, arm in enumerate(w.ctl):
            arm.set_target(x_ref[i], cmd.quat[i])
            # feed-forward D x_ref' in the target frame (the damper's reference velocity)
            mujoco.mju_quat2Mat(R, cmd.quat[i])
            w.data.ctrl[act0[i] : act0[i] + 3] = arm.D[:3] * (R.reshape(3, 3).T @ cmd.vel[i])
        fmax_block = 0.0
        for j in range(sub):
            if sched.t_s is not None:
                k, d = sched.at(w.t)
                w.ctl[HOLD].set_axis(INSERT_AXIS, k, d)
            w.step()
            block[j] = w.hold_joint_vel()
            fmax_block = max(fmax_block, w.iface.force)
            if t_snap is None and w.law.n_passed and not w.law.broken:
                t_snap = w.t
        sample = sensor.push(block)
        # listening from the insertion phase on, settling included: with a short overtravel
        # arm 2 reaches p2^(4) (phase 4) just as the latch gives, and that snap counts
        gate = ds.phase >= 3
        moved = float((w.ee_pos()[INSERT] - kf[INSERT][2]) @ w.u) if gate else 0.0
        # The holding arm has converged to p1^(4) during the approach (DS, eq. 6 on its
        # measured pose); it keeps that reference from hold_lock_mm before the planned
        # contact on, so the insertion meets its impedance, not an integrator.
        lock = moved >= (c.layout.approach_gap_mm - c.hold_lock_mm) * 1e-3
        if gate and lock and not ds.stopped[HOLD]:
            ds.stop(HOLD)
        if gate and c.detector.gate == "approach":
            gate = moved >= (c.layout.approach_gap_mm - c.detector.gate_mm) * 1e-3
        p, event, step_s = det.step(w.t, sample, gate, t_snap)
        if step_s:
            det_lat.append(step_s)
        if event:
            gated_events.append(w.t)
            if t_trigger is None:
                detections.append(w.t)
                if ctl.name == "vic":
                    t_trigger = w.t
                    sched.trigger(w.t)
                    # motion termination: the DS stops commanding arm 2, so its impedance
                    # equilibrium x_ref freezes (what a stopped velocity command means)
                    ds.stop(INSERT)
                    w.data.ctrl[act0[INSERT] : act0[INSERT] + 3] = 0.0
                    t_end = min(t_end, w.t + c.settle_s)
            else:
                detections.append(w.t)
        if w.law.broken:
            t_end = min(t_end, w.t + 0.3)
        log["t"].append(w.t)
        log["pos"].append(w.data.xpos[bodies].copy())
        log["quat"].append(w.data.xquat[bodies].copy())
        log["force"].append(fmax_block)
        log["K"].append(w.ctl[HOLD].K[INSERT_AXIS])
        log["z"].append(cmd.z.copy())
        log["err"].append(cmd.err.copy())
        log["p"].append(p)
        log["phase"].append(cmd.phase)
        log["depth"].append(w.iface.depth if w.contact_on else np.nan)
        log["gate"].append(gate)
        log["xref"].append(float(x_ref[INSERT] @ w.u))
        log["qd"].append(sample.copy())
        if w.t >= t_end - 1e-9:
            break
    wall = time.perf_counter() - loop0
    law = w.law
    onset = t_snap
    # a jam happens at the lead-in, before any latch force: pushed on, a jammed part may break
    # later (``fractured``), but the jam is what failed (as in the synthesis)
    if law.jammed:
        outcome = "jam"
    elif law.broken:
        outcome = "fracture"
    elif law.latched:
        outcome = "success"
    elif t_trigger is not None and onset is None:
        outcome = "premature_halt"  # a false trigger stopped the insertion before the snap
    else:
        outcome = "no_engagement"
    latency = None
    false_trig = repeats = 0
    for te in gated_events:
        if onset is not None and onset <= te <= onset + c.detector.tolerance_s:
            if latency is None:
                latency = te - onset
        elif latency is not None:
            # the detector still on the same snap once its refractory time is over (VIC's
            # softening arm moves): a repeat of a detected event, not a false trigger
            repeats += 1
        else:
            false_trig += 1
    t_arr = np.asarray(log["t"])
    force = np.asarray(log["force"])
    # what the detector would have fired on outside the insertion phase (the gate hid it):
    # rising edges of p >= threshold during pick-up and transport
    above = np.nan_to_num(np.asarray(log["p"], float), nan=0.0) >= det.threshold
    closed = ~np.asarray(log["gate"], bool)
    ungated = int(np.sum(above[1:] & ~above[:-1] & closed[1:])) if np.isfinite(det.threshold) else 0
    # on the figure's grid, aligned at the snap-through (at the episode's end without one)
    t_ref = onset if onset is not None else float(t_arr[-1])
    in3 = np.where(np.asarray(log["phase"]) >= 3, force, np.nan)
    aligned = np.interp(ALIGN_T + t_ref, t_arr, in3, left=np.nan, right=np.nan)
    pre = force[t_arr <= onset] if onset is not None else force
    post = force[t_arr > onset] if onset is not None else force[:0]
    sim_s = float(w.t)
    lat = np.asarray(det_lat) if det_lat else np.zeros(1)
    metrics: dict[str, Any] = {
        "trial": trial,
        "part": c.part,
        "controller": ctl.name,
        "detector": c.detector.label,
        "vic_schedule": c.vic.schedule,
        "seed": c.seed,
        "misalignment_mm": float(np.linalg.norm(lateral) * 1e3),
        "depth_error_mm": float(along * 1e3),
        "overtravel_mm": float(c.layout.overtravel_mm),
        "f_peak_N": float(part.latches[0].f_peak_N),
        "outcome": outcome,
        "jam": law.jam_reason,
        "fractured": law.broken,
        "success": outcome == "success",
        "F_max_N": float(law.f_max),
        # the 100 Hz log's block maxima before / after the snap-through: which one sets F_max
        "F_pre_snap_N": float(pre.max()) if pre.size else 0.0,
        "F_post_snap_N": float(post.max()) if post.size else None,
        "snap_s": onset,
        "onset_label_s": law.onsets[0] if law.onsets else None,
        "detected": latency is not None,
        "latency_ms": None if latency is None else latency * 1e3,
        "false_triggers": false_trig,
        "repeat_alarms": repeats,
        "alarms_outside_gate": ungated,
        "trigger_s": t_trigger,
        "eps_sync_mm": float(np.mean(sync_err) * 1e3) if sync_err else None,
        "eps_dec_mm": float(np.mean(dec_err) * 1e3) if dec_err else None,
        "t_phase3_s": t_phase3,
        "sim_s": sim_s,
        "wall_s": wall,  # the simulation loop only (real-time factor = sim_s / wall_s)
        "setup_s": setup_s,
        "rtf": sim_s / wall,
        "det_step_p50_ms": float(np.percentile(lat, 50) * 1e3),
        "det_step_p99_ms": float(np.percentile(lat, 99) * 1e3),
    }
    z = np.asarray(log["z"])
    err = np.asarray(log["err"])
    # normalised error: E_i over the longest segment of the current phase (arm 1's hold
    # segment in phase 3 has zero length; its E_1 is how far the mate is pushed off p^(4))
    seg = np.stack([np.linalg.norm(np.diff(k, axis=0), axis=1) for k in kf])  # [arm, 3]
    phase = np.asarray(log["phase"])
    seg_len = seg.max(axis=0)[np.clip(phase, 1, 3) - 1]
    ep = Episode(
        t=t_arr,
        body_names=[w.model.body(b).name for b in bodies],
        body_pos=np.asarray(log["pos"]),
        body_quat=np.asarray(log["quat"]),
        geoms=[w.geoms_of(b) for b in bodies],
        contact_force=force,
        stiffness=np.asarray(log["K"]),
        phases=z,
        detections=detections,
        snap_times=[] if t_snap is None else [t_snap],
        meta={
            **metrics,
            "perception_error_m": delta.tolist(),
            "keyframes": [k.tolist() for k in kf],
            "onset_labels_s": list(law.onsets),
        },
        series={
            "p": np.asarray(log["p"], float),
            "err_1": err[:, 0],
            "err_2": err[:, 1],
            "err_norm_1": err[:, 0] / seg_len,
            "err_norm_2": err[:, 1] / seg_len,
            "phase": phase.astype(float),
            "depth_mm": np.asarray(log["depth"]) * 1e3,
            "gate": np.asarray(log["gate"], float),
            # arm 2's impedance reference along the insertion axis (frozen when it stops)
            "xref_insert_mm": np.asarray(log["xref"]) * 1e3,
            # what the detector was fed: the holding arm's measured joint velocities (rad/s)
            **{f"joint_vel_{j}": np.asarray(log["qd"])[:, j] for j in range(n)},
        },
    )
    return TrialResult(metrics, ep, aligned)


# -- aggregation -------------------------------------------------------------------------------
def _ms(xs: list[float | None]) -> tuple[float, float, int]:
    v = np.array([x for x in xs if x is not None], float)
    if v.size == 0:
        return float("nan"), float("nan"), 0
    return float(v.mean()), float(v.std()), int(v.size)


def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
    n = len(rows)
    ok = sum(r["success"] for r in rows)
    f = _ms([r["F_max_N"] for r in rows])
    f_pre = _ms([r["F_pre_snap_N"] for r in rows])
    f_post = _ms([r["F_post_snap_N"] for r in rows])
    f_ok = _ms([r["F_max_N"] for r in rows if r["success"]])
    lat = _ms([r["latency_ms"] for r in rows])
    sync = _ms([r["eps_sync_mm"] for r in rows])
    dec = _ms([r["eps_dec_mm"] for r in rows])
    outcomes: dict[str, int] = {}
    for r in rows:
        outcomes[r["outcome"]] = outcomes.get(r["outcome"], 0) + 1
    sim = sum(r["sim_s"] for r in rows)
    wall = sum(r["wall_s"] for r in rows)
    r0 = rows[0]
    return {
        "part": r0["part"],
        "controller": r0["controller"],
        "detector": r0["detector"],
        "vic_schedule": r0["vic_schedule"],
        "overtravel_mm": r0.get("overtravel_mm", float("nan")),
        "trials": n,
        "successes": ok,
        "outcomes": outcomes,
        "F_max_mean_N": f[0],
        "F_max_std_N": f[1],
        "F_pre_snap_mean_N": f_pre[0],
        "F_post_snap_mean_N": f_post[0],
        "F_max_success_mean_N": f_ok[0],
        "F_max_success_std_N": f_ok[1],
        "detected": sum(r["detected"] for r in rows),
        "latency_mean_ms": lat[0],
        "latency_std_ms": lat[1],
        "false_triggers": sum(r["false_triggers"] for r in rows),
        "repeat_alarms": sum(r.get("repeat_alarms", 0) for r in rows),
        "alarms_outside_gate": sum(r.get("alarms_outside_gate", 0) for r in rows),
        "eps_sync_mean_mm": sync[0],
        "eps_sync_std_mm": sync[1],
        "eps_dec_mean_mm": dec[0],
        "eps_dec_std_mm": dec[1],
        "sim_s": sim,
        "wall_s": wall,
        "rtf": sim / wall if wall else float("nan"),
        "det_step_p99_ms": max(r["det_step_p99_ms"] for r in rows),
    }


TABLE_COLS = (
    "controller",
    "detector",
    "schedule",
    "overtravel (mm)",
    "success",
    "paper success",
    "F_max (N)",
    "paper F_max (N)",
    "F pre/post snap (N)",
    "outcomes",
    "detected",
    "latency (ms)",
    "false triggers",
    "eps_sync (mm)",
    "eps_dec (mm)",
    "RTF",
)


def _pm(m: float, s: float, fmt: str = ".1f") -> str:
    return "n/a" if not np.isfinite(m) else f"{m:{fmt}} +- {s:{fmt}}"


def _row_order(s: dict[str, Any]) -> tuple:
    return (
        s["overtravel_mm"],
        CONTROLLERS.index(s["controller"]),
        s["detector"],
        s["vic_schedule"],
    )


def table_rows(summaries: list[dict[str, Any]]) -> list[dict[str, str]]:
    rows = []
    for s in sorted(summaries, key=_row_order):
        paper = PAPER_SCHEMES[s["controller"]] if s["part"] == "lens_frame" else ("-", "-")
        n, ok = s["trials"], s["successes"]
        rows.append(
            {
                "controller": s["controller"],
                "detector": s["detector"],
                "schedule": s["vic_schedule"] if s["controller"] == "vic" else "-",
                "overtravel (mm)": f"{s['overtravel_mm']:g}",
                "success": f"{ok}/{n} ({100 * ok / n:.0f}%)",
                "paper success": paper[0],
                "F_max (N)": _pm(s["F_max_mean_N"], s["F_max_std_N"]),
                "paper F_max (N)": paper[1],
                "F pre/post snap (N)": f"{s['F_pre_snap_mean_N']:.1f} / "
                f"{s['F_post_snap_mean_N']:.1f}",
                "outcomes": " ".join(f"{k}:{v}" for k, v in sorted(s["outcomes"].items())),
                "detected": f"{s['detected']}/{n}",
                "latency (ms)": _pm(s["latency_mean_ms"], s["latency_std_ms"], ".0f"),
                "false triggers": str(s["false_triggers"])
                + (f" (+{s['repeat_alarms']} repeats)" if s.get("repeat_alarms") else ""),
                "eps_sync (mm)": _pm(s["eps_sync_mean_mm"], s["eps_sync_std_mm"]),
                "eps_dec (mm)": _pm(s["eps_dec_mean_mm"], s["eps_dec_std_mm"]),
                "RTF": f"{s['rtf']:.1f}x",
            }
        )
    return rows


def _atomic_text(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.partial")
    tmp.write_text(text)
    os.replace(tmp, path)


def write_table(out: Path, summaries: list[dict[str, Any]]) -> Path:
    rows = table_rows(summaries)
    part = summaries[0]["part"]
    n = sorted({s["trials"] for s in summaries})
    n = [n[0], n[-1]] if len(n) > 1 else n
    head = (
        f"# Insertion schemes on {part} ({'-'.join(map(str, n))} trials per row)\n\n"
        "Paper columns: Table 'Ablation on insertion scheme' (lens-frame only). "
        f"Paper DS table: eps_sync {PAPER_DS['eps_sync_mm']} mm, "
        f"eps_dec {PAPER_DS['eps_dec_mm']} mm.\n\n"
    )
    md = "| " + " | ".join(TABLE_COLS) + " |\n|" + "---|" * len(TABLE_COLS) + "\n"
    md += "".join("| " + " | ".join(r[c] for c in TABLE_COLS) + " |\n" for r in rows)
    # F_max change relative to fixed impedance on the same trajectory (the paper's ~30% claim)
    base = {s["overtravel_mm"]: s for s in summaries if s["controller"] == "impedance"}
    many = len({s["overtravel_mm"] for s in summaries}) > 1
    lines = []
    for s in sorted(summaries, key=_row_order):
        ref = base.get(s["overtravel_mm"])
        b = ref["F_max_mean_N"] if ref else float("nan")
        b_ok = ref.get("F_max_success_mean_N", float("nan")) if ref else float("nan")
        if s["controller"] == "impedance" or not np.isfinite(b) or b <= 0:
            continue
        name = f"{s['controller']}/{s['detector']}"
        name += f" ({s['vic_schedule']})" if s["controller"] == "vic" else ""
        name += f", overtravel {s['overtravel_mm']:g} mm" if many else ""
        if s["successes"] == 0 and s["F_max_mean_N"] == 0.0:
            lines.append(f"- {name}: no insertion (every trial halted before contact)")
            continue
        line = f"- {name}: F_max {100 * (s['F_max_mean_N'] / b - 1):+.0f}% vs fixed impedance"
        ok = s.get("F_max_success_mean_N", float("nan"))
        if np.isfinite(ok) and np.isfinite(b_ok):
            line += (
                f"; successful trials only {ok:.1f} +- {s['F_max_success_std_N']:.1f} N vs "
                f"{b_ok:.1f} N ({100 * (ok / b_ok - 1):+.0f}%)"
            )
        lines.append(line)
    md += "\n" + "\n".join(lines) + "\n" if lines else ""
    _atomic_text(out / "table.md", head + md)
    buf = io.StringIO()
    wr = csv.DictWriter(buf, fieldnames=list(TABLE_COLS))
    wr.writeheader()
    wr.writerows(rows)
    _atomic_text(out / "table.csv", buf.getvalue())
    return out / "table.md"


# -- figures ------------------------------------------------------------------------------------
def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.partial.png")
    fig.savefig(tmp, dpi=110)
    _plt().close(fig)
    os.replace(tmp, path)


def plot_forces(
    path: Path, groups: list[tuple[str, np.ndarray, np.ndarray, float]], ncols: int = 3
) -> None:
    """Contact force in the insertion phase, aligned at the snap-through, one panel per job
    (title, traces [trials, len(ALIGN_T)], snapped [trials] bool, break force). Trials that
    never snapped (jam, fracture, halt) are drawn grey, aligned at their episode's end."""
    plt = _plt()
    ncols = min(ncols, len(groups))
    nrows = -(-len(groups) // ncols)
    fig, axes = plt.subplots(
        nrows, ncols, figsize=(4.4 * ncols, 3.3 * nrows), sharey=True, squeeze=False
    )
    for ax in axes.ravel()[len(groups) :]:
        ax.set_visible(False)
    for ax, (title, traces, snapped, brk) in zip(axes.ravel(), groups, strict=False):
        for tr, ok in zip(traces, snapped, strict=True):
            if ok:
                ax.plot(ALIGN_T, tr, lw=0.8, alpha=0.7)
            else:
                ax.plot(ALIGN_T, tr, lw=0.8, color="0.6", ls="--")
        good = traces[snapped] if snapped.any() else traces[:0]
        if len(good) and np.isfinite(good).any():
            with warnings.catch_warnings():  # all-NaN columns: no trial there
                warnings.simplefilter("ignore")
                mean = np.nanmean(good, axis=0)
            ax.plot(ALIGN_T, mean, "k", lw=1.5, label="mean (snapped)")
        ax.axhline(brk, color="r", ls="--", lw=1, label="break force")
        ax.axvline(0, color="k", ls=":", lw=0.8)
        n_ok = int(snapped.sum())
        ax.set_title(f"{title}: {n_ok}/{len(snapped)} snapped", fontsize=9)
        ax.set_xlabel("time from snap-through (s)")
        fin = np.isfinite(traces)
        if fin.any():
            cols = np.flatnonzero(fin.any(axis=0))
            ax.set_xlim(max(ALIGN_T[cols[0]], -6.0), ALIGN_T[cols[-1]])
        ax.grid(alpha=0.3)
    for r in range(nrows):
        axes[r][0].set_ylabel("contact force (N)")
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    _save(fig, path)


def plot_overtravel(path: Path, summaries: list[dict[str, Any]]) -> None:
    """F_max against the commanded overtravel, one line per scheme: where the push after the
    snap (not the latch) sets the peak, and whether VIC's stop-and-soften lowers it."""
    plt = _plt()
    part = load_part(summaries[0]["part"])
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8))
    schemes: dict[str, list[dict[str, Any]]] = {}
    for s in summaries:
        name = f"{s['controller']} / {s['detector']}"
        name += f" ({s['vic_schedule']})" if s["controller"] == "vic" else ""
        schemes.setdefault(name, []).append(s)
    for name, ss in sorted(schemes.items()):
        ss = sorted(ss, key=lambda s: s["overtravel_mm"])
        x = [s["overtravel_mm"] for s in ss]
        m = np.array([s["F_max_mean_N"] for s in ss])
        sd = np.array([s["F_max_std_N"] for s in ss])
        line = a1.errorbar(x, m, yerr=sd, marker="o", capsize=3, label=name)[0]
        post = [s["F_post_snap_mean_N"] for s in ss]
        a1.plot(x, post, ls=":", color=line.get_color(), lw=1)
        a2.plot(x, [100 * s["successes"] / s["trials"] for s in ss], marker="o", label=name)
    a1.axhline(
        max(la.f_peak_N for la in part.latches),
        color="0.4",
        ls="--",
        lw=1,
        label="nominal latch peak",
    )
    a1.axhline(part.break_N, color="r", ls="--", lw=1, label="break force")
    a1.set_xlabel("commanded overtravel beyond the seat (mm)")
    a1.set_ylabel("F_max (N); dotted: after the snap")
    a2.set_xlabel("commanded overtravel beyond the seat (mm)")
    a2.set_ylabel("success (%)")
    a2.set_ylim(-5, 105)
    a1.legend(fontsize=7)
    for ax in (a1, a2):
        ax.grid(alpha=0.3)
    a1.set_title(f"{part.name}: peak contact force", fontsize=9)
    a2.set_title("success rate", fontsize=9)
    fig.tight_layout()
    _save(fig, path)


def plot_ds(path: Path, ep: Episode) -> None:
    """Normalised tracking error and phase progress per arm, phases shaded (paper's DS fig)."""
    plt = _plt()
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    t = ep.t
    ph = ep.series["phase"]
    shades = {1: 0.93, 2: 0.82, 3: 0.68}
    for ax in (a1, a2):
        for k, g in shades.items():
            sel = ph == k
            if sel.any():
                ax.axvspan(t[sel][0], t[sel][-1], color=str(g), zorder=0)
    arms = (("FR3-like (holds)", "tab:red", "-"), ("Heal-like (inserts)", "tab:blue", "--"))
    for i, (name, col, ls) in enumerate(arms):
        a1.plot(t, ep.series[f"err_norm_{i + 1}"], color=col, ls=ls, label=name)
        a2.plot(t, ep.phases[:, i], color=col, ls=ls, label=name)
    a1.set_ylabel("normalised error E_i / L")
    a2.set_ylabel("phase z_i")
    a2.set_xlabel("time (s); shaded: phase 1 / 2 / 3")
    a1.legend(fontsize=8)
    a1.set_title(f"DS coordination ({ep.meta['controller']}, trial {ep.meta['trial']})", fontsize=9)
    fig.tight_layout()
    _save(fig, path)


# -- jobs and sweeps ---------------------------------------------------------------------------
def _run_one(c: TrialCfg, trial: int, ep_dir: Path | None) -> tuple[dict, np.ndarray]:
    import torch

    torch.set_num_threads(1)
    res = run_trial(c, trial)
    if ep_dir is not None:
        save_episode(res.episode, ep_dir / f"trial-{trial:03d}")
    if trial == 0 and ep_dir is not None:
        plot_ds(ep_dir.parent / "ds_tracking.png", res.episode)
    return res.metrics, res.aligned_force


def run_job(
    c: TrialCfg,
    trials: int,
    out: Path,
    workers: int = 1,
    save: bool = True,
    plots: bool = True,
    progress: bool = True,
) -> dict[str, Any]:
    out.mkdir(parents=True, exist_ok=True)
    ep_dir = out / "episodes" if save else None
    if workers > 1:
        from joblib import Parallel, delayed

        res = Parallel(n_jobs=workers)(delayed(_run_one)(c, k, ep_dir) for k in range(trials))
    else:
        res = []
        for k in range(trials):
            res.append(_run_one(c, k, ep_dir))
            if progress:
                m = res[-1][0]
                lat = "-" if m["latency_ms"] is None else f"{m['latency_ms']:.0f}"
                print(
                    f"  trial {k}: {m['outcome']:<14} F_max {m['F_max_N']:5.1f} N  "
                    f"latency {lat} ms  sim {m['sim_s']:.1f} s  RTF {m['rtf']:.1f}x",
                    flush=True,
                )
    rows = [r[0] for r in res]
    summary = summarise(rows)
    doc = {"summary": summary, "trials": rows, "config": _cfg_doc(c)}
    _atomic_text(out / "summary.json", json.dumps(doc, indent=1, default=_json_default) + "\n")
    np.save(out / "aligned_force.npy", np.stack([r[1] for r in res]))
    buf = io.StringIO()
    wr = csv.DictWriter(buf, fieldnames=list(rows[0]))
    wr.writeheader()
    wr.writerows(rows)
    _atomic_text(out / "trials.csv", buf.getvalue())
    write_table(out, [summary])
    if plots:
        title = f"{c.controller.name} / {c.detector.label}"
        snapped = np.array([r["snap_s"] is not None for r in rows])
        traces = np.stack([r[1] for r in res])
        plot_forces(
            out / "contact_force.png", [(title, traces, snapped, load_part(c.part).break_N)]
        )
        plot_schedules(out / "vic_schedule.png", c.vic)
    return summary


def _json_default(x: Any) -> Any:
    if isinstance(x, np.generic):
        return x.item()
    raise TypeError(type(x))


def _cfg_doc(c: TrialCfg) -> dict[str, Any]:
    """The resolved trial config plus what it ran against (part constants, code version):
    the sim's catalog evolves, so a table says which physics produced it."""
    from dataclasses import asdict

    from snapfit.dataset.store import git_sha

    sha = (git_sha() or "")[:7]
    return {**asdict(c), "part_spec": asdict(load_part(c.part)), "git_sha": sha}


def aggregate_sweep(sweep_dir: Path) -> Path | None:
    """Rebuild the sweep's table and contact-force figure from every finished job."""
    jobs = sorted(p.parent for p in Path(sweep_dir).glob("*/summary.json"))
    if not jobs:
        return None
    sums, groups = [], []
    for j in jobs:
        doc = json.loads((j / "summary.json").read_text())
        s = summarise(doc["trials"])  # from the per-trial rows: one definition of every column
        sums.append(s)
        f = j / "aligned_force.npy"
        if f.is_file():
            title = f"{s['controller']} / {s['detector']}"
            if s["controller"] == "vic":
                title += f" ({s['vic_schedule']})"
            snapped = np.array([r["snap_s"] is not None for r in doc["trials"]])
            groups.append((title, np.load(f), snapped, load_part(s["part"]).break_N))
    path = write_table(Path(sweep_dir), sums)
    if groups:
        plot_forces(Path(sweep_dir) / "contact_force.png", groups)
    if len({s["overtravel_mm"] for s in sums}) > 1:
        plot_overtravel(Path(sweep_dir) / "fmax_vs_overtravel.png", sums)
    return path


class SweepTable(Callback):
    """A hydra callback so `-m` sweeps end with one table for all their jobs."""

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        path = aggregate_sweep(Path(config.hydra.sweep.dir))
        if path is not None:
            print(f"sweep table: {path}")


def _output_dir(cfg: DictConfig) -> tuple[Path, Path | None]:
    """(job dir, sweep dir or None)."""
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    try:
        hc = HydraConfig.get()
    except ValueError:
        return Path(cfg.out), None
    if hc.mode == RunMode.MULTIRUN:
        return Path(hc.runtime.output_dir), Path(hc.sweep.dir)
    return Path(cfg.out), None


def main(cfg: DictConfig) -> dict[str, Any]:
    from snapfit.dataset.guard import check_out_dir

    c = trial_cfg(cfg)
    load_part(c.part)  # unknown part -> one-line error before any work
    if c.detector.name == "checkpoint":
        checkpoint_dir(c.detector.path)
    trials = int(cfg.trials)
    if trials < 1:
        raise SnapfitError("trials must be >= 1")
    out, sweep = _output_dir(cfg)
    check_out_dir(out)  # before the episodes run, not when the table is written
    print(
        f"closedloop: {c.part} controller={c.controller.name} detector={c.detector.label} "
        f"trials={trials} -> {out}",
        flush=True,
    )
    s = run_job(c, trials, out, int(cfg.workers), bool(cfg.save_episodes), bool(cfg.plots))
    print(
        f"{s['controller']}/{s['detector']}: success {s['successes']}/{s['trials']}, "
        f"F_max {s['F_max_mean_N']:.1f} +- {s['F_max_std_N']:.1f} N, detected "
        f"{s['detected']}/{s['trials']}, latency {s['latency_mean_ms']:.0f} ms, false "
        f"triggers {s['false_triggers']} (+{s['alarms_outside_gate']} outside the gate), "
        f"eps_sync {s['eps_sync_mean_mm']:.1f} mm, eps_dec "
        f"{s['eps_dec_mean_mm']:.1f} mm, RTF {s['rtf']:.1f}x"
    )
    if sweep is not None:
        aggregate_sweep(sweep)
    print(f"table: {out / 'table.md'}")
    return s
