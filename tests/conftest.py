from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
os.environ.setdefault("OMP_NUM_THREADS", "1")

from snapfit.dataset import write_dataset  # noqa: E402
from snapfit.schemas import register  # noqa: E402
from trialgen import channels, fixture_trials  # noqa: E402


@pytest.fixture
def tiny_dataset(tmp_path: Path) -> Path:
    """12 fixture trials in 3 data files."""
    path = tmp_path / "ds"
    write_dataset(path, fixture_trials(12), channels(), trials_per_file=5)
    return path


register()  # tests compose configs themselves (initialize_config_module): every schema


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Tests marked ``slow`` first: under xdist (``make test``) the README's commands (~7
    min, one process) then run beside the rest of the suite instead of after it, alone
    on one core while the other waits (measured: 12 min wall, the README test 7 min)."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)
