"""Why a seated latch's release is or is not heard by the hooks'-band counter: each of its
rules (band share, load, refractory) switched off in turn; a click within 3 ms of the
release counts as heard. `python docs/measurements/hooks_band/misses.py <dataset with
waveforms>` (the latches section's `snapfit synth out=multi ... audio=true`)."""

# ruff: noqa: B023, E501, E731  (a measurement script: long report lines, a local lambda)

import collections
import json
import sys

import numpy as np

from snapfit.dataset import open_dataset
from snapfit.models.clickcount import (
    LOAD_FRACTION,
    AudioTrials,
    band_leak_db,
    hook_band,
    loaded,
    onset_strength,
    part_acoustics,
    pick_clicks,
    resolution_s,
)
from snapfit.models.config import ClickCountCfg

ds = open_dataset(sys.argv[1] if len(sys.argv) > 1 else "multi")
cfg = ClickCountCfg()
au = AudioTrials(ds, cfg)
why = collections.Counter()
tot = collections.Counter()
for _, row in ds.trials.iterrows():
    ex = json.loads(row["extra"])
    part = row["part"]
    rel = [
        la["seated_s"] for la in ex.get("latches", []) if la.get("seated") and la.get("seated_s")
    ]
    if not rel:
        continue
    wave, fs = au.waveform(int(row["trial_id"]))
    a = part_acoustics(part, cfg.default_decay_ms, "hooks")
    t, L, O = onset_strength(hook_band(wave, fs, a.hooks), fs, cfg.frame_ms, cfg.hop_ms)
    Lb = onset_strength(wave, fs, cfg.frame_ms, cfg.hop_ms)[1]
    share = L - Lb >= 0.5 * band_leak_db(fs, a.hooks, a.plate_hz)
    load = loaded(au.load(int(row["trial_id"])), ds.sample_rate_hz, LOAD_FRACTION * a.f_peak_N, t)
    refr = resolution_s(a.decay_ms, cfg, banded=True)
    ev_all = pick_clicks(t, L, np.where(share & load, O, -np.inf), cfg, refr)
    ev_noshare = pick_clicks(t, L, np.where(load, O, -np.inf), cfg, refr)
    ev_noload = pick_clicks(t, L, np.where(share, O, -np.inf), cfg, refr)
    ev_none = pick_clicks(t, L, O, cfg, 0.0)
    for r in rel:
        tot[part] += 1
        near = lambda ev: len(ev) and np.min(np.abs(ev - r)) <= 3e-3
        if near(ev_all):
            why[(part, "heard")] += 1
        elif near(ev_noshare):
            why[(part, "share rule")] += 1
        elif near(ev_noload):
            why[(part, "load rule")] += 1
        elif near(ev_none):
            why[(part, "refractory")] += 1
        else:
            why[(part, "below thresholds")] += 1
for p in tot:
    print(p, tot[p], {k[1]: v for k, v in why.items() if k[0] == p})
