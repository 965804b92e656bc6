"""Open datasets (by path or registered name), cut windows, split by trial, normalise.

``open(name_or_path)``: an existing directory opens directly; anything else is
looked up in the dataset registry and fetched (cached) by
``snapfit.loaders.download.fetch``.
"""

from __future__ import annotations

from pathlib import Path

from snapfit.dataset.guard import check_integrity
from snapfit.dataset.layout import INFO_JSON, is_dataset
from snapfit.dataset.reader import Dataset
from snapfit.errors import SnapfitError
from snapfit.loaders.normalize import Normalizer
from snapfit.loaders.splits import SplitSpec, split_trials
from snapfit.loaders.windows import Protocol, WindowSet, build_windows, window_index


def __getattr__(name: str):
    # torch is heavy: import the torch Dataset only when asked for
    if name == "WindowDataset":
        from snapfit.loaders.torch_data import WindowDataset

        return WindowDataset
    raise AttributeError(name)


def resolve(name_or_path: str | Path) -> Path:
    """The dataset directory ``name_or_path`` names: an existing directory (it must hold a
    complete dataset), else a registered name, fetched and verified once, then cached."""
    p = Path(name_or_path).expanduser()
    if p.exists() or isinstance(name_or_path, Path) or "/" in str(name_or_path):
        if not p.exists():
            raise SnapfitError("no such dataset directory", p)
        if not is_dataset(p):
            raise SnapfitError(f"not a snapfit dataset (no {INFO_JSON})", p)
        return p.resolve()
    try:
        from snapfit.loaders.download import fetch
    except ImportError:
        raise SnapfitError(
            f"{name_or_path!r} is not a directory and dataset download is not available"
        ) from None
    return Path(fetch(str(name_or_path)))


def open(name_or_path: str | Path, verify: bool = True) -> Dataset:  # noqa: A001 - the API name
    """``verify``: run the integrity check first (cheap when the dataset is unchanged
    since its last full check, see ``snapfit.dataset.guard.check_integrity``)."""
    p = resolve(name_or_path)
    if verify:
        check_integrity(p)  # train, eval and bench never run on a broken dataset
    return Dataset(p)


__all__ = [
    "Dataset",
    "Normalizer",
    "Protocol",
    "SplitSpec",
    "WindowDataset",
    "WindowSet",
    "build_windows",
    "open",
    "resolve",
    "split_trials",
    "window_index",
]
