"""The click of a cantilever snap-fit hook: its beam springing back past the crest.

``sim.sensors.modal_sound`` rings the part's modes by the interface force's change per
1 ms; during a snap-through the held part follows the hook, so that force falls over
several ms and makes little sound. What a real latch's click is: the hook's beam, bent by
its undercut ``y`` while it rides up the ramp, clears the crest and springs back within a
quarter of its own period, and the hook strikes the mate. This module adds that event.

Per latch with a ``beam`` block in its part YAML (Bayer, "Snap-Fit Joints for Plastics",
cantilever of rectangular section; b width, h thickness, l length, E, rho):

    I = b h^3 / 12,  A = b h
    k = 3 E I / l^3                     tip stiffness; P = k y the deflection force
    E_s = 1/2 k y^2                     the elastic energy stored at the crest
    f1 = (1.8751^2 / (2 pi l^2)) sqrt(E I / (rho A))   Euler-Bernoulli cantilever, mode 1
    m_eff = k / w1^2 = 0.243 rho A l    the tip's modal mass (so that E_s = 1/2 m_eff (w1 y)^2)
    v_release = w1 y                    the tip's peak speed when released from y
    J = m_eff v_release = k y / w1 = P / w1      the spring-back impulse

Amplitude rule (same gain as ``modal_sound``): there a sudden force change dF rings a mode
with amplitude ``excite_gain * dF``. A mode of stiffness k_m and frequency w rings with
amplitude dF / k_m after a step dF and J w / k_m after an impulse J, so an impulse J
excites like a step J w; the beam's own mode struck by its spring-back impulse therefore
rings as a step of J w1 = P = k y (the deflection force suddenly let go, as it is).
Excitation amplitude = ``excite_gain * k y`` (equivalently ``excite_gain * sqrt(2 k E_s)``),
into one damped mode at f1 with amplitude decay tau = 1 / (pi f1 eta) (eta: the beam's
loss factor, from its YAML), starting at the latch's release time (the end of its
snap-through drop, ``seated_s`` of ``sim.latches.latch_events``). The click adds to the
interface sound before the microphone's ``coupling``, like the part's modes.

Assumptions (stated): the whole undercut y is let go at the release (the hook's tip radius,
``drop_mm`` of the law, gives back part of the deflection gradually before the hook clears
onto its retaining face; with a rounded crest of radius r the free spring-back is nearer
y - r, so the amplitude here is an upper bound by up to y / (y - r)); the beam's part-to-part
force spread (``f_peak_scale``) is not applied to it; the microphone's own anti-alias
filter below 8 kHz is not modelled (the connector's secondary arm rings at 7.9 kHz).

Latches without a ``beam`` block add nothing: the annular and torsional parts' latches are
not cantilevers, and the single-latch cantilever parts' YAMLs give no beam dimensions.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from scipy import signal

BETA1_L = 1.8751  # first root of cos(bl) cosh(bl) = -1: clamped-free beam, mode 1
BEAM_KEYS = ("b_mm", "h_mm", "l_mm", "y_mm", "E_GPa", "rho_kg_m3", "eta")


@dataclass(frozen=True)
class Beam:
    """A cantilever hook's beam: section b x h, length l (mm), undercut y (mm), Young's
    modulus E (GPa), density rho (kg/m^3), loss factor eta (sources: the part YAML)."""

    b_mm: float
    h_mm: float
    l_mm: float
    y_mm: float
    E_GPa: float
    rho_kg_m3: float
    eta: float

    @property
    def stiffness_N_m(self) -> float:
        """k = 3 E I / l^3 at the tip."""
        b, h, l = self.b_mm * 1e-3, self.h_mm * 1e-3, self.l_mm * 1e-3
        return 3.0 * self.E_GPa * 1e9 * (b * h**3 / 12.0) / l**3

    @property
    def force_N(self) -> float:
        """P = k y: the deflection force at the crest (Bayer's P)."""
        return self.stiffness_N_m * self.y_mm * 1e-3

    @property
    def energy_J(self) -> float:
        """E_s = 1/2 k y^2."""
        return 0.5 * self.stiffness_N_m * (self.y_mm * 1e-3) ** 2

    @property
    def freq_hz(self) -> float:
        """Euler-Bernoulli clamped-free first bending mode."""
        h, l = self.h_mm * 1e-3, self.l_mm * 1e-3
        # sqrt(E I / (rho A)) = h sqrt(E / (12 rho)) for a rectangle
        c = h * math.sqrt(self.E_GPa * 1e9 / (12.0 * self.rho_kg_m3))
        return BETA1_L**2 / (2.0 * math.pi * l**2) * c

    @property
    def omega(self) -> float:
        return 2.0 * math.pi * self.freq_hz

    @property
    def m_eff_kg(self) -> float:
        """m_eff = k / w1^2 (the tip's modal mass)."""
        return self.stiffness_N_m / self.omega**2

    @property
    def v_release_m_s(self) -> float:
        return self.omega * self.y_mm * 1e-3

    @property
    def impulse_Ns(self) -> float:
        """J = m_eff v_release = P / w1."""
        return self.m_eff_kg * self.v_release_m_s

    @property
    def decay_ms(self) -> float:
        """Amplitude decay tau = 1 / (pi f1 eta)."""
        return 1e3 / (math.pi * self.freq_hz * self.eta)


def beam_from_dict(d: dict) -> Beam:
    """A ``Beam`` from a YAML block; ValueError naming a missing/unknown key or a value <= 0."""
    keys = set(d)
    if keys != set(BEAM_KEYS):
        raise ValueError(
            f"beam needs exactly {list(BEAM_KEYS)}; missing {sorted(set(BEAM_KEYS) - keys)}, "
            f"unknown {sorted(keys - set(BEAM_KEYS))}"
        )
    vals = {k: float(d[k]) for k in BEAM_KEYS}
    if min(vals.values()) <= 0.0:
        raise ValueError(f"beam values must be > 0, got {vals}")
    return Beam(**vals)


def beam_clicks(
    n: int, fs: int, releases: Iterable[tuple[float, Beam]], excite_gain: float
) -> np.ndarray:
    """The hooks' spring-back clicks at ``fs`` (length ``n``): per (release time s, beam),
    one damped mode at the beam's f1, amplitude ``excite_gain * k y`` (module doc)."""
    exc: dict[Beam, np.ndarray] = {}
    for t0, beam in releases:
        i0 = int(round(t0 * fs))
        if 0 <= i0 < n:
            exc.setdefault(beam, np.zeros(n))[i0] += excite_gain * beam.force_N
    out = np.zeros(n)
    for beam, x in exc.items():  # insertion order (release order): deterministic
        if beam.freq_hz >= fs / 2:
            raise ValueError(f"beam mode {beam.freq_hz:.0f} Hz is above the {fs} Hz rate's Nyquist")
        w = 2.0 * math.pi * beam.freq_hz / fs
        r = math.exp(-1.0 / (beam.decay_ms * 1e-3 * fs))
        # unit-amplitude resonator: impulse response r^k sin((k + 1) w), as modal_sound's
        out += signal.lfilter([math.sin(w)], [1.0, -2.0 * r * math.cos(w), r * r], x)
    return out
