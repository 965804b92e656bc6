"""A part (``PartSpec``) and the snap-fit force law (the catalog's YAML is read by
``sim/part_catalog.py``).

MuJoCo has no snap element. The interaction between a part and its mate is a force law of
the insertion depth ``x`` (m, 0 at first contact, positive into the mate), its rate ``v``
and the lateral offset, applied by the world as equal and opposite forces
(``xfrc_applied``). ``SnapLaw.step`` returns the axial resistance (positive pushes the part
back out) and the lateral force on the part; it keeps the state a real latch has:

* each latch: elastic rise ``f_peak * (u/engage)^shape`` to the peak, then the snap-through
  (negative stiffness: linear drop to zero over ``drop``); once past, the latch holds the
  part in (stiff retention if it rebounds behind the catch). The exact snap onset is the
  time the depth crosses the peak.
  A latch with a back face (``front_deg``, ``back_deg``, ``lip_radius_mm``: a bevel that a
  lip rides over, e.g. a lens's V-bevel under the frame's groove lip) follows the bevel's
  geometry past the peak instead (``BackFace``): the lip's edge (radius r) rolls over the
  apex, then slides down the back face, where its elastic force pulls the part in until the
  bevel seats.
* friction: Coulomb (with optional static/kinetic ratio: stick-slip) + viscous.
* end of travel: ``barrier`` (stiff seat), ``none`` (soft far rim: overshoot) or
  ``spring_return`` (a preloaded return spring, then the plunger bottoms).
* jam. Off by more than ``capture_mm`` at first contact: the part lands on the rim (a
  stiff wall at x=0). Inside the capture range, two models:

  - parts with a ``geometry`` block (diameter, bore, chamfer angle, friction): clearance
    ``(bore - diameter) / 2`` and capture ``clearance + lead_in tan(beta)`` follow from it
    (the lead-in ends where the first latch starts). The chamfer and the bore wall are
    contacts: the part's edge penetrating the allowed radius (``clearance + chamfer width
    (1 - x / lead_in)``, then ``clearance``) gets a normal force ``N = k p cos(beta)``, whose
    centring and axial parts are ``N (cos b - mu sin b)`` and ``N (sin b + mu cos b)``: the
    centring force is ``F_axial (1 - mu tan b) / (tan b + mu)``. How far it centres the part
    is set by whatever holds the two parts laterally: stiff holders need a large axial
    force (``centring_load`` records it, the closed loop's force guard reads it as a jam).
    Tilt: at each step in the bore Whitney's two-point test (``whitney_wedged``): the tilted
    part spans the bore (two-point contact) at an engaged length shorter than ``mu d``,
    so the contact forces close inside the friction cones: wedged, a wall at that depth.
  - parts without it: the chamfer pushes the part to the centre with
    ``chamfer_stiffness_N_m``; where the lead-in ends an offset still above
    ``clearance_mm`` wedges it (parts without ``clearance_mm`` never wedge).
* fracture: the interface force exceeds ``break_N``: all unpassed latches break
  (their force vanishes for good); the time and force are recorded.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

from snapfit.sim.backface import BackFace
from snapfit.sim.beamclick import Beam
from snapfit.sim.pad import PHYSICS_STEP_S, Pad

END_TYPES = ("barrier", "none", "spring_return")
# m/s: smoothing of sign(v) in Coulomb friction applied from Python (stable at dt = 1 ms);
# a part on grasp pads gets MuJoCo's dry friction instead (``dry_friction``, sim/pad.py)
V_EPS = 0.004


@dataclass(frozen=True)
class Latch:
    start_mm: float
    engage_mm: float
    f_peak_N: float
    drop_mm: float
    shape: float = 1.0
    # (x, y) mm from the part's axis in its frame, for latches around a perimeter (their
    # depths differ with the part's tilt: sim/latches.py); None: on the axis (the 1-D law)
    at_mm: tuple[float, float] | None = None
    name: str = ""
    # the hook's cantilever (its spring-back click, sim/beamclick.py); None: not a beam
    beam: Beam | None = None
    # a back face past the peak (sim/backface.py): the front and back faces' angles from the
    # insertion axis and the lip's edge radius; the catalog derives ``drop_mm`` (the crest's
    # travel) and ``pull_mm`` (crest's end to the part's seat). None: the linear drop
    front_deg: float | None = None
    back_deg: float | None = None
    lip_radius_mm: float | None = None
    pull_mm: float | None = None


@dataclass(frozen=True)
class PartSpec:
    """One catalog entry; every constant's source is commented in its YAML."""

    name: str
    taxonomy: dict[str, str]
    mass_kg: float
    mate_mass_kg: float
    latches: tuple[Latch, ...]
    friction: dict[str, float]
    end: dict[str, Any]
    seat_mm: float
    capture_mm: float
    chamfer_stiffness_N_m: float
    break_N: float
    modes: tuple[tuple[float, float, float], ...]
    clearance_mm: float | None = None  # radial play past the lead-in (None: no wedging)
    # diameter_mm, bore_mm, chamfer_deg (from the insertion axis), mu, thickness_mm: the
    # contact model of the lead-in and the bore (module doc); None: the spring model
    geometry: dict[str, float] | None = None
    pad: Pad | None = None  # the grasp pads the gripper holds it on (None: rigid in the hand)

    @property
    def travel_mm(self) -> float:
        """Depth of the last latch's snap-through end (engagement travel)."""
        return max(la.start_mm + la.engage_mm + la.drop_mm for la in self.latches)

    @property
    def positioned(self) -> bool:
        """Latches placed around the part (``at_mm``): a multi-latch part (sim/latches.py)."""
        return any(la.at_mm is not None for la in self.latches)

    def scaled(
        self,
        f_peak: float = 1.0,
        friction: float = 1.0,
        friction_over: dict[str, float] | None = None,
        **over: Any,
    ) -> PartSpec:
        """A part-to-part variant: peak forces and friction scaled, fields overridden."""
        latches = tuple(replace(la, f_peak_N=la.f_peak_N * f_peak) for la in self.latches)
        fr = dict(self.friction)
        fr["coulomb_N"] *= friction
        fr["viscous_Ns_m"] *= friction
        fr.update(friction_over or {})
        kw = {**self.__dict__, "latches": latches, "friction": fr, **over}
        return PartSpec(**kw)


