"""What defines one data-collection trial: its spec, its post-insertion timeline and its
confounder events (drawn by the synthesiser from its seed; run by ``sim.collect``)."""

from __future__ import annotations

from dataclasses import dataclass, field

VARIANTS = (
    "nominal",
    "aggressive_approach",
    "command_change",
    "stick_slip",
    "short_stroke",
    "already_seated",
)


@dataclass(frozen=True)
class Timeline:
    """What happens after the insertion stops (the defaults: the old, short trial).

    ``dwell_s``: pressed and still after the stop; ``release``: the gripper opens (role
    insert) or the pusher lets go (role hold) over ``release_s``, then after
    ``retract_pause_s`` the arm (or pusher) backs off ``retract_mm`` at
    ``retract_speed_mm_s``; ``post_s`` of rest end the trial.
    """

    dwell_s: float = 0.0
    release: bool = False
    release_s: float = 0.04
    retract_pause_s: float = 0.2
    retract_mm: float = 30.0
    retract_speed_mm_s: float = 50.0


@dataclass(frozen=True)
class Events:
    """Confounders at absolute trial times [s] (drawn by the synthesiser's scenario).

    ``bumps``: (t, duration_s, fx, fy, fz[, on_tool]) half-sine force [N] on the hand, or
    with ``on_tool`` = 1 on the fingers/part below the load cell;
    ``gain_switches``: (t, factor) the translational stiffness is multiplied by factor;
    ``regrips``: (t, factor) the grasp force steps to factor x nominal (gripper actuation);
    ``clicks``: (t, amplitude, frequency_hz) airborne/structure-borne clicks (microphone);
    ``noise_bursts``: (t0, duration_s, gain) a nearby arm's motors running (microphone).
    """

    bumps: tuple[tuple[float, ...], ...] = ()
    gain_switches: tuple[tuple[float, float], ...] = ()
    regrips: tuple[tuple[float, float], ...] = ()
    clicks: tuple[tuple[float, float, float], ...] = ()
    noise_bursts: tuple[tuple[float, float, float], ...] = ()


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
    static_ratio: float | None = None  # static/kinetic friction of this part (None: catalog)
    approach_s: float = 0.8  # free-space time before first contact at the commanded speed
    pre_s: float = 0.3
    post_s: float = 0.6
    stop_delay_s: float = 0.1  # the collection script's reaction time after seating (assumed)
    stiffness: tuple[float, ...] | None = None  # None: the robot's collect_stiffness
    variant_params: dict[str, float] = field(default_factory=dict)
    timeline: Timeline = field(default_factory=Timeline)
    events: Events = field(default_factory=Events)
    # posture: offset of the start point from the robot's tcp_ready [m] and tilt of the
    # insertion axis from vertical (rotation vector, rad)
    tcp_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    tilt_rad: tuple[float, float] = (0.0, 0.0)
    # the mate's axis against the part's (rotation about the tool's x, y; rad): how a
    # multi-latch part meets its mate (sim/latches.py); the 1-D law has no use for it
    approach_tilt_rad: tuple[float, float] = (0.0, 0.0)
    drive_nuisance: bool = False  # motor/gear ripple and controller chatter in the torques
    contact_tap: bool = False  # the impact at first touch (see ``SnapLaw``)
    nuisance: dict[str, float] = field(default_factory=dict)  # per-trial sensor couplings
    seed: int = 0
