"""Reflected mass and joint damping of each arm along the insertion axis at the assembly."""

# ruff: noqa: E402, E501, B905, SIM115, SIM401  (a measurement script: imports after the
# hydra schema registration / monkeypatching, long report lines)

import mujoco
import numpy as np
from hydra import compose, initialize_config_module

from snapfit.schemas import register

register()
from snapfit.closedloop import trial as T
from snapfit.closedloop.config import trial_cfg
from snapfit.sim.bimanual import HOLD, INSERT, PREFIX, BimanualWorld

with initialize_config_module("snapfit.conf", version_base="1.3"):
    cfg = compose("closedloop", overrides=["controller=impedance"])
c = trial_cfg(cfg)
w = BimanualWorld(c.part_spec, c.layout, c.robots)
kf = T.keyframes(w, np.zeros(3))
w.place_arms((kf[0][2], kf[1][3] - 0.001 * w.u), work=(kf[0][2], kf[1][2]))
m, d = w.model, w.data
mujoco.mj_forward(m, d)
for arm in (HOLD, INSERT):
    jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    mujoco.mj_jacSite(m, d, jp, jr, w.site[arm])
    Minv = np.zeros((m.nv, m.nv))
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    sl = w.ctl[arm].dof
    Ma = M[sl, sl]
    J = np.vstack([jp[:, sl], jr[:, sl]])
    Ai = J @ np.linalg.solve(Ma, J.T)  # 6x6 inverse op-space inertia
    u6 = np.concatenate([w.u, np.zeros(3)])
    lam_free = 1 / (u6 @ Ai @ u6)  # u only, rotations free
    Lam = np.linalg.inv(Ai)
    lam_fix = u6 @ Lam @ u6  # rotations held (stiff k_rot?)
    B = np.diag(m.dof_damping[sl])
    Jp = np.linalg.pinv(J)
    c_u = u6 @ Jp.T @ B @ Jp @ u6
    M0 = Ma - np.diag(m.dof_armature[sl])
    lam_noarm = 1 / (u6 @ J @ np.linalg.solve(M0, J.T) @ u6)
    print(
        PREFIX[arm],
        f"reflected mass along u: {lam_free:.2f} kg (rot free), {lam_fix:.2f} kg (rot locked), without armature {lam_noarm:.2f} kg; joint damping reflected ~{c_u:.0f} N s/m; sigma_min(J) {np.linalg.svd(J, compute_uv=False).min():.3f}",
    )
