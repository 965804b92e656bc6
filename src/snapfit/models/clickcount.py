"""Latch counting from the contact microphone's waveform: one click per latch (issue 16).

The 100 Hz probability of a window detector cannot separate latches a few ms apart
(``latchcount``: it does not dip between them). Every latch's snap-through is its own
release of the interface force, and the part's modes (``modes`` in ``conf/part``:
frequency, amplitude decay time tau, amplitude) ring after each release
(``sim.sensors.modal_sound``); at the microphone's 16 kHz two releases are two clicks
when the first one's ring has died down enough for the second to stand out.

Onset strength: the waveform's energy in ``frame_ms`` frames every ``hop_ms``, in dB
(``L``), and its rise over one frame length, ``O[k] = L[k] - L[k - frame/hop]``. A click
is a local maximum of ``O`` with ``O >= rise_db`` and ``L >= median(L) + level_db``
(above the trial's background: room, motor, friction). After a click, no other within
the refractory time

    r = rise_db * ln(10) / 20 * tau_max

where tau_max is the part's slowest mode's decay: by then the first click's ring energy
(~ exp(-2 t / tau)) has fallen ``rise_db`` below its peak, so a second click of equal
strength rises more than ``rise_db`` above it and is counted; a rise inside r could be
the first click's own ring beating and is not. ``r`` is therefore the counter's
resolution, stated per part: latches whose onsets lie closer than r cannot be counted
apart by it (``unresolved_pairs``), and an equal-strength pair farther apart can.

In the hooks' band (``latch_counter.band=hooks``, the default): a part whose latches are
cantilever hooks (``beam`` blocks in ``conf/part``) rings at each hook's own first bending
mode when the hook springs back (``sim.beamclick``), while the rim landing on its ledge
and the part settling ring the part's plate modes. So the waveform is first passed
through a resonator at each hook's f1 with the hook's own bandwidth f1 eta (Q = 1/eta:
the filter matched to the mode's decay), and the clicks are counted in that band: hooks,
not landings. A landing's plate modes still leak into the band, at the band's gain at
those frequencies (``band_leak_db``: -28 dB for the cover, -23 the bezel, -13 the connector), so
a frame counts only if the band holds a larger share of its energy than half that (dB).
A ring through its matched resonator has the envelope (t/tau) exp(1 - t/tau)
(peak at tau), which falls ``rise_db`` below its peak at t = x tau, x e^(1-x) =
10^(-rise_db/20) (x = 3.38 at 10 dB): the refractory time in the band is x tau of the
slowest hook. Parts without beams are counted broadband as above.

Under load: a latch releases at its peak force, so a click counts only while the load
cell reads at least half the part's weakest latch force above its free-space value
(first contact and the part settling are quieter in force).

Gate: only clicks inside the 100 Hz detector's snap windows count: where p >= its
threshold, the window of T rows ending there holds the snap, so a click in
[(n - T + 1) / rate, (n + 1) / rate] of any such row n. Motor noise, the gripper and the
clicks of a neighbour's gripper outside them are not counted (``acoustic.ungated``
scores the counter without the gate).

Scored with ``latchcount.latch_metrics`` (one detection <-> one onset, latch count,
``partial`` from the count).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import lru_cache
from pathlib import Path
from typing import NamedTuple

import numpy as np

from snapfit.errors import SnapfitError
from snapfit.models.config import ClickCountCfg

# every trial starts in free space (the synthesis's approach phase lasts longer): its first
# 0.2 s give the load cell's reading with nothing touching (an assumption for ingested data)
FREE_S = 0.2
# a latch snaps through at its peak force: a click while the interface carries less than
# half the weakest latch's peak (first contact, the part settling) is not a latch's
LOAD_FRACTION = 0.5


def onset_strength(
    wave: np.ndarray, fs: float, frame_ms: float, hop_ms: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t_s, L, O): each frame's end time, its energy in dB, its rise over one frame."""
    x = np.asarray(wave, np.float64)
    hop = max(1, int(round(hop_ms * 1e-3 * fs)))
    frame = max(hop, int(round(frame_ms * 1e-3 * fs)))
    n = (len(x) - frame) // hop + 1
    if n < 1:
        return np.zeros(0), np.zeros(0), np.zeros(0)
    c = np.concatenate([[0.0], np.cumsum(x * x)])
    ends = np.arange(n) * hop + frame
    energy = (c[ends] - c[ends - frame]) / frame
    level = 10.0 * np.log10(energy + 1e-20)
    lag = max(1, frame // hop)
    rise = np.full(n, -np.inf)
    rise[lag:] = level[lag:] - level[:-lag]
    return ends / fs, level, rise


def refractory_s(decay_ms: float, rise_db: float) -> float:
    """Time for a ring of amplitude decay ``decay_ms`` to lose ``rise_db`` of energy."""
    return rise_db * math.log(10.0) / 20.0 * decay_ms * 1e-3


class Acoustics(NamedTuple):
    """What the counter needs of a part: the decay its refractory time comes from, the
    weakest latch's peak force (N; None outside the catalog), the hooks' modes ((f1 Hz,
    loss factor) per distinct beam; empty: counted broadband) and the part's plate-mode
    frequencies (Hz), whose leak into the hooks' band is not a hook."""

    decay_ms: float
    f_peak_N: float | None
    hooks: tuple[tuple[float, float], ...]
    plate_hz: tuple[float, ...] = ()


@lru_cache(maxsize=64)  # read once per part, not per trial
def part_acoustics(part: str, default_ms: float, band: str = "broadband") -> Acoustics:
    """A catalog part's ``Acoustics`` for counting in ``band`` (module doc): the slowest
    plate mode's decay broadband, the slowest hook's in the hooks' band;
    ``(default_ms, None, ())`` for a part not in the catalog."""
    from snapfit.sim.part_catalog import PARTS, load_part

    if part not in PARTS:
        return Acoustics(default_ms, None, ())
    spec = load_part(part)
    peaks = [float(la.f_peak_N) for la in spec.latches]
    f_peak = min(peaks) if peaks else None
    beams = sorted({la.beam for la in spec.latches if la.beam is not None}, key=str)
    if band == "hooks" and beams:
        decay = max(b.decay_ms for b in beams)
        plate = tuple(float(m[0]) for m in spec.modes or ())
        return Acoustics(decay, f_peak, tuple((b.freq_hz, b.eta) for b in beams), plate)
    decay = max((float(m[1]) for m in spec.modes or ()), default=default_ms)
    return Acoustics(decay, f_peak, ())


def resonators(fs: float, hooks: Sequence[tuple[float, float]]) -> list[tuple[np.ndarray, ...]]:
    """(b, a) of a resonator at each hook's f1 with bandwidth f1 eta (Q = 1/eta); a hook
    above the Nyquist frequency cannot be heard and gets none."""
    from scipy import signal

    return [signal.iirpeak(f1, Q=1.0 / eta, fs=fs) for f1, eta in hooks if f1 < 0.5 * fs]


def hook_band(wave: np.ndarray, fs: float, hooks: Sequence[tuple[float, float]]) -> np.ndarray:
    """The waveform through the hooks' causal resonators, summed."""
    from scipy import signal

    x = np.asarray(wave, np.float64)
    out = np.zeros_like(x)
    for b, a in resonators(fs, hooks):
        out += signal.lfilter(b, a, x)
    return out


def band_leak_db(
    fs: float, hooks: Sequence[tuple[float, float]], plate_hz: Sequence[float]
) -> float:
    """The hooks' band's gain (dB, <= 0) at the loudest-passing plate mode: how far below
    its broadband level a plate mode's ring (a landing) is heard in the band."""
    from scipy import signal

    if not plate_hz:
        return -np.inf
    h = np.zeros(len(plate_hz), complex)
    for b, a in resonators(fs, hooks):
        h += signal.freqz(b, a, worN=np.asarray(plate_hz, float), fs=fs)[1]
    return float(20.0 * np.log10(np.abs(h).max() + 1e-300))


def band_ring_x(rise_db: float) -> float:
    """x with x e^(1-x) = 10^(-rise_db/20), x > 1: when a matched resonator's ring (in
    units of tau) has fallen ``rise_db`` below its peak (module doc)."""
    from scipy.optimize import brentq

    target = 10.0 ** (-rise_db / 20.0)
    return float(brentq(lambda x: x * math.exp(1.0 - x) - target, 1.0, 200.0))


def loaded(load: np.ndarray, rate_hz: float, min_N: float, t: np.ndarray) -> np.ndarray:
    """Whether the interface carried at least ``min_N`` (above its free-space value, the
    median of the first ``FREE_S``) at each time ``t``: the load cell's last sample at or
    before it (its anti-alias lag makes that the load just before the click)."""
    x = np.asarray(load, np.float64)
    base = float(np.nanmedian(x[: max(1, int(FREE_S * rate_hz))]))
    rows = np.clip(np.floor(np.asarray(t) * rate_hz).astype(int), 0, len(x) - 1)
    return (x[rows] - base) >= min_N


def gate_intervals(p: np.ndarray, threshold: float, window: int, rate_hz: float) -> np.ndarray:
    """[start_s, end_s] rows: the spans that the detector's snap windows cover (merged)."""
    rows = np.flatnonzero(np.nan_to_num(np.asarray(p, np.float64), nan=-1.0) >= threshold)
    spans: list[list[float]] = []
    for n in rows:
        a, b = (n - window + 1) / rate_hz, (n + 1) / rate_hz
        if spans and a <= spans[-1][1]:
            spans[-1][1] = b
        else:
            spans.append([a, b])
    return np.asarray(spans, np.float64).reshape(-1, 2)


def pick_clicks(
    t: np.ndarray, level: np.ndarray, rise: np.ndarray, cfg: ClickCountCfg, refr_s: float
) -> np.ndarray:
    """Click times: local maxima of the rise over both thresholds, ``refr_s`` apart."""
    if len(t) < 3:
        return np.zeros(0)
    floor = float(np.median(level))
    ok = (rise >= cfg.rise_db) & (level >= floor + cfg.level_db)
    peak = np.zeros(len(t), bool)
    peak[1:-1] = (rise[1:-1] >= rise[:-2]) & (rise[1:-1] > rise[2:])
    out: list[float] = []
    for k in np.flatnonzero(ok & peak):
        if not out or t[k] - out[-1] >= refr_s:
            out.append(float(t[k]))
    return np.asarray(out)


def count_clicks(
    wave: np.ndarray,
    fs: float,
    decay_ms: float,
    cfg: ClickCountCfg,
    gate: np.ndarray | None = None,
    load: tuple[np.ndarray, float, float] | None = None,
    hooks: Sequence[tuple[float, float]] = (),
    plate_hz: Sequence[float] = (),
) -> np.ndarray:
    """Latch events (s) in one trial's waveform; only inside ``gate`` spans when given,
    only under load when ``load`` = (axial load, its rate, min_N) is given; in the band of
    ``hooks`` ((f1, eta) each) when given, ``decay_ms`` then being the slowest hook's and
    frames where the part's plate modes (``plate_hz``) carry the band's energy left out."""
    t, level, rise = onset_strength(
        hook_band(wave, fs, hooks) if hooks else wave, fs, cfg.frame_ms, cfg.hop_ms
    )
    keep = np.ones(len(t), bool)
    if hooks:
        # a hook's click is most of its frame's energy in the band; a landing's plate modes
        # leak into it at the band's gain there (leak dB): count a frame whose band share
        # lies above halfway (in dB) between the leak and the whole frame
        broad = onset_strength(wave, fs, cfg.frame_ms, cfg.hop_ms)[1]
        keep &= level - broad >= 0.5 * band_leak_db(fs, hooks, plate_hz)
    if load is not None:
        keep &= loaded(load[0], load[1], load[2], t)
    refr = resolution_s(decay_ms, cfg, banded=bool(hooks))
    ev = pick_clicks(t, level, np.where(keep, rise, -np.inf), cfg, refr)
    return ev if gate is None else within(ev, gate)


def within(ev: np.ndarray, spans: np.ndarray) -> np.ndarray:
    """The events that lie inside any of the [start, end] spans."""
    ev = np.asarray(ev, np.float64)
    inside = np.zeros(len(ev), bool)
    for a, b in spans:
        inside |= (ev >= a) & (ev <= b)
    return ev[inside]


def unresolved_pairs(onsets: Sequence[float], resolution_s: float) -> tuple[int, int]:
    """(pairs of consecutive onsets closer than ``resolution_s``, pairs) in one trial."""
    o = np.sort(np.asarray(onsets, np.float64))
    gaps = np.diff(o)
    return int((gaps < resolution_s).sum()), len(gaps)


def resolution_s(decay_ms: float, cfg: ClickCountCfg, banded: bool = False) -> float:
    """The counter's resolution: its refractory time (broadband, or in the hooks' band
    through their matched resonators), and never under one frame (two clicks inside one
    frame are one frame's energy)."""
    if banded:
        refr = band_ring_x(cfg.rise_db) * decay_ms * 1e-3
    else:
        refr = refractory_s(decay_ms, cfg.rise_db)
    return max(refr, cfg.frame_ms * 1e-3)


def part_resolution_s(part: str, cfg: ClickCountCfg) -> float:
    """The resolution the counter has on a part, in the band it counts that part in."""
    a = part_acoustics(part, cfg.default_decay_ms, cfg.band)
    return resolution_s(a.decay_ms, cfg, banded=bool(a.hooks))


class AudioTrials:
    """A dataset's contact-microphone waveforms (``<dataset>/audio/trial-NNNNNN.npz``, as
    ``snapfit synth audio=true`` writes them) and its axial load, per trial."""

    def __init__(self, ds, cfg: ClickCountCfg) -> None:
        self.ds, self.cfg = ds, cfg
        self.dir = Path(ds.path) / "audio"
        # ungated events per (trial, part): evaluate and the verifier's heard counts score
        # the same test trials, and a gate only filters them (count_clicks)
        self._heard: dict[tuple[int, str], np.ndarray] = {}

    @property
    def available(self) -> bool:
        return self.dir.is_dir()

    def waveform(self, trial_id: int) -> tuple[np.ndarray, float]:
        path = self.dir / f"trial-{int(trial_id):06d}.npz"
        try:
            with np.load(path) as z:
                return np.asarray(z[self.cfg.mount], np.float64), float(z["fs"])
        except FileNotFoundError:
            raise SnapfitError(
                "no waveform of this trial (synthesise with audio=true)", path
            ) from None
        except (KeyError, ValueError, OSError) as e:
            raise SnapfitError(f"unreadable waveform file ({e})", path) from None

    def load(self, trial_id: int) -> np.ndarray:
        return self.ds.read_trial(int(trial_id), ["load_axial"])["load_axial"].to_numpy()

    def events(self, trial_id: int, part: str, gate: np.ndarray | None) -> np.ndarray:
        """The counter's latch events (s) of one trial (``gate``: None = ungated)."""
        key = (int(trial_id), part)
        if key not in self._heard:
            wave, fs = self.waveform(trial_id)
            a = part_acoustics(part, self.cfg.default_decay_ms, self.cfg.band)
            load = None
            if a.f_peak_N is not None and "load_axial" in self.ds.channel_names:
                rate = float(self.ds.sample_rate_hz)
                load = (self.load(trial_id), rate, LOAD_FRACTION * a.f_peak_N)
            self._heard[key] = count_clicks(
                wave, fs, a.decay_ms, self.cfg, None, load, a.hooks, a.plate_hz
            )
        ev = self._heard[key]
        return ev if gate is None else within(ev, gate)


def acoustic_metrics(
    gated: list,
    ungated: list,
    pairs: dict[str, list[int]],
    res_ms: dict[str, float],
    tolerance_s: float,
    early_s: float,
) -> dict:
    """The ``latches.acoustic`` block: the gated counter scored as ``latch_metrics``, the
    ungated one's summary, and per part the resolution, the share of consecutive onset
    pairs closer than it (which this counter cannot count apart) and the count accuracy
    it could at best reach (the share of trials without such a pair). ``pairs``: per part
    [close pairs, pairs, trials with a close pair, trials]."""
    from snapfit.models.latchcount import latch_metrics

    out = latch_metrics(gated, tolerance_s, early_s)
    out["rule"] = (
        "clicks of the contact microphone (models/clickcount.py): 10 dB rise over one frame, "
        "in the hooks' band where the part has cantilever hooks (latch_counter.band), "
        "refractory = resolution from the slowest mode counted, under load, in the "
        "detector's snap windows"
    )
    u = latch_metrics(ungated, tolerance_s, early_s)
    out["ungated"] = {k: v for k, v in u.items() if k not in ("per_part", "rule")}
    out["ungated"]["per_part"] = {
        p: {k: c[k] for k in ("count_accuracy", "partial_precision", "partial_recall")}
        for p, c in u["per_part"].items()
    }
    for p, c in out["per_part"].items():
        n_close, n, n_trials_close, n_trials = pairs.get(p, [0, 0, 0, 0])
        c["resolution_ms"] = res_ms.get(p)
        c["onset_pairs"] = n
        c["unresolved_pairs"] = n_close / n if n else None
        # a trial with an unresolved pair cannot be counted right by this counter
        c["count_ceiling"] = 1.0 - n_trials_close / n_trials if n_trials else None
    return out
