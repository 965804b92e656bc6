"""Synthesis: MuJoCo trials (``snapfit.sim``) written through the dataset API.

The one place where the physics and the dataset format meet, so that ``sim`` knows no
dataset types and ``dataset`` knows no physics. ``synthesize`` is ``snapfit synth``.
Names load on first use, so ``snapfit.synth.config`` (the hydra schema) imports light.
"""

from __future__ import annotations

from typing import Any

__all__ = ["run_trial", "synthesize"]


def __getattr__(name: str) -> Any:
    if name == "synthesize":
        from snapfit.synth.app import synthesize

        return synthesize
    if name == "run_trial":
        from snapfit.synth.trial import run_trial

        return run_trial
    raise AttributeError(f"module 'snapfit.synth' has no attribute {name!r}")
