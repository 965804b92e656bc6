from __future__ import annotations

from pathlib import Path

import pytest
import torch

from snapfit.dataset import open_dataset, write_dataset
from snapfit.loaders import Protocol, SplitSpec, build_windows, split_trials
from trialgen import channels, fixture_trials

torch.set_num_threads(1)

#: Small widths keep the shared checks fast; the code paths are the full models'.
SMALL = {
    "cnn1d": {"width": 16, "head": 16},
    "snapnet": {"d_c": 8, "d_h": 8, "d_att": 8, "head": 16},
    "snapnet_no_attention": {"d_c": 8, "d_h": 8, "d_att": 8, "head": 16},
    "snapnet_no_gru": {"d_c": 8, "d_h": 8, "d_att": 8, "head": 16},
    "snapnet_no_cnn": {"d_c": 8, "d_h": 8, "d_att": 8, "head": 16},
    "rrnn": {"width": 16, "layers": 2, "head": 16},
    "svm": {},
    "threshold": {},
    "minirocket": {"n_kernels": 840},
}
T = 24
PROTO = Protocol(window=T, pre_s=0.02, transient_s=0.12, pos_stride=2, neg_per_trial=20)


@pytest.fixture(scope="session")
def fixture_ds(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("models") / "ds"
    write_dataset(path, fixture_trials(24), channels(), trials_per_file=8)
    return path


@pytest.fixture(scope="session")
def window_sets(fixture_ds: Path) -> dict:
    ds = open_dataset(fixture_ds)
    ch = ds.modality_channels("joint_velocity")
    ids = split_trials(ds.trials, SplitSpec(name="kfold", k=4, fold=0, val_fraction=0.25))
    return {k: build_windows(ds, ds.trials.loc[v], ch, PROTO) for k, v in ids.items()}
