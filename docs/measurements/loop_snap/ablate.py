"""The loop drop (label onset to end of drop) with loss terms switched off: ABL=nodamp1,
nofric1, noarm1 (arm 2, Heal), ...0 (arm 1, FR3); hydra overrides as arguments."""

# ruff: noqa: E402, E501, B905, SIM115, SIM401  (a measurement script: imports after the
# hydra schema registration / monkeypatching, long report lines)

import os
import sys

from hydra import compose, initialize_config_module

from snapfit.schemas import register

register()
from snapfit.closedloop import trial as T
from snapfit.closedloop.config import trial_cfg
from snapfit.sim import bimanual as B
from snapfit.sim import parts as P

abl = os.environ.get("ABL", "")
orig = B.BimanualWorld.__post_init__


def post(self):
    orig(self)
    m = self.model
    for arm, pre in ((0, "fr3/"), (1, "heal/")):
        n = self.specs[arm].n_joints
        j0 = m.joint(f"{pre}j0").id
        da = int(m.jnt_dofadr[j0])
        sl = slice(da, da + n)
        if f"nodamp{arm}" in abl:
            m.dof_damping[sl] = 0
        if f"nofric{arm}" in abl:
            m.dof_frictionloss[sl] = 0
        if f"noarm{arm}" in abl:
            m.dof_armature[sl] = 0


B.BimanualWorld.__post_init__ = post
if "veps" in abl:
    P.V_EPS = float(abl.split("veps=")[1].split(",")[0])
with initialize_config_module("snapfit.conf", version_base="1.3"):
    cfg = compose(
        "closedloop", overrides=["controller=impedance", "episode.settle_s=0.5", *sys.argv[1:]]
    )
c = trial_cfg(cfg)
mt = T.run_trial(c, 0).metrics
print(
    f"ABL={abl!r} {sys.argv[1:]} -> {mt['outcome']} drop {(mt['snap_s'] - mt['onset_label_s']) * 1e3:.0f} ms F_max {mt['F_max_N']:.2f}",
    flush=True,
)
