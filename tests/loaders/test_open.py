from __future__ import annotations

from pathlib import Path

import pytest

from snapfit.errors import SnapfitError
from snapfit.loaders import open


def test_open_a_path(tiny_dataset: Path) -> None:
    ds = open(tiny_dataset)
    assert len(ds) == 12
    assert open(str(tiny_dataset)).channel_names == ds.channel_names


def test_open_a_missing_directory(tmp_path: Path) -> None:
    with pytest.raises(SnapfitError, match="no such dataset directory"):
        open(tmp_path / "nope")
    with pytest.raises(SnapfitError, match="not a snapfit dataset"):
        open(tmp_path)


def test_open_an_unregistered_name_names_the_registry() -> None:
    # a bare name is a registry lookup (snapfit.loaders.download.fetch), not a path
    with pytest.raises(SnapfitError, match="no dataset named 'no-such-dataset'"):
        open("no-such-dataset")
