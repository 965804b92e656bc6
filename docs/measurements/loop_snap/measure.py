"""Per 1 ms step through the latch drop of one closed-loop impedance trial (seed 0, trial 0):
part-vs-mate state and each force term, written to $REC (default loop_snap_rec.json).
Usage: measure.py [hydra overrides]; then analyze.py [file]."""

# ruff: noqa: E402, E501, B905, SIM115, SIM401  (a measurement script: imports after the
# hydra schema registration / monkeypatching, long report lines)

"""Instrument one closed-loop impedance trial (seed 0, trial 0): per physics step through
the lens_frame latch drop, log part-vs-mate state and every force term."""
import json
import os
import sys

import mujoco
import numpy as np
from hydra import compose, initialize_config_module

from snapfit.closedloop import trial as T
from snapfit.closedloop.config import trial_cfg
from snapfit.schemas import register
from snapfit.sim import bimanual as B

register()

overrides = sys.argv[1:]
rec = []
orig_step = B.BimanualWorld.step


def step(self):
    orig_step(self)
    if not self.contact_on or not self.law.contact:
        return
    m, d = self.model, self.data
    law = self.law
    it = self.iface
    x, v = it.depth, it.vel
    la = law.part.latches[0]
    s, e, pk, r, sh = (
        la.start_mm * 1e-3,
        la.engage_mm * 1e-3,
        la.f_peak_N,
        la.drop_mm * 1e-3,
        la.shape,
    )
    uu = x - s
    if uu <= 0:
        fl = 0.0
    elif uu < e:
        fl = pk * (uu / e) ** sh
    elif uu < e + r:
        fl = pk * (1 - (uu - e) / r)
    else:
        fl = 0.0
    eng = min(1.0, x / law._lead_in) if x > 0 else 0.0
    ffric = eng * law._friction(v, 0.0)
    u = self.u
    ctl = self.ctl[B.INSERT]
    a0 = ctl.act0
    # controller force along the tool axis (z of target frame), on the ee
    f_ctl_z = float(d.actuator_force[a0 + 2])
    row = dict(
        t=self.t,
        x=x,
        v=v,
        f=it.force,
        f_latch=fl,
        f_fric=ffric,
        f_rest=it.force - fl - ffric,
        damping=law.last_damping,
        passed=law.n_passed,
        onset=len(law.onsets),
    )
    if self.damper is not None:
        j = m.joint("heal/pad").id
        qa, da = m.jnt_qposadr[j], m.jnt_dofadr[j]
        row["pad_q"] = float(d.qpos[qa])
        row["pad_qd"] = float(d.qvel[da])
        row["pad_k_force"] = float(-m.jnt_stiffness[j] * d.qpos[qa])
        row["pad_c_force"] = float(-m.dof_damping[da] * d.qvel[da])
        row["damper_act_force"] = float(d.actuator_force[self.damper.actuator])
    row["f_ctl_z"] = f_ctl_z
    row["dry_N"] = law.dry_N
    row["coulomb"] = law.coulomb_N
    row["ctl_ff"] = float(d.ctrl[a0 + 2])
    # ee velocity along u; mate velocity along u
    vel = np.zeros(6)
    mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_SITE, self.site[B.INSERT], vel, 0)
    row["v_ee"] = float(vel[3:] @ u)
    mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, self.mate, vel, 0)
    row["v_mate"] = float(vel[3:] @ u)
    row["ee_u"] = float(d.site_xpos[self.site[B.INSERT]] @ u)
    row["ref_u"] = float(d.mocap_pos[ctl.mocap] @ u)
    # joint friction (frictionloss) on arm 2: constraint force at its dofs of friction rows
    sl = ctl.dof
    row["qfrc_constraint_arm2"] = d.qfrc_constraint[sl].tolist()
    row["qfrc_passive_arm2"] = d.qfrc_passive[sl].tolist()
    row["qvel_arm2"] = d.qvel[sl].tolist()
    row["qfrc_actuator_arm2"] = d.qfrc_actuator[sl].tolist()
    row["qfrc_applied_arm2"] = d.qfrc_applied[sl].tolist()
    row["imp_force"] = d.actuator_force[a0 : a0 + 3].tolist()
    rec.append(row)


B.BimanualWorld.step = step
with initialize_config_module("snapfit.conf", version_base="1.3"):
    cfg = compose(
        "closedloop", overrides=["controller=impedance", "episode.settle_s=0.5", *overrides]
    )
c = trial_cfg(cfg)
res = T.run_trial(c, 0)
mt = res.metrics
print({k: mt[k] for k in ("outcome", "snap_s", "onset_label_s", "F_max_N", "t_phase3_s", "wall_s")})
json.dump(
    dict(
        metrics={k: v for k, v in mt.items() if isinstance(v, (int, float, str, type(None)))},
        rec=rec,
    ),
    open(os.environ.get("REC", "loop_snap_rec.json"), "w"),
)
