"""Which optional extra of ``pyproject.toml`` provides which import.

``pip install snapfit`` alone gives the dataset / loaders / models API; the physics,
the viewer, ROS ingest, aeon's MiniRocket, the SLURM launcher and TensorBoard are
extras. A command that reaches a missing one stops with one line naming the extra
(``snapfit.app`` catches the ``ModuleNotFoundError``; models raise ``missing_extra``).
"""

from __future__ import annotations

from snapfit.errors import SnapfitError

#: top-level import name -> (extra, the distribution that provides it)
EXTRAS: dict[str, tuple[str, str]] = {
    "mujoco": ("sim", "mujoco"),
    "rerun": ("viz", "rerun-sdk"),
    "rerun_cli": ("viz", "rerun-sdk"),
    "mcap": ("ingest", "mcap"),
    "rosbags": ("ingest", "rosbags"),
    "aeon": ("tsc", "aeon"),
    "tensorboard": ("tensorboard", "tensorboard"),
}

#: hydra launcher config names (hydra/launcher=NAME) -> the extra holding their plugin
LAUNCHERS: dict[str, str] = {"submitit_slurm": "slurm", "submitit_local": "slurm"}


def install_hint(extra: str) -> str:
    return f"pip install 'snapfit[{extra}]'"


def missing_extra(what: str, module: str) -> SnapfitError:
    """The one-line error for ``what`` (a command, a model) needing absent ``module``."""
    extra, dist = EXTRAS[module.split(".")[0]]
    return SnapfitError(f"{what} needs {dist}, which is not installed: {install_hint(extra)}")


def from_import_error(what: str, err: ModuleNotFoundError) -> SnapfitError | None:
    """The error naming the extra, when ``err`` is about a module an extra provides."""
    name = (err.name or "").split(".")[0]
    return missing_extra(what, name) if name in EXTRAS else None


def launcher_hint(message: str) -> str | None:
    """For hydra's "Could not find 'hydra/launcher/X'": the extra that provides X."""
    for name, extra in LAUNCHERS.items():
        if f"hydra/launcher/{name}" in message:
            return f"hydra/launcher={name} needs its hydra plugin: {install_hint(extra)}"
    return None
