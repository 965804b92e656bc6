"""Shared helpers for the ingest tests (a unique module name: tests/ has no packages)."""

from __future__ import annotations

import subprocess
import sys

from hydra import compose, initialize_config_module
from hydra.core.global_hydra import GlobalHydra
from omegaconf import DictConfig

OFFSETS = "clock_offsets={load_cell: 0.012, imu: -0.007}"


def make_cfg(name: str, *overrides: str) -> DictConfig:
    """The command's config composed exactly as the CLI composes it."""
    GlobalHydra.instance().clear()
    try:
        with initialize_config_module("snapfit.conf", version_base="1.3"):
            return compose(name, overrides=list(overrides))
    finally:
        GlobalHydra.instance().clear()


def snapfit(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "snapfit.cli", *args], capture_output=True, text=True, timeout=120
    )
