"""The real snapfit CLI in a subprocess, as the tests run it (one module, many users)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

#: the tiniest trainable model and windows for CLI tests (add ``train.epochs=N``)
TINY_TRAIN = [
    "model=snapnet_no_gru",
    "model.d_c=8",
    "model.d_att=8",
    "model.head=8",
    "protocol.window=24",
    "protocol.transient_s=0.12",
    "protocol.pre_s=0.02",
    "train.progress=false",
]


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
