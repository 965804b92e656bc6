"""protocol=causal: lag_min from the signal chain, the labelling rule, hard negatives kept."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from omegaconf import OmegaConf
from scipy import signal

import snapfit.conf
from snapfit.errors import SnapfitError
from snapfit.loaders import Protocol
from snapfit.loaders.windows import hard_negative_times, label_trial, window_index
from snapfit.sim.sensors import PHYS_HZ, RATIO, AntiAlias

CAUSAL = Path(snapfit.conf.__file__).parent / "protocol" / "causal.yaml"


def causal(**kw) -> Protocol:
    y = OmegaConf.to_container(OmegaConf.load(CAUSAL))
    y.pop("defaults")
    return Protocol(**{**y, **kw})


def test_lag_min_is_the_filter_group_delay_plus_one_sample() -> None:
    rate = PHYS_HZ / RATIO  # 100 Hz
    aa = AntiAlias()
    assert (aa.order, aa.cutoff_hz, PHYS_HZ) == (4, 35.0, 1000)
    b, a = signal.sos2tf(aa.sos())
    _, gd = signal.group_delay((b, a), w=[0.0, 10.0, 20.0], fs=PHYS_HZ)
    delay_s = gd / PHYS_HZ  # samples at 1 kHz -> s
    assert delay_s[0] == pytest.approx(0.0118, abs=2e-4)
    chain = delay_s + 1.0 / rate  # plus one 100 Hz sample (decimation)
    # rounded up to whole samples, at DC and over the snap's band up to 20 Hz alike
    want = {math.ceil(c * rate - 1e-9) for c in chain}
    p = causal()
    assert want == {round(p.lag_min_s * rate)} == {3}
    # the last positive window ends <= 50 ms after the onset
    assert round(p.lag_max_s * rate) / rate <= 0.05 + 1e-12
    assert p.name == "causal"
    # the Python API's Protocol(name="causal") has the same lags as the YAML option
    api = Protocol(name="causal")
    assert (api.lag_min_s, api.lag_max_s) == (p.lag_min_s, p.lag_max_s)
    assert (Protocol(name="streaming").lag_min_s, Protocol(name="streaming").lag_max_s) == (
        0.0,
        0.25,
    )


def test_positives_only_while_the_onset_is_fresh() -> None:
    p = causal(window=50, neg_per_trial=None, neg_stride=1)
    starts, lab = label_trial(300, np.array([150]), p, 100.0)
    end = starts + 49
    lag = end - 150
    assert sorted(lag[lab == 1].tolist()) == [3, 4, 5]
    # left out: not yet visible (0..2) and, by default, every window that still holds the
    # onset after lag_max (6..49): after an on-time alarm the detector is refractory there
    kept = set(lag.tolist())
    assert not ({0, 1, 2} | set(range(6, 50))) & kept
    # every other window of the trial is a negative: before the onset and once it has left
    assert len(starts) == 251 - 47 and (lab[lag >= 50] == 0).all() and (lab[lag < 0] == 0).all()


def test_an_explicit_gap_leaves_out_only_the_just_past() -> None:
    p = causal(window=50, neg_per_trial=None, neg_stride=1, gap_s=0.03)
    starts, lab = label_trial(300, np.array([150]), p, 100.0)
    lag = starts + 49 - 150
    assert not ({0, 1, 2, 6, 7, 8} & set(lag.tolist()))
    # older onsets still in the window are negatives with an explicit gap
    assert len(starts) == 251 - 6 and (lab[lag > 8] == 0).all()


def test_lead_leaves_out_the_windows_just_before_the_onset() -> None:
    p = causal(window=50, neg_per_trial=None, neg_stride=1, lead_s=0.05)
    starts, lab = label_trial(300, np.array([150]), p, 100.0)
    lag = starts + 49 - 150
    assert not (set(range(-5, 3)) & set(lag.tolist()))  # -5..-1 now left out, 0..2 as before
    assert sorted(lag[lab == 1].tolist()) == [3, 4, 5]
    assert lag[(lab == 0) & (lag < 0)].max() == -6 and len(starts) == 251 - 47 - 5
    with pytest.raises(SnapfitError, match="lead_s"):
        causal(lead_s=-0.01)


def test_hard_negatives_survive_thinning() -> None:
    p = causal(window=50, neg_per_trial=5, neg_stride=4, hard_s=0.1)
    contact, release = 80, 220
    starts, lab = label_trial(
        300, np.array([150]), p, 100.0, np.random.default_rng(0), np.array([contact, release])
    )
    end = starts + 49
    for h in (contact, release):
        lag = end - h
        held = set(lag[(lab == 0) & (lag >= 0) & (lag < 10)].tolist())
        assert held == set(range(10)), h  # every window with the event in its last 100 ms
    assert lab.sum() == 3
    easy = (lab == 0) & ~(((end - contact) >= 0) & ((end - contact) < 10))
    easy &= ~(((end - release) >= 0) & ((end - release) < 10))
    assert easy.sum() == 5  # the rest thinned to neg_per_trial


def test_hard_negative_times_from_extra_and_the_trial_table() -> None:
    extra = {
        "contact_time": 0.8,
        "release_time": 2.0,
        "stop_time": None,
        "events": {"bumps": [[1.2, 0.05, 1, 0, 0]], "clicks": [[0.5, 0.1, 3000]]},
    }
    assert hard_negative_times(json.dumps(extra)) == [0.5, 0.8, 1.2, 2.0]
    assert hard_negative_times(None) == [] and hard_negative_times("{}") == []
    trials = pd.DataFrame(
        {
            "trial_id": [0],
            "n_samples": [300],
            "snap_times": [[1.5]],
            "part": ["usb_c"],
            "extra": [json.dumps(extra)],
        }
    )
    thin = causal(window=50, neg_per_trial=0)
    idx = window_index(trials, thin, 100.0)
    end = idx["start"].to_numpy() + 49
    assert idx["label"].sum() == 3
    for h in (50, 80, 120, 200):  # each event's windows are the negatives that remain
        assert (((end - h) >= 0) & ((end - h) < 10) & (idx["label"] == 0)).sum() == 10
    assert (idx["label"] == 0).sum() == 40


def test_lag_max_must_fit_the_window() -> None:
    with pytest.raises(SnapfitError, match="inside the window"):
        label_trial(300, np.array([150]), causal(window=5), 100.0)
