"""A latch's back face: the snap-through of a bevel that a lip rides over.

A lens pressed into a frame groove: the groove's lip rides up the front face of the lens's
V-bevel (angle a from the insertion axis), over the apex, and down the back face (angle
a'), where its elastic force pulls the lens in until the bevel seats. With P the lip's force
normal to the axis (its deflection times its stiffness) and mu the friction, a face at signed
angle phi from the axis takes the axial force (Bayer, "Snap-Fit Joints for Plastics", the
mating force W = P (mu + tan a) / (1 - mu tan a), with the back face's sign)

    F = P (tan phi + mu) / (1 - mu tan phi) = P tan(phi + rho),   rho = atan(mu),

positive resisting the insertion; the friction is taken opposing the insertion (the part
slides in through the whole snap; a rebound meets the retention wall instead). So:

* the peak: F = f_peak at phi = a gives the lip force at the apex P = f_peak / tan(a + rho);
* the crest: the lip's edge, a cylinder of radius r, rolls over the (sharp) apex; the contact
  normal turns from the front face's (phi = a) to the back face's (phi = -a') while the part
  moves s = r (sin a - sin phi), i.e. ``crest_mm`` = r (sin a + sin a') in all. P is held at
  its apex value: the lip's deflection changes over the crest by r (1 - cos a), a few % of
  the overlap for r ~ 0.2 mm;
* the pull-in: on the flat back face the lip's deflection falls linearly with depth, and so
  does P (a linear lip: P = k y); it is zero where the lip is back at rest, the seat:
  F = -P (1 - s / pull) tan(a' - rho) over the ``pull`` travel from the crest to the seat.

Past the crest the latch is passed (the snap-through proper is over the crest).
"""

from __future__ import annotations

import math
from dataclasses import dataclass


def crest_mm(front_deg: float, back_deg: float, lip_radius_mm: float) -> float:
    """Axial travel while the lip's edge rolls over the apex: r (sin a + sin a')."""
    a, b = math.radians(front_deg), math.radians(back_deg)
    return lip_radius_mm * (math.sin(a) + math.sin(b))


def face_problem(front_deg: float, back_deg: float, mu: float) -> str | None:
    """Why these angles make no snap-through (None: they do)."""
    rho = math.degrees(math.atan(mu))
    if not (0.0 < front_deg < 90.0 and 0.0 < back_deg < 90.0):
        return f"front_deg and back_deg must lie in (0, 90), got {front_deg}, {back_deg}"
    if front_deg + rho >= 90.0:
        return f"front_deg {front_deg} + friction angle {rho:.1f} >= 90: the front face self-locks"
    return None


@dataclass(frozen=True)
class BackFace:
    """One latch's bevel past its peak (module doc); SI units (m, N)."""

    sin_a: float  # sin of the front face's angle
    rho: float  # friction angle, rad
    r: float  # lip edge radius, m
    crest: float  # travel over the crest, m
    pull: float  # travel from the crest's end to the seat, m
    lip_N: float  # P: the lip's force normal to the axis at the apex
    pull_N: float  # the pull-in's magnitude where the crest ends: P tan(a' - rho)

    @classmethod
    def of(
        cls,
        front_deg: float,
        back_deg: float,
        lip_radius_mm: float,
        pull_mm: float,
        f_peak: float,
        mu: float,
    ) -> BackFace:
        a, b, rho = math.radians(front_deg), math.radians(back_deg), math.atan(mu)
        lip = f_peak / math.tan(a + rho)
        return cls(
            sin_a=math.sin(a),
            rho=rho,
            r=lip_radius_mm * 1e-3,
            crest=crest_mm(front_deg, back_deg, lip_radius_mm) * 1e-3,
            pull=pull_mm * 1e-3,
            lip_N=lip,
            pull_N=lip * math.tan(b - rho),
        )

    def over_crest(self, s: float) -> float:
        """Axial force ``s`` (m) past the peak, 0 <= s < crest: P tan(phi + rho)."""
        phi = math.asin(max(-1.0, self.sin_a - s / self.r))
        return self.lip_N * math.tan(phi + self.rho)

    def past_crest(self, s: float, k_wall: float) -> float:
        """Axial force ``s`` (m) past the crest's end: the pull-in to the seat, zero beyond;
        behind the crest (a rebound, s < 0) the pull-in's start plus the retention wall."""
        if s < 0.0:
            return -self.pull_N + k_wall * s
        if s < self.pull:
            return -self.pull_N * (1.0 - s / self.pull)
        return 0.0
