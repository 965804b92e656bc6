"""Which dataset a benchmark runs on: the one given, or the preset's, synthesised once.

``dataset=DIR`` (or a registered name) is used as is. With ``dataset=null`` the
preset's synthetic dataset is built into a cache directory named by a digest of
the synth config and the simulator's source, so every job of every sweep (and
the next ``snapfit bench``) reuses it; a file lock makes parallel jobs wait
for one synthesis instead of racing.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

import snapfit
from snapfit.errors import SnapfitError

#: sources whose change makes a cached synthetic dataset stale
_SIM_SOURCES = ("sim", "dataset/synth.py", "conf/part", "conf/robot", "conf/sensor")


def cache_root() -> Path:
    return Path(os.environ.get("SNAPFIT_CACHE", Path.home() / ".cache" / "snapfit"))


def _source_digest() -> str:
    pkg = Path(snapfit.__file__).parent
    h = hashlib.sha256()
    for rel in _SIM_SOURCES:
        p = pkg / rel
        files = sorted(p.rglob("*")) if p.is_dir() else [p]
        for f in files:
            if f.is_file() and f.suffix in (".py", ".yaml"):
                h.update(f.relative_to(pkg).as_posix().encode())
                h.update(f.read_bytes())
    return h.hexdigest()


def synth_cache_dir(synth_cfg: dict[str, Any]) -> Path:
    cfg = {k: v for k, v in synth_cfg.items() if k not in ("out", "workers", "plots")}
    payload = json.dumps({"synth": cfg, "src": _source_digest()}, sort_keys=True, default=str)
    return cache_root() / "datasets" / f"synth-{hashlib.sha256(payload.encode()).hexdigest()[:16]}"


def _is_complete(path: Path) -> bool:
    return (path / "meta" / "info.json").is_file()


def ensure_dataset(cfg: DictConfig) -> Path:
    """The dataset directory for this benchmark, synthesising the preset's if needed."""
    if cfg.get("dataset"):
        return _given(str(cfg.dataset))
    synth_cfg = OmegaConf.to_container(cfg.synth, resolve=True)
    assert isinstance(synth_cfg, dict)
    out = synth_cache_dir(synth_cfg)
    if _is_complete(out):
        return out
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out.parent / f".{out.name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # another job may be synthesising it right now
        if not _is_complete(out):
            try:
                from snapfit.dataset.synth import synthesize
            except ImportError as e:
                raise SnapfitError(
                    f"no dataset given and the simulator is not available ({e}); pass dataset=DIR"
                ) from None
            print(f"bench: synthesising the preset's dataset once into {out}", flush=True)
            synthesize(synth_cfg, out)
    return out


def _given(name: str) -> Path:
    path = Path(name).expanduser()
    if path.exists():
        if not _is_complete(path):
            raise SnapfitError("not a snapfit dataset (no meta/info.json)", path)
        return path.resolve()
    if "/" in name or name.startswith("."):
        raise SnapfitError("no such dataset directory", path)
    try:  # a registered dataset name: fetched and verified once, cached
        from snapfit.loaders.download import fetch
    except ImportError:
        raise SnapfitError("no such dataset directory", path) from None
    return Path(fetch(name))
