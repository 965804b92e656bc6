from __future__ import annotations

from pathlib import Path

import pytest

from snapcli import run_snapfit
from snapfit.dataset import write_dataset
from trialgen import channels, fixture_trials


@pytest.fixture(scope="session")
def mixed_dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """45 FR3-like + 24 Heal-like fixture trials: enough for 80/10/10, k-fold and
    cross-robot splits to leave no set empty."""
    path = tmp_path_factory.mktemp("bench") / "mixed"
    trials = fixture_trials(45) + fixture_trials(24, start=100, robot="heal")
    write_dataset(path, trials, channels(), trials_per_file=20)
    return path


@pytest.fixture
def snapfit():
    return run_snapfit
