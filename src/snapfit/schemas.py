"""Which structured configs (hydra ConfigStore) each primary config composes with.

Each schema is a dataclass in the package that owns the values, registered by that
module's ``store()``; this module only says which modules a command needs, so that
``snapfit validate`` never imports torch. ``snapfit.app`` calls ``register(config)``
before composing; code that composes a config itself calls it too (tests: all).
"""

from __future__ import annotations

import importlib

NEEDS: dict[str, tuple[str, ...]] = {
    "closedloop": ("snapfit.closedloop.config",),
    "train": ("snapfit.loaders.config", "snapfit.models.config"),
    "eval": ("snapfit.loaders.config", "snapfit.models.config"),
    "bench": ("snapfit.loaders.config", "snapfit.models.config"),
    "synth": ("snapfit.synth.config",),
    "merge": ("snapfit.dataset.merge",),
}
_done: set[str] = set()


def register(config: str | None = None) -> None:
    """Store the schemas ``config`` composes with (every schema for None)."""
    mods = NEEDS.get(config, ()) if config else sorted({m for ms in NEEDS.values() for m in ms})
    for m in mods:
        if m not in _done:
            importlib.import_module(m).store()
            _done.add(m)
