"""Model zoo: one registry, one interface (fit / predict_proba / threshold / save / load).

>>> det = snapfit.models.get("snapnet", d_h=32)
>>> det.fit(train_windows, val_windows)
>>> det.save("ck"); det2 = snapfit.models.load("ck")
>>> sd = snapfit.models.StreamingDetector(det2, refractory_s=1.0)
>>> out = sd.step(sample)  # out.p, out.event, out.latency_s

A new model is one file with a ``Detector`` subclass registered below (or via
``register``) plus ``conf/model/<name>.yaml``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from snapfit.dataset.atomic import read_json
from snapfit.errors import SnapfitError
from snapfit.models.base import CHECKPOINT_FORMATS, Detector, TorchDetector, TrainConfig
from snapfit.models.cnn1d import CNN1D
from snapfit.models.minirocket import MiniRocketDetector
from snapfit.models.rrnn import RRNN
from snapfit.models.snapnet import SnapNet, SnapNetNoAttention, SnapNetNoCNN, SnapNetNoGRU
from snapfit.models.streaming import StepResult, StreamingDetector
from snapfit.models.svm import SVMDetector
from snapfit.models.threshold import ThresholdDetector

REGISTRY: dict[str, type[Detector]] = {}


def register(cls: type[Detector]) -> type[Detector]:
    REGISTRY[cls.name] = cls
    return cls


_ZOO = (
    CNN1D,
    SnapNet,
    SnapNetNoAttention,
    SnapNetNoGRU,
    SnapNetNoCNN,
    SVMDetector,
    RRNN,
    MiniRocketDetector,
)
for _cls in (*_ZOO, ThresholdDetector):
    register(_cls)


def names() -> list[str]:
    return list(REGISTRY)


def get(name: str, **hparams: Any) -> Detector:
    """An unfitted detector of registry ``name``."""
    if name not in REGISTRY:
        raise SnapfitError(f"unknown model {name!r} (registered: {', '.join(REGISTRY)})")
    return REGISTRY[name](**hparams)


def checkpoint_path(path: str | Path) -> Path:
    """A checkpoint directory, or a ``snapfit train out=DIR`` directory holding one."""
    d = Path(path)
    if not (d / "config.json").is_file() and (d / "checkpoint" / "config.json").is_file():
        return d / "checkpoint"
    return d


def load(checkpoint_dir: str | Path) -> Detector:
    """A detector from a checkpoint written by ``Detector.save`` (or a train out dir)."""
    d = checkpoint_path(checkpoint_dir)
    cfg_path = d / "config.json"
    cfg = read_json(cfg_path, "model checkpoint")
    if not isinstance(cfg, dict) or cfg.get("format") not in CHECKPOINT_FORMATS:
        found = cfg.get("format") if isinstance(cfg, dict) else None
        raise SnapfitError(
            f"unknown model checkpoint format {found!r} (expected one of "
            f"{', '.join(CHECKPOINT_FORMATS)})",
            cfg_path,
        )
    if cfg.get("name") not in REGISTRY:
        raise SnapfitError(f"checkpoint of unknown model {cfg.get('name')!r}", cfg_path)
    return REGISTRY[cfg["name"]].from_config(cfg, d)


__all__ = [
    "REGISTRY",
    "Detector",
    "StepResult",
    "StreamingDetector",
    "TorchDetector",
    "TrainConfig",
    "get",
    "load",
    "names",
    "register",
]
