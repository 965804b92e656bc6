"""Property: any trial set the writer accepts reads back bit-exactly."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from snapfit.dataset import Channel, Dataset, Trial, TrialMeta, validate, write_dataset

CHANNELS = [
    Channel("joint_vel_0", "joint_velocity", "rad/s", "enc", "joint_0"),
    Channel("joint_vel_6", "joint_velocity", "rad/s", "enc", "joint_6", nullable=True),
    Channel("load_axial", "load_axial", "N", "lc", "hand"),
]


@st.composite
def trial_sets(draw):
    n_trials = draw(st.integers(1, 6))
    ids = draw(st.lists(st.integers(0, 10_000), min_size=n_trials, max_size=n_trials, unique=True))
    trials = []
    for tid in ids:
        n = draw(st.integers(1, 40))
        seed = draw(st.integers(0, 2**31))
        rng = np.random.default_rng(seed)
        vel6 = rng.normal(size=n).astype(np.float32)
        vel6[rng.random(n) < draw(st.floats(0, 1))] = np.nan  # gaps -> null
        data = {
            "joint_vel_0": rng.normal(size=n).astype(np.float32) * 1e3,
            "joint_vel_6": vel6,
            "load_axial": rng.normal(size=n).astype(np.float32),
        }
        snaps = sorted(draw(st.lists(st.floats(0, (n - 1) / 100), max_size=3)))
        meta = TrialMeta(trial_id=tid, robot="fr3", part=f"p{tid % 3}", snap_times=snaps, seed=seed)
        trials.append(Trial(meta, data))
    return trials, draw(st.integers(1, 4))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(trial_sets())
def test_round_trip_property(case) -> None:
    trials, per_file = case
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "ds"
        write_dataset(path, trials, CHANNELS, trials_per_file=per_file)
        validate(path)
        ds = Dataset(path)
        for tr in trials:
            df = ds.read_trial(tr.meta.trial_id)
            for name, v in tr.data.items():
                np.testing.assert_array_equal(df[name].to_numpy(dtype=np.float32), v)
            assert ds.meta(tr.meta.trial_id).snap_times == tr.meta.snap_times