F_PEAK_SD = 0.08  # part-to-part spread of the latch force (moulding tolerance, assumed)


def draw_f_peak_scale(rng: Any) -> float:
    """One part's latch-force scale: N(1, F_PEAK_SD), clipped to +-25 %."""
    return float(min(max(rng.normal(1.0, F_PEAK_SD), 0.75), 1.25))


# part-to-part spread of the break force: moulded thermoplastics break with a Weibull
# modulus of order 10 (assumed), a coefficient of variation ~1.2 / m = 0.12
BREAK_SD = 0.12


def draw_break_scale(rng: Any) -> float:
    """One part's break-force scale: N(1, BREAK_SD), clipped to +-36 % (3 sd)."""
    return float(min(max(rng.normal(1.0, BREAK_SD), 1 - 3 * BREAK_SD), 1 + 3 * BREAK_SD))


def whitney_wedged(g: dict[str, float], engaged_mm: float, tilt_rad: float) -> bool:
    """Whitney's two-point wedging test (Whitney 1982, J. Dyn. Sys. Meas. Control 104:65):
    a part of diameter d tilted by theta in a bore D touches it at two points once its
    engaged length l satisfies d cos(theta) + l sin(theta) >= D; it wedges (the two
    contact forces point at each other inside their friction cones) if that happens at
    l < mu d. ``engaged_mm`` is capped at the part's thickness."""
    d, big = g["diameter_mm"], g["bore_mm"]
    ln = min(engaged_mm, g["thickness_mm"])
    th = abs(tilt_rad)
    if ln <= 0.0 or th <= 0.0:
        return False
    two_point = d * math.cos(th) + ln * math.sin(th) >= big
    return two_point and ln < g["mu"] * d


