"""The acoustic latch counter (models/clickcount.py): resolution, scoring, a real trial."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from snapcli import tiny_run_cfg
from snapfit.dataset import open_dataset
from snapfit.errors import SnapfitError
from snapfit.models.clickcount import (
    AudioTrials,
    count_clicks,
    gate_intervals,
    part_acoustics,
    resolution_s,
    unresolved_pairs,
)
from snapfit.models.config import ClickCountCfg
from snapfit.models.latchcount import LatchTrial, latch_metrics
from snapfit.models.metrics import TrialEvents
from snapfit.sim.sensors import modal_sound

FS = 16000
COVER = "battery_cover_2latch"


def _two_clicks(gap_ms: int, modes, seed: int = 0) -> np.ndarray:
    """The microphone's waveform of two 3 N interface-force steps ``gap_ms`` apart, through
    the simulation's own modal synthesis (1 kHz force), over a faint room noise."""
    force = np.zeros(400)
    force[100:] += 3.0
    force[100 + gap_ms :] += 3.0
    rng = np.random.default_rng(seed)
    wave, _ = modal_sound(force, np.zeros_like(force), modes, rng, FS)
    return wave + rng.normal(0.0, 3e-4, len(wave))


def test_two_clicks_separate_above_the_resolution_and_merge_below_it():
    cfg = ClickCountCfg(band="broadband")
    decay = part_acoustics(COVER, cfg.default_decay_ms).decay_ms
    modes = [[1520, 4.2, 1.0], [2480, 2.6, 0.5]]  # conf/part/battery_cover_2latch.yaml
    res_ms = 1e3 * resolution_s(decay, cfg)
    assert res_ms == pytest.approx(10.0 * np.log(10) / 20 * 4.2, rel=1e-6)  # 4.8 ms
    for gap in (6, 10, 24):  # above the resolution: two
        ev = count_clicks(_two_clicks(gap, modes), FS, decay, cfg)
        assert len(ev) == 2, (gap, ev)
        assert ev[1] - ev[0] == pytest.approx(gap * 1e-3, abs=1.5e-3)
    for gap in (1, 2, 3):  # below it: one
        assert len(count_clicks(_two_clicks(gap, modes), FS, decay, cfg)) == 1, gap
    assert unresolved_pairs([1.0, 1.003, 1.02], res_ms * 1e-3) == (1, 2)


def _hook_and_landing(landing_N: float, seed: int = 0) -> tuple[np.ndarray, list[float]]:
    """A cover hook's spring-back at 100 ms (sim.beamclick, its beam from the catalog) and
    the rim landing on the ledge 8 ms later, a ``landing_N`` interface-force step into the
    cover's plate modes (sim.sensors.modal_sound), over a faint room noise."""
    from snapfit.sim.beamclick import beam_clicks
    from snapfit.sim.part_catalog import load_part

    spec = load_part(COVER)
    beam = spec.latches[0].beam
    force = np.zeros(400)
    force[108:] -= landing_N
    rng = np.random.default_rng(seed)
    wave, _ = modal_sound(force, np.zeros_like(force), [list(m) for m in spec.modes], rng, FS)
    n = len(wave)
    wave = wave + beam_clicks(n, FS, [(0.100, beam)], excite_gain=0.02)
    return wave + rng.normal(0.0, 3e-4, n), [0.100]


def test_the_hooks_band_hears_the_hook_and_not_the_landing():
    """Broadband, the rim's landing is a second click; in the hook's band it is not."""
    wave, release = _hook_and_landing(landing_N=10.6)  # the cover's median landing step
    cfg = ClickCountCfg()
    a = part_acoustics(COVER, cfg.default_decay_ms, "hooks")
    assert a.hooks and a.decay_ms == pytest.approx(0.96, abs=0.01)  # tau = 1/(pi f1 eta)
    hooks = count_clicks(wave, FS, a.decay_ms, cfg, hooks=a.hooks, plate_hz=a.plate_hz)
    assert len(hooks) == 1 and abs(hooks[0] - release[0]) <= 3e-3, hooks
    broad = part_acoustics(COVER, cfg.default_decay_ms)
    assert len(count_clicks(wave, FS, broad.decay_ms, ClickCountCfg(band="broadband"))) == 2
    # the band's resolution: a matched resonator's ring falls 10 dB in 3.38 tau
    assert 1e3 * resolution_s(a.decay_ms, cfg, banded=True) == pytest.approx(3.38 * 0.96, abs=0.05)


