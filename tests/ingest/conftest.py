from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from ingest_recording import write_recording  # noqa: E402


@pytest.fixture(scope="session")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The known-signal ROS 2 recording (see ingest_recording.py), written once per session."""
    return write_recording(tmp_path_factory.mktemp("rec") / "trial.mcap")
