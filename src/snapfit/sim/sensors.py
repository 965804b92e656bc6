"""Sensor models: 1 kHz physics truth -> what each real sensor would log on the 100 Hz grid.

MuJoCo's ``noise`` attribute adds nothing, so every effect lives here: noise, bias,
quantisation, saturation, bandwidth and latency, each sensor in its own small class with
its parameters documented (values: ``conf/sensor/default.yaml`` and the robot YAML).
All outputs pass through the same anti-alias decimator (``AntiAlias``: the default
``decimate`` or the one given as ``aa=``), so the channels stay time-synchronised:
output sample ``n`` is the filtered signal at t = n / 100 s. Shared by synthesis and the
closed loop (which may call ``process`` on a growing log).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy import signal

PHYS_HZ = 1000.0
OUT_HZ = 100.0
RATIO = int(PHYS_HZ / OUT_HZ)
G = 9.81


@dataclass(frozen=True)
class AntiAlias:
    """Decimation 1 kHz -> 100 Hz: causal Butterworth low-pass (like a DAQ's digital
    decimation filter), then every 10th sample. ``order``/``cutoff_hz``: filter design."""

    order: int = 4
    cutoff_hz: float = 35.0

    def sos(self) -> np.ndarray:
        return _butter(self.order, self.cutoff_hz, PHYS_HZ, "lowpass")

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """``x``: (n_1khz,) or (n_1khz, k) -> (n_1khz // 10, ...) float64."""
        sos = self.sos()
        zi = signal.sosfilt_zi(sos)
        x = np.asarray(x, float)
        if x.ndim == 1:
            y, _ = signal.sosfilt(sos, x, zi=zi * x[0])
        else:
            y, _ = signal.sosfilt(sos, x, axis=0, zi=zi[:, :, None] * x[0][None, None, :])
        return y[::RATIO]


decimate = AntiAlias()


def _lowpass1(x: np.ndarray, cutoff_hz: float) -> np.ndarray:
    """First-order (RC) low-pass at 1 kHz, started at the first value (no start-up step)."""
    a = np.exp(-2 * np.pi * cutoff_hz / PHYS_HZ)
    x = np.asarray(x, float)
    zi = np.atleast_1d(a * x[0]) if x.ndim == 1 else (a * x[0])[None, :]
    y, _ = signal.lfilter([1 - a], [1, -a], x, axis=0, zi=zi)
    return y


def _delay(x: np.ndarray, steps: int) -> np.ndarray:
    if steps <= 0:
        return x
    return np.concatenate([np.repeat(x[:1], steps, axis=0), x[:-steps]], axis=0)


@dataclass(frozen=True)
class JointEncoder:
    """Joint position and the robot's velocity estimate.

    resolution_rad: encoder quantisation step; noise_rad: position noise (sd);
    vel_cutoff_hz: the controller's velocity filter (first order); vel_noise_rad_s: sd of
    the velocity estimate's noise; latency_ms: transport delay to the logger.

    Optional effects of the reported reading (defaults keep the plain model above):
    quantise_reading: apply ``resolution_rad`` to the logged 100 Hz reading (a robot that
    reports integer encoder counts, which the logger passes on unfiltered) instead of
    before the anti-alias filter; vel_deadband_rad_s: |velocity| below it reads exactly 0
    (a drive whose velocity estimate rests at 0, like the Heal's); vel_resolution_rad_s:
    step of the reported velocity (counts/s times the count size).
    """

    resolution_rad: float
    noise_rad: float
    vel_cutoff_hz: float
    vel_noise_rad_s: float
    latency_ms: float = 1.0
    quantise_reading: bool = False
    vel_deadband_rad_s: float = 0.0
    vel_resolution_rad_s: float = 0.0

    def process(self, q: np.ndarray, qd: np.ndarray, rng: np.random.Generator, aa=None):
        lat = int(round(self.latency_ms))
        qm = q + rng.normal(0.0, self.noise_rad, q.shape)
        if not self.quantise_reading:
            qm = np.round(qm / self.resolution_rad) * self.resolution_rad
        vm = _lowpass1(qd, self.vel_cutoff_hz) + rng.normal(0.0, self.vel_noise_rad_s, qd.shape)
        aa = aa or decimate
        qo, vo = aa(_delay(qm, lat)), aa(_delay(vm, lat))
        if self.quantise_reading:
            qo = np.round(qo / self.resolution_rad) * self.resolution_rad
        if self.vel_deadband_rad_s > 0:
            vo = np.where(np.abs(vo) < self.vel_deadband_rad_s, 0.0, vo)
        if self.vel_resolution_rad_s > 0:
            vo = np.round(vo / self.vel_resolution_rad_s) * self.vel_resolution_rad_s
        return qo, vo


@dataclass(frozen=True)
class JointTorqueSensor:
    """Link-side joint torque: commanded motor torque minus the rotor's inertial reaction
    and the joint's viscous loss (the sensor sits after the gearbox).

    noise_Nm: sd; bias_Nm: per-trial offset sd; cutoff_hz: sensor/amplifier bandwidth.
    noise_Nm and bias_Nm may also be per-joint sequences. resolution_Nm (optional, scalar
    or per joint; 0 = none): step of the reported reading, applied to the logged 100 Hz
    value (the robot reports quantised torques, the logger passes them on unfiltered).
    """

    noise_Nm: float | tuple[float, ...]
    bias_Nm: float | tuple[float, ...]
    cutoff_hz: float
    resolution_Nm: float | tuple[float, ...] = 0.0

    def process(self, tau_motor, qd, armature, damping, rng: np.random.Generator, aa=None):
        qdd = np.gradient(qd, 1.0 / PHYS_HZ, axis=0)
        tau = tau_motor - armature[None, :] * qdd - damping[None, :] * qd
        tau = _lowpass1(tau, self.cutoff_hz)
        noise = np.asarray(self.noise_Nm, float)
        bias = rng.normal(0.0, np.asarray(self.bias_Nm, float), tau.shape[1])
        tau = tau + bias[None, :] + rng.normal(0.0, noise, tau.shape)
        out = (aa or decimate)(tau)
        res = np.asarray(self.resolution_Nm, float)
        if np.any(res > 0):
            step = np.where(res > 0, res, 1.0)
            out = np.where(res > 0, np.round(out / step) * step, out)
        return out


@dataclass(frozen=True)
class LoadCell:
    """Futek LLB300-like uniaxial cell behind an amplifier. Input: force of the hand on the
    tool in the cell frame with the tool's weight removed (N). ``axis`` picks the component
    (2 = axial/insertion, 0 = shear mounting). noise_N: sd; cutoff_hz: amplifier bandwidth;
    resolution_N: ADC step; range_N: overload clip."""

    noise_N: float
    cutoff_hz: float
    resolution_N: float
    range_N: float
    offset_sd_N: float = 0.0  # per-trial zero offset left after taring (sd)
    drift_sd_N_s: float = 0.0  # per-trial thermal zero drift rate (sd)

    def process(self, f: np.ndarray, rng: np.random.Generator, aa=None) -> np.ndarray:
        y = _lowpass1(f, self.cutoff_hz) + rng.normal(0.0, self.noise_N, f.shape)
        if self.offset_sd_N > 0.0 or self.drift_sd_N_s > 0.0:
            t = np.arange(len(f)) / PHYS_HZ
            y = y + rng.normal(0.0, self.offset_sd_N) + rng.normal(0.0, self.drift_sd_N_s) * t
        y = np.clip(
            np.round(y / self.resolution_N) * self.resolution_N, -self.range_N, self.range_N
        )
        return (aa or decimate)(y)


@dataclass(frozen=True)
class Accelerometer:
    """ADXL355-like 3-axis MEMS accelerometer (reads specific force: +g up at rest).

    noise_density_ug: noise density [ug/sqrt(Hz)] (datasheet 25); bandwidth_hz: its
    internal low-pass at the chosen output data rate; range_g: +-8 g saturation (clips the
    raw reading, before the logger's decimation); bias_mg: per-trial 0-g offset sd;
    lsb_ug: quantisation step (20 bit over +-8 g ~ 15.6 ug).
    """

    noise_density_ug: float
    bandwidth_hz: float
    range_g: float
    bias_mg: float
    lsb_ug: float

    def raw(self, acc: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Sensor output at 1 kHz (m/s^2): filtered, noisy, biased, saturated, quantised."""
        sd = self.noise_density_ug * 1e-6 * G * np.sqrt(PHYS_HZ / 2)
        y = _lowpass1(acc, self.bandwidth_hz)
        y = (
            y
            + rng.normal(0.0, self.bias_mg * 1e-3 * G, acc.shape[-1])
            + rng.normal(0, sd, acc.shape)
        )
        lim = self.range_g * G
        lsb = self.lsb_ug * 1e-6 * G
        # the converter's full scale is the range: quantise, then clip to it
        return np.clip(np.round(y / lsb) * lsb, -lim, lim)

    def process(self, acc: np.ndarray, rng: np.random.Generator, aa=None) -> np.ndarray:
        return (aa or decimate)(self.raw(acc, rng))


@dataclass(frozen=True)
class ContactMicrophone:
    """Piezo contact microphone, modal synthesis.

    The part/mate interface rings like a set of damped modes (the part's ``modes``:
    frequency Hz, decay ms, relative amplitude) excited by changes of the interface force
    (snap-through, impacts) and by sliding friction (broadband, ~ |v| F). ``coupling``:
    structural transfer from the interface to this mount; ``motor_gain``: how much of the
    arm's motor/gear noise (~ joint speed) reaches it; ``room_rms``: background. Output:
    the 100 Hz log-RMS envelope in dB (10 ms frames ending at each sample time) and,
    optionally, the waveform at ``fs`` Hz.
    """

    coupling: float
    motor_gain: float
    room_rms: float
    fs: int = 16000
    excite_gain: float = 0.02
    friction_gain: float = 0.002

    def waveform(self, modal: np.ndarray, friction_src: np.ndarray, speed: np.ndarray, rng):
        n = len(modal)
        motor = _motor_noise(n, self.fs, rng) * np.repeat(0.05 + speed, self.fs // 1000)
        return (
            self.coupling * (modal + friction_src)
            + self.motor_gain * motor
            + rng.normal(0.0, self.room_rms, n)
        )

    def envelope(self, wave: np.ndarray) -> np.ndarray:
        frame = self.fs // int(OUT_HZ)
        n_out = len(wave) // frame
        frames = wave[: n_out * frame].reshape(n_out, frame)
        rms = np.sqrt(np.mean(frames**2, axis=1))
        # frame k covers [k, k+1) * 10 ms; sample n (t = n*10 ms) reports the frame ending at t
        rms = np.concatenate([rms[:1], rms[:-1]])
        return 20.0 * np.log10(rms + 1e-9)


@lru_cache(maxsize=32)
def _butter(order: int, cutoff, fs: float, btype: str) -> np.ndarray:
    # filter design costs ~1 ms; every trial reuses the same few filters
    return signal.butter(order, cutoff, btype=btype, fs=fs, output="sos")


def _motor_noise(n: int, fs: int, rng) -> np.ndarray:
    sos = _butter(2, (300.0, 3000.0), float(fs), "bandpass")
    return signal.sosfilt(sos, rng.normal(0.0, 1.0, n))


def modal_sound(
    force: np.ndarray,
    slide_power: np.ndarray,
    modes,
    rng: np.random.Generator,
    fs: int = 16000,
    excite_gain: float = 0.02,
    friction_gain: float = 0.002,
) -> tuple[np.ndarray, np.ndarray]:
    """Interface sound at ``fs``: (modal response to force changes, friction noise)."""
    up = fs // int(PHYS_HZ)
    n = len(force) * up
    dF = np.abs(np.diff(force, prepend=force[:1]))
    exc = np.zeros(n)
    exc[::up] = excite_gain * dF
    fric = np.repeat(np.sqrt(np.maximum(slide_power, 0.0)), up) * rng.normal(0.0, 1.0, n)
    fric = friction_gain * fric
    out = np.zeros(n)
    for f, tau_ms, amp in modes:
        w = 2 * np.pi * f / fs
        r = np.exp(-1.0 / (tau_ms * 1e-3 * fs))
        b, a = [amp * np.sin(w)], [1.0, -2 * r * np.cos(w), r * r]
        out += signal.lfilter(b, a, exc + 0.3 * fric)
    return out, fric


@dataclass(frozen=True)
class FSRPad:
    """Thin force-sensing resistor in a finger: nonlinear, slow and hysteretic.

    Input: normal force on the pad (N). tau_rise_ms / tau_fall_ms: the polymer's slow,
    asymmetric response (unloading lags: hysteresis); gamma: power-law sensitivity after a
    linear calibration (output ~ F_fs (F/F_fs)^gamma); full_scale_N: saturation;
    adc_bits: readout resolution over the full scale; noise_N: sd; drift: creep per second
    under load (fraction).
    """

    tau_rise_ms: float
    tau_fall_ms: float
    gamma: float
    full_scale_N: float
    adc_bits: int
    noise_N: float
    creep_per_s: float
    hysteresis: float = 0.0  # rate-independent hysteresis (fraction, see play_hysteresis)
    drift_per_decade: float = 0.0  # gain drift under load per decade of time
    gain: float = 1.0  # this pad's sensitivity (part-to-part spread)
    area_sat_N: float | None = None  # force at which the contact area fills the pad

    def process(self, f: np.ndarray, rng: np.random.Generator, aa=None) -> np.ndarray:
        f = np.clip(np.asarray(f, float), 0.0, None)
        f = self.gain * log_drift(play_hysteresis(f, self.hysteresis), self.drift_per_decade)
        if self.area_sat_N:
            # once the contact patch covers the active area, more force adds little
            f = self.area_sat_N * np.tanh(f / self.area_sat_N)
        a_up = np.exp(-1.0 / self.tau_rise_ms)
        a_dn = np.exp(-1.0 / self.tau_fall_ms)
        y = np.empty_like(f)
        s = f[0]
        # asymmetric first-order lag (a tiny per-sample loop; 1 kHz x a few seconds)
        for i, v in enumerate(f):
            a = a_up if v > s else a_dn
            s = a * s + (1 - a) * v
            y[i] = s
        t = np.arange(len(f)) / PHYS_HZ
        y = y * (1.0 + self.creep_per_s * t)
        fs = self.full_scale_N
        y = fs * (np.clip(y, 0.0, fs) / fs) ** self.gamma
        y = y + rng.normal(0.0, self.noise_N, y.shape)
        lsb = fs / 2**self.adc_bits
        y = np.clip(np.round(y / lsb) * lsb, 0.0, fs)
        return (aa or decimate)(y)


@dataclass(frozen=True)
class StructuralMode:
    """The arm's first elastic mode seen at the tool: harmonic-drive joint compliance in
    series with the rigid MuJoCo chain, which has none (a small-signal linear overlay).

    m_eff y'' + 2 zeta w m_eff y' + k y = F_ext(t), isotropic at the tool, with
    k = joint_stiffness / lever^2 and w = sqrt(k / m_eff). Every force on the tool from
    outside (the interface, bumps) drives it, so every impulsive event rings it.
    """

    joint_stiffness_Nm_rad: float
    lever_m: float
    m_eff_kg: float
    zeta: float
    link_side: bool = True  # joint sensors after the gear see the deflection (motor-side: not)

    @property
    def omega(self) -> float:
        """Natural angular frequency [rad/s]."""
        return float(np.sqrt(self.joint_stiffness_Nm_rad / self.lever_m**2 / self.m_eff_kg))

    @property
    def freq_hz(self) -> float:
        return self.omega / (2 * np.pi)

    def response(self, f_ext: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Deflection y, velocity y', acceleration y'' (n, 3) for the force history (n, 3)."""
        w = self.omega
        m = self.m_eff_kg
        k = m * w * w
        c = 2.0 * self.zeta * w * m
        # y/F = 1 / (m s^2 + c s + k), bilinear at 1 kHz (w dt ~ 0.15: accurate enough)
        b, a = signal.bilinear([1.0], [m, c, k], fs=PHYS_HZ)
        f_ext = np.asarray(f_ext, float)
        # start in the static deflection of the first sample (no start-up ring)
        zi = signal.lfilter_zi(b, a)[:, None] * f_ext[0][None, :]
        y, _ = signal.lfilter(b, a, f_ext, axis=0, zi=zi)
        yd = np.gradient(y, 1.0 / PHYS_HZ, axis=0)
        ydd = (f_ext - c * yd - k * y) / m
        return y, yd, ydd


def play_hysteresis(f: np.ndarray, frac: float) -> np.ndarray:
    """Rate-independent hysteresis: the output follows ``f`` only once it leaves the band
    ``[f (1 - frac/2), f (1 + frac/2)]``, so unloading reads ``frac`` higher than loading
    at the same force (an FSR datasheet's (R_F+ - R_F-)/R_F+ definition)."""
    if frac <= 0.0:
        return f
    y = np.empty_like(f)
    p = f[0]
    lo, hi = 1.0 - frac / 2, 1.0 + frac / 2
    for i, v in enumerate(f):
        p = min(max(p, v * lo), v * hi)
        y[i] = p
    return y


def log_drift(f: np.ndarray, per_decade: float, threshold: float = 0.1) -> np.ndarray:
    """FSR drift under constant load: a gain rising ``per_decade`` per decade of time under
    load (time since the force last rose above ``threshold``), as polymer FSRs are specified."""
    if per_decade <= 0.0:
        return f
    loaded = f > threshold
    idx = np.arange(len(f))
    # samples since the last unloaded one (a run-length counter, without a per-sample loop)
    last_off = np.maximum.accumulate(np.where(loaded, -1, idx))
    t_load = np.where(loaded, idx - last_off, 0) / PHYS_HZ
    return f * (1.0 + per_decade * np.log10(1.0 + t_load))


def clicks(n: int, fs: int, events, rng) -> np.ndarray:
    """Non-snap clicks (a nearby gripper, a tool set down): one damped mode per event,
    3 ms decay, at its own frequency, starting at its time [s]."""
    out = np.zeros(n)
    for t0, amp, f in events:
        i0 = int(t0 * fs)
        if not 0 <= i0 < n:
            continue
        m = min(n - i0, int(0.03 * fs))
        tt = np.arange(m) / fs
        out[i0 : i0 + m] += (
            amp * np.exp(-tt / 0.003) * np.sin(2 * np.pi * f * tt + rng.uniform(0, 2 * np.pi))
        )
    return out


def small_rotation(rng, sd_rad: float) -> np.ndarray:
    """A random rotation matrix of angle ~ N(0, sd) about a random axis (Rodrigues)."""
    if sd_rad <= 0.0:
        return np.eye(3)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    ang = rng.normal(0.0, sd_rad)
    Kx = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(ang) * Kx + (1 - np.cos(ang)) * Kx @ Kx
