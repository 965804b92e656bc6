"""Which dataset a benchmark runs on: the one given, or the preset's, synthesised once.

``dataset=DIR`` (or a registered name) is used as is. With ``dataset=null`` the
preset's synthetic dataset is built into ``$SNAPFIT_CACHE/datasets/bench-<digest>``
(default ``~/.cache/snapfit``), the digest covering the synth config, the Heal-like
extra and the simulator's source, so every job of every sweep (and the next
``snapfit bench``) reuses it; a file lock makes parallel jobs wait for one
synthesis instead of racing.

The bench dataset is the preset's FR3-like synthesis. The cross-robot table
(``robots: [fr3, heal]``) runs on that plus ``bench.heal`` Heal-like trials (the
paper's Heal table: five parts, 15 trials each), merged into one dataset so that
the cross-robot split (train FR3-like, test Heal-like) sees both; the other
tables stay FR3-only, as in the paper. Syntheses are made by the real
``snapfit synth`` command in a subprocess, which keeps its hydra composition
apart from the running bench app.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

import snapfit
from snapfit.dataset.atomic import write_json_atomic
from snapfit.dataset.layout import cache_root, is_dataset
from snapfit.dataset.reader import Dataset
from snapfit.dataset.schema import Trial
from snapfit.dataset.store import DatasetWriter
from snapfit.errors import SnapfitError
from snapfit.loaders import resolve

#: sources whose change makes a cached synthetic dataset stale
_SIM_SOURCES = ("sim", "synth", "conf/part", "conf/robot", "conf/sensor", "conf/scenario")
#: Heal-like trial ids start here, clear of the FR3-like synthesis's 0..n-1
HEAL_ID_OFFSET = 1_000_000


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


def _is_complete(path: Path) -> bool:
    return is_dataset(path)


def _override(key: str, value: Any) -> str:
    """``key=value`` in hydra's override grammar (lists as ``[a,b]``)."""
    if isinstance(value, list):
        return f"{key}=[{','.join(str(v) for v in value)}]"
    return f"{key}={'null' if value is None else value}"


def synth_runs(cfg: DictConfig) -> list[dict[str, Any]]:
    """The `snapfit synth` runs behind this bench's dataset: robot, overrides, id offset.

    ``robots`` (a bench key; the cross-robot table sets ``[fr3, heal]``) says which.
    """
    synth = OmegaConf.to_container(cfg.synth, resolve=True)
    assert isinstance(synth, dict)

    def overrides(values: dict[str, Any], robot: str) -> list[str]:
        return [*(_override(f"synth.{k}", v) for k, v in sorted(values.items())), f"robot={robot}"]

    runs = [{"robot": "fr3", "overrides": overrides(synth, "fr3"), "offset": 0}]
    if "heal" in list(cfg.get("robots") or []):
        heal = OmegaConf.to_container(cfg.bench.heal, resolve=True)
        assert isinstance(heal, dict)
        ov = overrides({**synth, **heal}, "heal")
        runs.append({"robot": "heal", "overrides": ov, "offset": HEAL_ID_OFFSET})
    return runs


def _digest(obj: Any) -> str:
    payload = json.dumps({"obj": obj, "src": _source_digest()}, sort_keys=True)
    return hashlib.sha256(payload.encode()).hexdigest()[:16]


PIN_NAME = "dataset.json"


def pin_dataset(sweep_dir: Path, path: Path) -> None:
    """Record the synthetic dataset a sweep resolved once, for its jobs to use."""
    sweep_dir.mkdir(parents=True, exist_ok=True)
    write_json_atomic(sweep_dir / PIN_NAME, {"path": str(path)})


def ensure_dataset(cfg: DictConfig, sweep_dir: Path | None = None) -> Path:
    """The dataset directory for this benchmark, synthesising the preset's if needed.

    A job passes its ``sweep_dir``: if the sweep's callback pinned a dataset there,
    that one is used, so all jobs of a sweep see the same data.
    """
    if cfg.get("dataset"):
        return _given(str(cfg.dataset))
    pin = None if sweep_dir is None else Path(sweep_dir) / PIN_NAME
    if pin is not None and pin.is_file():
        return _given(json.loads(pin.read_text())["path"])
    runs = synth_runs(cfg)
    root = cache_root() / "datasets"
    parts = [_once(root / f"synth-{_digest(r)}", lambda out, r=r: _synth(r, out)) for r in runs]
    if len(parts) == 1:
        return parts[0]
    sources = [(p, r["offset"]) for p, r in zip(parts, runs, strict=True)]
    return _once(root / f"merged-{_digest(runs)}", lambda out: merge_datasets(sources, out))


def _once(out: Path, make) -> Path:
    """``make(out)`` unless ``out`` is already a complete dataset; one maker at a time."""
    if _is_complete(out):
        return out
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out.parent / f".{out.name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # another job may be making it right now
        if not _is_complete(out):
            if out.exists():
                shutil.rmtree(out)  # a maker was killed before its commit: start over
            make(out)
    return out


def _synth(run: dict[str, Any], out: Path) -> None:
    args = ["synth", f"out={out}", *run["overrides"]]
    print(f"bench: synthesising once: snapfit {' '.join(args)}", flush=True)
    rc = subprocess.call([sys.executable, "-m", "snapfit.cli", *args])
    if rc != 0:
        raise SnapfitError(f"`snapfit synth` exited with code {rc}", out)


def merge_datasets(sources: list[tuple[Path, int]], out: Path) -> Path:
    """One dataset holding every trial of ``sources``, trial ids shifted by each offset.

    Trials keep their stored split and metadata; the data is copied channel by
    channel through the normal writer (atomic commit, checksums, validation rules).
    """
    first = Dataset(sources[0][0])
    provenance = {
        "generator": "snapfit bench (merge)",
        "sources": [
            {"path": str(p), "offset": off, "provenance": Dataset(p).info.get("provenance")}
            for p, off in sources
        ],
    }
    seed = int(first.info["split"]["seed"])
    with DatasetWriter(out, first.channels, provenance=provenance, split_seed=seed) as w:
        for path, offset in sources:
            ds = Dataset(path)
            if ds.channels != first.channels:
                raise SnapfitError("cannot merge: channel table differs", path)
            for tid in ds.trials.index:
                meta = ds.meta(int(tid))
                meta.trial_id = int(tid) + offset
                _, x, names = ds.read_arrays(int(tid))
                w.add(Trial(meta, {n: x[:, k] for k, n in enumerate(names)}))
    return out


def _given(name: str) -> Path:
    return resolve(name)
