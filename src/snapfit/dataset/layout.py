"""Where things are: a dataset directory's layout, and the one cache root.

A dataset is ``meta/info.json`` (written last: its presence means complete),
``meta/trials.parquet`` and ``data/chunk-XXX/file-XXX.parquet``. Downloads, benchmark
syntheses and other caches live under ``cache_root()``: ``$SNAPFIT_CACHE`` (or
``$SNAPFIT_DATA``), else ``$XDG_CACHE_HOME/snapfit``, else ``~/.cache/snapfit``.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Any

from snapfit.errors import SnapfitError

META_DIR = "meta"
DATA_DIR = "data"
INFO_JSON = "meta/info.json"
TRIALS_PARQUET = "meta/trials.parquet"
DOWNLOAD_MARKER = ".snapfit-download.json"  # what `snapfit download` adds to a dataset


def info_path(root: str | Path) -> Path:
    return Path(root) / INFO_JSON


def is_dataset(root: str | Path) -> bool:
    """A complete dataset: its info.json, written last, is there."""
    return info_path(root).is_file()


def cache_root(cache_dir: str | Path | None = None) -> Path:
    if cache_dir:
        return Path(cache_dir)
    for var in ("SNAPFIT_CACHE", "SNAPFIT_DATA"):
        if os.environ.get(var):
            return Path(os.environ[var])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "snapfit"


def dataset_arg(cfg: Any) -> str:
    """``dataset=`` of a command; ``path=`` (validate, info, plot) is its deprecated alias."""
    path, given = cfg.get("path"), cfg.get("dataset")
    if path is not None:
        print("snapfit: `path=` is deprecated, use `dataset=`", file=sys.stderr)
        if given is not None and str(given) != str(path):
            raise SnapfitError("give the dataset once, as dataset=DIR (path= is its old name)")
        given = path
    if given is None:
        raise SnapfitError("missing required value 'dataset' (give it as dataset=...)")
    return str(given)
