"""Reproduce the numerical blow-up of a rim-jammed lens on grasp pads (issue 19 note, s29).

    python docs/measurements/lens_blowup/trial.py [TRIAL_ID] [C_WALL]

Runs one trial of `snapfit synth preset=paper` (default 58, a lens that lands 1.14 mm off
the frame's axis at 64 mm/s) and prints, per physics step around the jam, the law's depth,
velocity and force, the pad joint, and the law damper's actuator force and velocity after
`mj_step2`. C_WALL overrides the jam wall's damping (SnapLaw._c_wall, 400 N s/m).
Seen at commit ab023da: the damper switches on and off every step, the pad velocity
reverses sign each step at ~0.9x its magnitude, and the oscillation grows until the FR3's
torques saturate (joint speeds ~120 rad/s, f_max 49 kN).
"""

from __future__ import annotations

import sys
from pathlib import Path

import mujoco
from hydra import compose, initialize_config_module

from snapfit.schemas import register
from snapfit.sim import collect
from snapfit.synth import app

tid = int(sys.argv[1]) if len(sys.argv) > 1 else 58
c_wall = float(sys.argv[2]) if len(sys.argv) > 2 else None
register()
with initialize_config_module("snapfit.conf", version_base=None):
    cfg = compose("synth", overrides=["preset=paper", "out=/tmp/unused"])
spec = app.plan_trial(app.resolve_options(cfg, Path("/tmp/unused")), tid)

rows: list[str] = []
make_law, step2 = collect.make_law, mujoco.mj_step2


def law_with_log(*a, **k):  # noqa: ANN002, ANN003, ANN201
    law = make_law(*a, **k)
    if c_wall is not None:
        law._c_wall = c_wall
    step = law.step

    def logged(x, v, lx, ly, t):  # noqa: ANN001, ANN202
        f = step(x, v, lx, ly, t)
        rows.append(
            f"t {t:.3f} x {x * 1e3:7.3f} mm v {v * 1e3:8.1f} mm/s f {f[0]:8.2f} N "
            f"jam {law.jam_reason} c {law.last_damping:.0f}"
        )
        return f

    law.step = logged
    return law


def step2_with_log(m, d):  # noqa: ANN001, ANN202
    step2(m, d)
    if rows and rows[-1].startswith("t") and m.njnt > 7:
        dof = m.jnt_dofadr[m.joint("pad").id]
        a = m.actuator("law_damper").id
        rows[-1] += (
            f" | pad q {d.qpos[m.jnt_qposadr[m.joint('pad').id]] * 1e3:7.3f} mm "
            f"qd {d.qvel[dof]:7.3f} m/s damper F {d.actuator_force[a]:8.2f} N "
            f"(v_n {d.actuator_velocity[a]:7.3f} m/s) "
            f"arm |qd| {abs(d.qvel[:7]).max():.2f}"
        )


collect.make_law, mujoco.mj_step2 = law_with_log, step2_with_log
_, facts, _ = collect.simulate(spec)
print(spec.part, f"{spec.speed_mm_s:.0f} mm/s", facts.get("outcome"), "f_max", facts.get("f_max_N"))
first = next(i for i, r in enumerate(rows) if " jam rim" in r or " jam wedged" in r)
for r in rows[first - 1 : first + 12] + rows[first + 12 : first + 140 : 8]:
    print(r)
