"""The real snapfit CLI in a subprocess, as the tests run it (one module, many users)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path


def run_snapfit(*args: str, cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    """``python -m snapfit.cli ARGS`` in ``cwd``: one torch thread, a private dataset cache."""
    env = dict(os.environ, OMP_NUM_THREADS="1", SNAPFIT_CACHE=str(cwd / "cache"))
    return subprocess.run(
        [sys.executable, "-m", "snapfit.cli", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=env,
        timeout=timeout,
    )