@dataclass
class SnapLaw:
    """Stateful force law of one insertion (SI units inside: m, m/s, N).

    Call ``step(x, v, lat_x, lat_y, t)`` once per physics step. After the trial read
    ``onsets`` (latch snap-through onsets, s: the label), ``passed_times`` (each drop's end:
    the arm's visible response follows it), ``fracture_time``/``fracture_force``,
    ``jammed``, ``f_max`` (peak interface force).
    """

    part: PartSpec
    stick_slip: bool = False
    pre_seated: bool = False  # the part is already in: every latch passed, depth from the seat
    tap: bool = False  # the impact at first touch (a half-sine pulse, see ``_tap``)
    contact_time: float | None = None
    # part-to-mate lateral offset at first contact (mm): commanded misalignment + posture
    contact_lateral_mm: float | None = None
    last_tap: float = 0.0
    onsets: list[float] = field(default_factory=list)
    passed_times: list[float] = field(default_factory=list)  # end of each snap-through drop
    fracture_time: float | None = None
    fracture_force: float = 0.0
    jammed: bool = False
    jam_reason: str | None = None  # "rim" (outside the capture range) or "wedged"
    contact: bool = False
    f_max: float = 0.0
    last_force: float = 0.0
    centring_load: float = 0.0  # N: the chamfer / bore-wall normal force now (geometry parts)
    f_lead_in_max: float = 0.0  # N: peak interface force while on the lead-in (the chamfer)
    # N s/m: the last step's axial force that is viscous (friction as force / v, walls' c),
    # for a part on grasp pads (``sim.pad``, which integrates it implicitly)
    last_damping: float = 0.0
    # a part on grasp pads (sim/pad.py): the Coulomb friction is the world's (MuJoCo's dry
    # friction on the part-mate tendon), not in ``step``'s force. ``coulomb_N``: this step's
    # friction limit, for the world; ``dry_N``: the friction force the world's last step
    # applied (axial, N), which the force bookkeeping (``f_max``, fracture) adds, one step late
    dry_friction: bool = False
    coulomb_N: float = 0.0
    dry_N: float = 0.0

    def __post_init__(self) -> None:
        p = self.part
        mm = 1e-3
        self._lat = [
            (la.start_mm * mm, la.engage_mm * mm, la.f_peak_N, la.drop_mm * mm, la.shape)
            for la in p.latches
        ]
        self._faces = [self._back_face(la) for la in p.latches]
        self._passed = [self.pre_seated] * len(self._lat)
        self._onset_seen = [self.pre_seated] * len(self._lat)
        self._x0 = p.seat_mm * mm if self.pre_seated else 0.0
        self._tap_v = 0.0
        # first touch: the part (and the finger pads, assumed 0.02 kg) hits the mate's
        # plastic (k = the wall stiffness below): a half-sine of peak v sqrt(k m) (1 + e)/2
        # over pi sqrt(m / k), restitution e = 0.3 (derived: Hertz-free linear impact)
        self._tap_m = p.mass_kg + 0.02
        self._broken = False
        e = p.end
        self._end_type = e["type"]
        self._end_at = e["at_mm"] * mm
        self._end_k = e["stiffness_N_m"]
        self._end_c = e["damping_Ns_m"]
        self._ret_pre = e.get("preload_N", 0.0)
        self._ret_k = e.get("spring_N_m", 0.0)
        self._bottom = e.get("bottom_mm", 0.0) * mm
        f = p.friction
        self._fc = f["coulomb_N"]
        self._fv = f["viscous_Ns_m"]
        self._fs = f.get("static_ratio", 1.0)
        self._capture = p.capture_mm * mm
        self._clearance = None if p.clearance_mm is None else p.clearance_mm * mm
        self._lead_in = self._lat[0][0]  # the lead-in ends where the first latch starts
        self._in_bore = False
        self._jam_at = 0.0  # depth of the wall a jammed part stands on
        self._kch = p.chamfer_stiffness_N_m
        self._geo = p.geometry
        if self._geo is not None:
            b = math.radians(self._geo["chamfer_deg"])
            self._cb, self._sb, self._mu = math.cos(b), math.sin(b), self._geo["mu"]
            self._w_ch = self._lead_in * math.tan(b)  # chamfer's radial width (m)
        self._break = p.break_N
        self._k_wall = 1.0e5  # rim/retention stiffness (assumed, plastic on plastic)
        self._c_wall = 400.0  # damping ratio ~0.4 on ~2.5 kg (lossy plastic contact)

    def _back_face(self, la: Latch) -> BackFace | None:
        if la.back_deg is None:
            return None
        assert self.part.geometry is not None and la.pull_mm is not None  # the catalog's checks
        return BackFace.of(
            la.front_deg,
            la.back_deg,
            la.lip_radius_mm,
            la.pull_mm,
            la.f_peak_N,
            self.part.geometry["mu"],
        )

    @property
    def latched(self) -> bool:
        return all(self._passed) and not self._broken

    @property
    def broken(self) -> bool:
        return self._broken

    @property
    def n_passed(self) -> int:
        return sum(self._passed)

    def _coulomb(self, v: float, extra_normal: float) -> float:
        """The Coulomb friction's magnitude at speed ``v``."""
        fc = self._fc + 0.3 * extra_normal  # lateral load adds sliding friction (mu ~0.3)
        if self._fs != 1.0:
            # Stribeck: static friction above kinetic at low speed -> stick-slip
            fc *= 1.0 + (self._fs - 1.0) * math.exp(-((v / 0.01) ** 2))
        return fc

    def _friction(self, v: float, extra_normal: float) -> float:
        """The friction force ``step`` applies: viscous, plus the smoothed Coulomb part
        unless the world applies that as dry friction (``dry_friction``)."""
        if self.dry_friction:
            return self._fv * v
        return self._coulomb(v, extra_normal) * math.tanh(v / V_EPS) + self._fv * v

    def _friction_secant(self, v: float, extra_normal: float) -> float:
        """_friction(v) / v (its limit at v = 0): friction as a viscosity, which a part on
        grasp pads can take implicitly (``sim.pad``) and so never overshoot through v = 0."""
        if self.dry_friction:
            return self._fv
        if abs(v) > 1e-9:
            return self._friction(v, extra_normal) / v
        return (self._fc + 0.3 * extra_normal) * self._fs / V_EPS + self._fv

    def step(
        self, x: float, v: float, lat_x: float, lat_y: float, t: float, tilt: float = 0.0
    ) -> tuple[float, float, float]:
        """``tilt``: the part's axis relative to the mate's (rad), for the wedging test."""
        if x <= 0.0 and not self.contact:
            self.last_force = 0.0
            return 0.0, 0.0, 0.0
        if not self.contact:
            self.contact = True
            self.contact_time = t
            self._tap_v = max(v, 0.0)
            self.contact_lateral_mm = math.hypot(lat_x, lat_y) * 1e3
            if math.hypot(lat_x, lat_y) > self._capture:
                self.jammed, self.jam_reason = True, "rim"
        tap = self._tap(t) if self.tap else 0.0
        self.last_tap = tap
        self.last_damping = 0.0
        self.coulomb_N = 0.0
        if self.pre_seated:
            x = x + self._x0 if x > 0.0 else x
        if (
            self._geo is not None
            and not self.jammed
            and x >= self._lead_in
            and whitney_wedged(self._geo, (x - self._lead_in) * 1e3, tilt)
        ):
            self.jammed, self.jam_reason, self._jam_at = True, "wedged", x
        if not self.jammed and not self._in_bore and x >= self._lead_in:
            self._in_bore = True
            if (
                self._geo is None
                and self._clearance is not None
                and math.hypot(lat_x, lat_y) > self._clearance
            ):
                # the chamfer could not centre it (the holder is too stiff sideways): wedged
                self.jammed, self.jam_reason, self._jam_at = True, "wedged", x
        if self.jammed:
            # a stiff wall where it stuck (rim or bore), friction against sliding sideways
            u = x - self._jam_at
            if self.dry_friction:  # a part of a few grams on grasp pads: see _light_wall
                f, self.last_damping = self._light_wall(u, v)
            else:
                f = max(self._k_wall * u + self._c_wall * v, 0.0) if u > 0.0 else 0.0
                self.last_damping = self._c_wall if f > 0.0 else 0.0
            self._track(f + tap, t)
            return f + tap, 0.0, 0.0
        if x <= 0.0:
            self.last_force = tap
            return tap, 0.0, 0.0
        # the contact load builds over the lead-in (the chamfer's slope takes the part from a
        # touch to full centring), not as a step at the first touch
        engaged = min(1.0, x / self._lead_in) if self._lead_in > 0.0 else 1.0
        if self._geo is not None:
            f, fx, fy = self._contact(x, v, lat_x, lat_y)
            lat_load = 0.0
            f += engaged * self._friction(v, 0.0)
            self.last_damping = self._contact_damping + engaged * self._friction_secant(v, 0.0)
        else:
            fx = -self._kch * engaged * lat_x
            fy = -self._kch * engaged * lat_y
            lat_load = math.hypot(fx, fy)
            f = engaged * self._friction(v, lat_load)
            self.last_damping = engaged * self._friction_secant(v, lat_load)
        if self.dry_friction:
            self.coulomb_N = engaged * self._coulomb(v, lat_load)
        f += self._latches_and_end(x, v, t)
        f_total = f + tap + (self.dry_N if self.dry_friction else 0.0)
        self._track(f_total, t)
        if x < self._lead_in:
            self.f_lead_in_max = max(self.f_lead_in_max, f_total)
        return f + tap, fx, fy

    def _light_wall(self, u: float, v: float) -> tuple[float, float]:
        """The jam wall under a part on grasp pads, (force, its implicit damping).

        The world takes the law's damping implicitly there (sim/pad.py), not its stiffness,
        and the wall's 1e5 N/m on a 12 g lens is omega dt = 2.9 at the 1 ms step, past the
        explicit limit of 2. With the one-sided clamp max(k u + c v, 0) the 400 N s/m damper
        also switched on and off every step (on while the part moves in, off as soon as it
        moves out), a period-2 oscillation that grew until the arm's torques saturated:
        8 rim-jammed lens trials of `synth preset=paper` reached joint speeds of 88-122 rad/s
        and 49 kN (docs/measurements/lens_blowup/trial.py). So, while the part is in the
        wall: the spring at the step's end position, k (u + dt v_next) (backward Euler,
        i.e. k dt more implicit damping), and no clamp, so the damper stays on; the price
        is a brief pull of at most c |v| as the part separates (1.4 N at 7 mm/s, measured).
        """
        if u <= 0.0:
            return 0.0, 0.0
        c = self._c_wall + self._k_wall * PHYSICS_STEP_S
        return self._k_wall * u + c * v, c

    def _latches_and_end(self, x: float, v: float, t: float) -> float:
        """Axial force of the latches and the end of travel at depth ``x`` (one point on
        the axis; ``sim/latches.py`` evaluates the latches per latch point)."""
        f = 0.0
        for i, (s, e, peak, r, shape) in enumerate(self._lat):
            f += self._latch_force(i, x - s, e, peak, r, shape, t)
        return f + self._end_force(x, v)

    def _latch_force(
        self, i: int, u: float, e: float, peak: float, r: float, shape: float, t: float
    ) -> float:
        """Latch ``i`` at ``u`` past its start: its force, its onset and snap-through."""
        if u <= 0.0:
            return 0.0
        face = self._faces[i]
        if self._passed[i]:
            if face is not None:  # the back face's pull-in to the seat (rebound: a wall)
                return face.past_crest(u - e - r, self._k_wall)
            # rebound behind the catch: the latch holds it
            return -self._k_wall * (e + r - u) if u < e + r else 0.0
        if self._broken:
            return 0.0
        if u < e:
            return peak * (u / e) ** shape
        if not self._onset_seen[i]:  # (also when peak and drop are crossed within one step)
            self._onset_seen[i] = self._onset(i, t)
        if u < e + r:  # the drop (with a back face: the crest, r = its travel)
            return face.over_crest(u - e) if face is not None else peak * (1.0 - (u - e) / r)
        self._passed[i] = True
        self.passed_times.append(t)
        return face.past_crest(u - e - r, self._k_wall) if face is not None else 0.0

    def _onset(self, i: int, t: float) -> bool:
        self.onsets.append(t)
        return True

    def _end_force(self, x: float, v: float, share: float = 1.0) -> float:
        """End of travel at depth ``x``; ``share``: the fraction of the seat at this point."""
        k, c = self._end_k, self._end_c
        spring = self._end_type == "spring_return"
        f = self._ret_pre + self._ret_k * (x - self._end_at) if spring and x > self._end_at else 0.0
        seat = self._bottom if spring else self._end_at  # where the stiff end begins
        f_end = k * (x - seat) + c * v if x > seat else 0.0
        if f_end > 0.0:
            f += f_end
            self.last_damping += share * c  # its viscous part (sim/pad.py applies it implicitly)
        return f * share

    def halted(self) -> None:
        """The robot's force guard stopped the push: a part held back by a loaded chamfer
        or bore wall before its first latch is jammed there (``jam_reason`` "chamfer")."""
        if not self.jammed and self.n_passed == 0 and self.centring_load > 0.0:
            self.jammed, self.jam_reason = True, "chamfer"

    def _contact(self, x: float, v: float, lat_x: float, lat_y: float) -> tuple[float, ...]:
        """Chamfer / bore-wall contact of the part's edge: (axial, fx, fy) on the part."""
        rho = math.hypot(lat_x, lat_y)
        on_chamfer = x < self._lead_in
        allowed = self._clearance + (self._w_ch * (1.0 - x / self._lead_in) if on_chamfer else 0.0)
        pen = rho - allowed
        self._contact_damping = 0.0
        if pen <= 0.0 or rho == 0.0:
            self.centring_load = 0.0
            return 0.0, 0.0, 0.0
        cb, sb = (self._cb, self._sb) if on_chamfer else (1.0, 0.0)
        n = self._k_wall * pen * cb  # normal force: penetration along the surface normal
        slide = math.tanh(v / V_EPS)  # friction opposes the part sliding in (or out)
        centring = n * (cb - self._mu * sb * slide)
        axial = n * (sb + self._mu * cb * slide)
        # its friction part as a viscosity (n mu cb tanh(v/eps) / v), like _friction_secant
        self._contact_damping = n * self._mu * cb * (slide / v if abs(v) > 1e-9 else 1 / V_EPS)
        self.centring_load = n
        return axial, -centring * lat_x / rho, -centring * lat_y / rho

    def _tap(self, t: float) -> float:
        if self.contact_time is None or self._tap_v <= 0.0:
            return 0.0
        m, k = self._tap_m, self._k_wall
        dur = math.pi * math.sqrt(m / k)
        dt = t - self.contact_time
        if dt >= dur:
            return 0.0
        return self._tap_v * math.sqrt(k * m) * 0.65 * math.sin(math.pi * dt / dur)

    def _track(self, f: float, t: float) -> None:
        self.last_force = f
        if f > self.f_max:
            self.f_max = f
        if f > self._break and not self._broken:
            self._broken = True
            self.fracture_time = t
            self.fracture_force = f
            # a broken feature no longer counts as a snap: drop pending onsets of unpassed latches
            keep = [i for i, p in enumerate(self._passed) if p]
            self.onsets = [self.onsets[k] for k in range(len(self.onsets)) if k < len(keep)]
