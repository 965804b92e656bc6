"""The structured configs (hydra ConfigStore) that ``conf/*.yaml`` name in their defaults.

Registered when ``snapfit.conf`` is imported (hydra imports it to read the YAML), so every
composition (the CLI, tests, ``initialize_config_module``) is typed the same way. Each
schema is a dataclass in the package that owns the values; this module only names them.
"""

from __future__ import annotations

from hydra.core.config_store import ConfigStore

_done = False


def register() -> None:
    global _done
    if _done:
        return
    from snapfit.closedloop.config import ClosedLoopConf

    cs = ConfigStore.instance()
    cs.store(name="closedloop_schema", node=ClosedLoopConf)
    _done = True
