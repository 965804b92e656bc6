"""Synthesis: MuJoCo trials (``snapfit.sim``) written through the dataset API.

The one place where the physics and the dataset format meet, so that ``sim`` knows no
dataset types and ``dataset`` knows no physics. ``synthesize`` is ``snapfit synth``.
"""

from snapfit.synth.app import synthesize
from snapfit.synth.trial import run_trial

__all__ = ["run_trial", "synthesize"]
