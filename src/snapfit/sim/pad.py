"""Grasp pads: the elastomer between a gripper's fingertips and the part it holds.

Without them the part is rigid in the hand, so a latch's snap-through has to drag the arm's
inertia and damping with it (the loop measured 337 ms from the latch peak to the end of
the drop). With them the part sits on a spring-damper along the tool axis (a MuJoCo slide
joint with ``stiffness`` and ``damping``): where the latch's negative stiffness
``f_peak / drop`` exceeds the pad's, the part snaps through on its own, in milliseconds.

The part's ``pad`` block (``conf/part/<name>.yaml``, sources there) gives the elastomer and
the contact; the insertion (along the tool axis) shears the pads, so
``k = n_pads G A / t`` with ``G = E / (2 (1 + nu))``. The elastomer's hysteretic loss factor
``eta`` becomes the equivalent viscous damping at the pad's own resonance with the part,
``c = eta k / omega_n = eta sqrt(k m)`` (damping ratio eta / 2). Across the tool axis and in
rotation the grasp stays rigid (the pads are compressed there, ``E A / t`` and stiffer
again, and the wedging/centring model needs the part's pose from the hand).

The snap law is applied to a part of a few grams from Python (``xfrc_applied``): its
friction and wall damping (hundreds of N s/m) would be explicit on that mass and unstable
at the 1 ms step. ``LawDamper`` puts the law's viscous part (friction as force / velocity,
the walls' dampers) into an affine MuJoCo actuator between the part and the mate, whose
velocity term ``implicitfast`` integrates implicitly, and applies the rest explicitly:
the total is the law's force, between the part and the mate only.

The law's Coulomb friction is not in that damper: it is MuJoCo's own dry friction, the
``frictionloss`` of a spatial tendon from the part's interface site to a site ``FAR_M``
deep along the insertion axis in the mate (its length falls 1:1 with the depth), set each
step to the law's friction limit (``SnapLaw.coulomb_N``: Coulomb force, its lateral-load
share and Stribeck excess). The constraint solver gives the part a force in
``[-limit, limit]``: the full limit while it slides, whatever its speed, and only what
holds it while it sticks. Why not the smoothed ``tanh(v / V_EPS)`` as a damper: at the
closed loop's ~0.1 mm/s creep, far below V_EPS = 4 mm/s, it is a ~250 N s/m viscous
damper (fc / V_EPS) on the snap-through, which real dry friction is not (a sliding
contact's force does not grow with its acceleration): measured, it set the loop's latch
drop (label onset to end of drop) at 271 ms against 172 ms with no Coulomb friction at all.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from snapfit.errors import SnapfitError

# s: the physics step of both worlds (sim/world.py and sim/bimanual.py take their
# TIMESTEP from here) and of the law's implicit wall stiffness (parts.SnapLaw._light_wall)
PHYSICS_STEP_S = 0.001
# m: the friction tendon's far site, this deep along the insertion axis inside the mate;
# a lateral offset e of the part tilts the tendon by e / FAR_M (0.5 mm: 0.5 mrad), so its
# length follows the depth to within (e / FAR_M)^2 / 2 (derived; any length >> e will do)
FAR_M = 1.0
# The solver's friction is soft: below the limit it is a damper c = D b (D = d / ((1 - d) A),
# b = 2 / (d timeconst), A the tendon's inverse inertia, ~1 / the part's mass on its pads).
# MuJoCo's defaults (0.02 s, d = 0.9) give a 12 g part c ~ 11 N s/m: at the loop's
# 0.08 mm/s creep the friction would read ~1 mN instead of its 1 N limit. The stiffest the
# step takes (timeconst = 2 dt, MuJoCo's documented lower bound) and d = 0.9999 give
# c ~ 1.2e5 N s/m there: a stuck 12 g part creeps ~4 um/s at 0.5 N, and a 1 N limit saturates
# above ~8 um/s, 10x below the slowest real push (numerical choice, derived; tested)
FRICTION_SOLREF = "0.002 1"
FRICTION_SOLIMP = "0.9999 0.9999 0.001"
PAD_KEYS = {"E_MPa", "poisson", "loss_factor", "contact_mm2", "thickness_mm", "n_pads"}


@dataclass(frozen=True)
class Pad:
    E_MPa: float  # elastomer Young's modulus
    poisson: float
    loss_factor: float  # tan(delta)
    contact_mm2: float  # contact patch of the part on one pad
    thickness_mm: float  # pad thickness
    n_pads: int

    @property
    def stiffness_N_m(self) -> float:
        """Shear stiffness of the pads along the tool axis, all pads in parallel."""
        g = self.E_MPa * 1e6 / (2.0 * (1.0 + self.poisson))
        return self.n_pads * g * self.contact_mm2 * 1e-6 / (self.thickness_mm * 1e-3)

    def damping_Ns_m(self, mass_kg: float) -> float:
        return self.loss_factor * math.sqrt(self.stiffness_N_m * mass_kg)


def pad_from_dict(part: str, d: dict[str, Any]) -> Pad:
    keys = set(d)
    if keys != PAD_KEYS:
        extra, missing = sorted(keys - PAD_KEYS), sorted(PAD_KEYS - keys)
        raise SnapfitError(
            f"part {part}: pad needs exactly {sorted(PAD_KEYS)}"
            + (f"; unknown: {extra}" if extra else "")
            + (f"; missing: {missing}" if missing else "")
        )
    v = {k: float(d[k]) for k in PAD_KEYS}
    if min(v[k] for k in PAD_KEYS - {"loss_factor", "poisson"}) <= 0:
        raise SnapfitError(f"part {part}: pad values must be > 0, got {d}")
    if not 0.0 <= v["poisson"] <= 0.5 or v["loss_factor"] < 0:
        raise SnapfitError(f"part {part}: pad needs 0 <= poisson <= 0.5, loss_factor >= 0")
    return Pad(**{**v, "n_pads": int(v["n_pads"])})


def slide_xml(name: str, pad: Pad, mass_kg: float) -> str:
    """The pad joint of a body whose z is the tool axis (rest at 0)."""
    return (
        f'<joint name="{name}" type="slide" axis="0 0 1" stiffness="{pad.stiffness_N_m:.9g}" '
        f'damping="{pad.damping_Ns_m(mass_kg):.9g}"/>'
    )


def damper_xml(name: str, site: str, refsite: str | None, gear_z: float) -> str:
    """The law's viscous part as an affine actuator on the part's site (relative to the
    mate's ``refsite``; none: the mate is the world), along the gear's z; its gain stays 0
    and ``LawDamper`` writes its velocity coefficient each step."""
    ref = "" if refsite is None else f' refsite="{refsite}"'
    return (
        f'<general name="{name}" site="{site}"{ref} gear="0 0 {gear_z:g} 0 0 0" '
        'gaintype="fixed" gainprm="0" biastype="affine" biasprm="0 0 0"/>'
    )


def friction_xml(name: str, site: str, far_site: str) -> str:
    """The law's dry friction: a spatial tendon from the part's ``site`` to the mate's
    ``far_site`` (``FAR_M`` deep along the insertion axis); ``LawDamper`` sets its
    ``frictionloss`` each step."""
    return (
        f'<tendon><spatial name="{name}" frictionloss="0" solreffriction="{FRICTION_SOLREF}" '
        f'solimpfriction="{FRICTION_SOLIMP}">'
        f'<site site="{site}"/><site site="{far_site}"/></spatial></tendon>'
    )


@dataclass
class LawDamper:
    """The snap law's viscous part, taken implicitly for a part on grasp pads, and its
    Coulomb friction, as MuJoCo's dry friction on the part-mate tendon."""

    actuator: int
    body: int  # the body carrying the part (its force goes there)
    tendon: int  # the part-mate friction tendon (``friction_xml``)

    @classmethod
    def of(cls, model: mujoco.MjModel, actuator: str, body: str, tendon: str) -> LawDamper:
        return cls(
            actuator=model.actuator(actuator).id,
            body=model.body(body).id,
            tendon=model.tendon(tendon).id,
        )

    def aim(self, model: mujoco.MjModel, data: mujoco.MjData, u: np.ndarray) -> None:
        """A fixed (world-aligned mocap) mate: put the tendon's far site ``FAR_M`` along the
        insertion direction ``u`` (the part on the mate's axis), then ``weigh``."""
        # the collection world is cached across trials (sim/collect._world) and the step
        # makes its constraint rows before ``explicit`` sets this step's friction: what
        # the last trial left must not reach this one's first step (bytes by trial order)
        model.tendon_frictionloss[self.tendon] = 0.0
        model.actuator_biasprm[self.actuator, 2] = 0.0
        far = model.wrap_objid[model.tendon_adr[self.tendon] + 1]  # the tendon's 2nd site
        model.site_pos[far] = np.asarray(u, float) * FAR_M
        mujoco.mj_forward(model, data)
        self.weigh(model, data)

    def weigh(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Call once the part is on the mate's axis (after ``mj_forward``/``mj_step1``): the
        solver scales the friction's softness by the tendon's inverse inertia *at qpos0*
        (``tendon_invweight0``), where the far site sits off the tendon's line on the mate's
        light free body (2e-6 kg m^2): 1.7e5 1/kg there against ~1e2 (the part on its pads)
        on the axis, which made the stick 2000x softer than ``FRICTION_SOLIMP`` says (a
        ~60 N s/m damper, measured). So it is set to its value in the pose it works in."""
        J = np.zeros((1, model.nv))  # the tendon's row of the sparse Jacobian, dense
        a, n = model.ten_J_rowadr[self.tendon], model.ten_J_rownnz[self.tendon]
        J[0, model.ten_J_colind[a : a + n]] = data.ten_J[a : a + n]
        MiJ = np.empty_like(J)
        mujoco.mj_solveM(model, data, MiJ, J)
        model.tendon_invweight0[self.tendon] = float((MiJ @ J.T)[0, 0])

    def dry_force(self, data: mujoco.MjData) -> float:
        """Call after ``mj_step2``: the friction force the solver gave the tendon this step,
        as an axial resistance (N, positive: against the part going in)."""
        rows = (data.efc_type == mujoco.mjtConstraint.mjCNSTR_FRICTION_TENDON) & (
            data.efc_id == self.tendon
        )
        # the tendon shortens as the part goes in: a force along its length resists that
        return float(data.efc_force[rows].sum())

    def explicit(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        force: np.ndarray,
        law_damping: float,
        axis: np.ndarray,
        coulomb_N: float = 0.0,
    ) -> np.ndarray:
        """Call after ``mj_step1``. ``force``: the law's force on the part (world), its
        Coulomb friction excluded, ``law_damping``: its viscous coefficient along ``axis``
        (the insertion direction, the actuator's positive velocity), ``coulomb_N``: its
        friction limit. Sets the tendon's dry friction and the actuator's
        ``-law_damping * v`` (which ``implicitfast`` integrates implicitly, and which acts
        on the mate too) and returns the rest of the force, for the part (and, reversed,
        the mate)."""
        model.tendon_frictionloss[self.tendon] = coulomb_N
        model.actuator_biasprm[self.actuator, 2] = -law_damping
        return force + law_damping * float(data.actuator_velocity[self.actuator]) * axis