def test_one_detection_is_never_credited_to_two_onsets():
    # two latches 4 ms apart, one click between them: one latch found, the count is wrong
    one = LatchTrial(TrialEvents(0, "b", [1.000, 1.004], 5.0, [1.002]), 2, "success")
    m = latch_metrics([one], tolerance_s=0.5, early_s=0.05)
    assert m["recall"] == pytest.approx(0.5)
    assert m["per_part"]["b"]["count_accuracy"] == 0.0
    assert m["per_part"]["b"]["fp"] == 1  # read as partial: 1 of 2


@pytest.fixture(scope="module")
def covers(tmp_path_factory) -> Path:
    """Six synthesized covers with waveforms (~4 s): trial 0 seats both hooks (success,
    ``complete``), trial 2 one of them (``partial 1/2``, in the training split)."""
    from snapfit.synth import synthesize

    opts = {
        "n_trials": 6,
        "workers": 1,
        "parts": [COVER],
        "seed": 2,
        "audio": True,
        "progress": False,
        "speeds_mm_s": [40.0, 60.0],
        "approach_s": [0.5, 0.55],
        "misalign_sd_mm": 0.2,
    }
    return synthesize(opts, tmp_path_factory.mktemp("covers") / "ds")


def test_a_synthesized_two_latch_trial_hears_each_hook(covers, tmp_path):
    ds = open_dataset(covers)
    row = ds.trials.iloc[0]
    extra = json.loads(row["extra"])
    assert extra["verdict"] == "complete" and len(row["snap_times"]) == 2
    # an ideal 100 Hz detector: p = 1 in every row whose 50-row window holds an onset
    n, T = int(row["n_samples"]), 50
    p = np.zeros(n)
    rows = (np.asarray(extra["sim_snap_times"]) * ds.sample_rate_hz).astype(int)
    p[rows.min() : min(n, rows.max() + T)] = 1.0
    gate = gate_intervals(p, 0.5, T, ds.sample_rate_hz)
    audio = AudioTrials(ds, ClickCountCfg())
    ev = audio.events(int(row["trial_id"]), COVER, gate)
    # each hook's spring-back click (sim/beamclick.py) is heard within one frame + hop of
    # its release; the rim's landings on the ledge click too (more clicks than latches)
    for la in extra["latches"]:
        assert np.min(np.abs(np.asarray(ev) - la["seated_s"])) <= 3e-3, (la, ev)
    trial = LatchTrial(TrialEvents(0, COVER, list(row["snap_times"]), 5.0, list(ev)), 2, "success")
    assert latch_metrics([trial], tolerance_s=0.5, early_s=0.05)["recall"] == 1.0
    # a missing waveform file is one sentence naming it
    shutil.copytree(covers, tmp_path / "copy")
    (tmp_path / "copy" / "audio" / "trial-000000.npz").unlink()
    with pytest.raises(SnapfitError, match="trial-000000.npz: no waveform"):
        AudioTrials(open_dataset(tmp_path / "copy"), ClickCountCfg()).waveform(0)


def test_every_training_run_scores_the_counter_and_the_verifier(covers, tmp_path):
    from snapfit.models.train import run

    cfg = tiny_run_cfg(covers, {"name": "threshold"})
    cfg["split"] = {"name": "random"}  # the stored split: the partial cover trains
    m = run(cfg, tmp_path / "r")["latches"]
    a = m["acoustic"]["per_part"][COVER]
    assert a["resolution_ms"] == pytest.approx(3.225, abs=1e-3)  # hooks' band: 3.38 tau
    assert a["trials"] == 1 and a["onset_pairs"] == 1 and a["unresolved_pairs"] in (0.0, 1.0)
    assert a["count_ceiling"] == 1.0 - a["unresolved_pairs"]  # one trial, one pair
    assert "count_accuracy" in m["acoustic"]["ungated"]
    v = m["verify"]
    assert v["train_partial"] == 1 and v["per_part"][COVER]["trials"] == 1


def test_counter_config_is_range_checked():
    with pytest.raises(SnapfitError, match="latch_counter.mount"):
        ClickCountCfg(mount="wrist")
    with pytest.raises(SnapfitError, match="latch_counter.frame_ms"):
        ClickCountCfg(frame_ms=0.0)
    with pytest.raises(SnapfitError, match="latch_counter.band"):
        ClickCountCfg(band="treble")
