from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from snapfit.dataset import open_dataset, write_dataset
from snapfit.errors import SnapfitError
from snapfit.loaders import SplitSpec, split_trials
from trialgen import channels, fixture_trials


@pytest.fixture(scope="module")
def trials(tmp_path_factory: pytest.TempPathFactory):
    path = tmp_path_factory.mktemp("splits") / "ds"
    tr = fixture_trials(60) + fixture_trials(15, start=100, robot="heal")
    write_dataset(path, tr, channels(), trials_per_file=40)
    return open_dataset(path).trials


def check_partition(out: dict, universe: np.ndarray) -> None:
    parts = [set(out[k].tolist()) for k in ("train", "val", "test")]
    assert not (parts[0] & parts[1]) and not (parts[0] & parts[2]) and not (parts[1] & parts[2])
    assert set().union(*parts) == set(universe.tolist())


def test_random_uses_the_stored_split_or_redraws_it(trials) -> None:
    out = split_trials(trials, SplitSpec())
    check_partition(out, trials["trial_id"].to_numpy())
    assert set(out["test"]) == set(trials.loc[trials["split"] == "test", "trial_id"])
    # stratified by part: every part is in every split, about 80/10/10
    for part, g in trials.groupby("part"):
        n = len(g)
        n_test = len(set(out["test"]) & set(g["trial_id"]))
        assert n_test == round(0.1 * n), part
    again = split_trials(trials, SplitSpec(seed=0))
    np.testing.assert_array_equal(again["test"], out["test"])  # same rule, same seed
    other = split_trials(trials, SplitSpec(seed=1))
    assert set(other["test"]) != set(out["test"])


def test_kfold_test_folds_partition_the_trials(trials) -> None:
    tests = [split_trials(trials, SplitSpec(name="kfold", k=5, fold=f))["test"] for f in range(5)]
    allt = np.concatenate(tests)
    assert len(allt) == len(set(allt.tolist())) == len(trials)
    for f in range(5):
        check_partition(
            split_trials(trials, SplitSpec(name="kfold", k=5, fold=f)),
            trials["trial_id"].to_numpy(),
        )
    with pytest.raises(SnapfitError, match="fold must be"):
        split_trials(trials, SplitSpec(name="kfold", k=5, fold=5))


def test_leave_one_part_out(trials) -> None:
    out = split_trials(trials, SplitSpec(name="lopo", part="usb_c"))
    assert set(trials.loc[out["test"], "part"]) == {"usb_c"}
    assert "usb_c" not in set(trials.loc[np.r_[out["train"], out["val"]], "part"])
    with pytest.raises(SnapfitError, match="lopo: part must be one of"):
        split_trials(trials, SplitSpec(name="lopo", part="bottle"))


def test_cross_robot(trials) -> None:
    out = split_trials(trials, SplitSpec(name="cross_robot", train_robot="fr3", test_robot="heal"))
    assert set(trials.loc[out["test"], "robot"]) == {"heal"}
    assert set(trials.loc[np.r_[out["train"], out["val"]], "robot"]) == {"fr3"}
    with pytest.raises(SnapfitError, match="no trials of robot 'ur5'"):
        split_trials(trials, SplitSpec(name="cross_robot", test_robot="ur5"))


def test_unknown_split(trials: Path) -> None:
    with pytest.raises(SnapfitError, match="unknown split"):
        SplitSpec.from_config({"name": "by_window"})
