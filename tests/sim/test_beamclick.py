"""The hooks' spring-back click (sim/beamclick.py): derivation, and a real trial's waveform."""

from __future__ import annotations

import math

import numpy as np
import pytest

from snapfit.errors import SnapfitError
from snapfit.sim.beamclick import Beam
from snapfit.sim.collect import TrialSpec
from snapfit.sim.part_catalog import PARTS, load_part, part_from_dict
from snapfit.sim.robots import load_catalog_entry
from snapfit.synth.trial import run_trial

COVER = "battery_cover_2latch"
FS = 16000


def test_the_cover_hook_beam_follows_bayer_and_euler_bernoulli():
    beam = load_part(COVER).latches[0].beam
    assert isinstance(beam, Beam)
    # by hand from the YAML: b 4, h 1, l 6, y 0.6 mm, E 2.3 GPa, rho 1050
    k = 3 * 2.3e9 * (4e-3 * 1e-3**3 / 12) / 6e-3**3
    assert beam.stiffness_N_m == pytest.approx(k)
    assert beam.force_N == pytest.approx(6.39, abs=0.01)  # the YAML's P = 6.4 N
    assert beam.energy_J == pytest.approx(0.5 * k * 0.6e-3**2)
    f1 = 1.8751**2 / (2 * math.pi * 6e-3**2) * math.sqrt(2.3e9 * 4e-3 * 1e-9 / 12 / (1050 * 4e-6))
    assert beam.freq_hz == pytest.approx(f1)
    # the spring-back impulse m_eff v_release is the deflection force over w1
    assert beam.impulse_Ns == pytest.approx(beam.force_N / beam.omega)
    assert beam.m_eff_kg == pytest.approx(3 / 1.8751**4 * 1050 * 4e-6 * 6e-3)


def test_a_bad_beam_block_is_one_clear_error():
    c = load_catalog_entry("part", COVER, PARTS)
    la = dict(c["latches"][0])
    for beam, match in (
        ({k: v for k, v in la["beam"].items() if k != "eta"}, "missing \\['eta'\\]"),
        ({**la["beam"], "h_mm": 0.0}, "must be > 0"),
    ):
        with pytest.raises(SnapfitError, match=f"latch 'hook_left': beam.*{match}"):
            part_from_dict({**c, "latches": [{**la, "beam": beam}]})


def test_each_passed_hook_clicks_at_its_release_at_its_beam_frequency():
    # a tilted approach: the low hook passes ~0.14 s before the high one, both seat
    spec = TrialSpec(trial_id=0, part=COVER, approach_tilt_rad=(0.0, 0.008))
    trial, waves = run_trial(spec, keep_audio=True)
    lat = trial.meta.extra["latches"]
    assert [la["seated"] for la in lat] == [True, True]
    f1 = load_part(COVER).latches[0].beam.freq_hz
    wave = waves["interface"].astype(np.float64)
    n = 32  # 2 ms
    for la in lat:
        i = int(round(la["seated_s"] * FS))
        rise_db = 10 * np.log10(np.mean(wave[i : i + n] ** 2) / np.mean(wave[i - n : i] ** 2))
        assert rise_db > 10.0, (la, rise_db)
        seg = wave[i : i + 48] * np.hanning(48)  # 3 ms: the click's ring (tau 0.96 ms)
        spec_ = np.abs(np.fft.rfft(seg, 4096))
        peak = np.fft.rfftfreq(4096, 1 / FS)[spec_.argmax()]
        # the part's plate modes ring at 1.5 and 2.5 kHz: a peak at f1 is the beam's
        assert peak == pytest.approx(f1, rel=0.03), (la, peak)
    # same spec, same waveform bytes
    _, again = run_trial(spec, keep_audio=True)
    assert again["interface"].tobytes() == waves["interface"].tobytes()


def test_a_recorded_part_spec_keeps_its_beams():
    # a summary.json's part_spec (dataclasses.asdict, through JSON) reads back the same
    import dataclasses
    import json

    from snapfit.sim.part_catalog import part_from_record

    spec = load_part("connector_secondary_lock")
    back = part_from_record(json.loads(json.dumps(dataclasses.asdict(spec))))
    assert back == spec and back.latches[1].beam.freq_hz == pytest.approx(7891, abs=1)
