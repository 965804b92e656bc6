"""Per-epoch run logs (``train.logger=csv|tensorboard``), written as training goes.

``csv``: ``<out>/logs/metrics.csv``, one row per epoch (the history's keys: epoch,
train_loss, val_loss, val_f1, threshold, train_s, and test_f1 with ``train.curve``),
flushed after every epoch so a long run can be followed (``tail -f``). ``tensorboard``:
the same numbers as scalars in ``<out>/logs/tensorboard/`` (``tensorboard --logdir``);
it needs the ``tensorboard`` package (the ``[tensorboard]`` extra), and says so in one
line before training starts when it is missing. Models without epochs (svm, threshold,
minirocket) log their one record.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

from snapfit.errors import SnapfitError
from snapfit.extras import missing_extra

LOGGERS = ("csv", "tensorboard")


class CsvLog:
    def __init__(self, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        self.path = path
        self._f = open(path, "w", newline="")  # noqa: SIM115 - kept open across epochs
        self._w: csv.DictWriter | None = None

    def __call__(self, rec: dict[str, Any]) -> None:
        if self._w is None:
            self._w = csv.DictWriter(self._f, fieldnames=list(rec), extrasaction="ignore")
            self._w.writeheader()
        self._w.writerow(rec)
        self._f.flush()

    def close(self) -> None:
        self._f.close()


class TensorBoardLog:
    def __init__(self, logdir: Path) -> None:
        try:
            from torch.utils.tensorboard import SummaryWriter
        except ModuleNotFoundError as e:
            if (e.name or "").split(".")[0] == "tensorboard":
                raise missing_extra("train.logger=tensorboard", "tensorboard") from None
            raise
        self.logdir = logdir
        self._w = SummaryWriter(log_dir=str(logdir))

    def __call__(self, rec: dict[str, Any]) -> None:
        step = int(rec.get("epoch", 0))
        for k, v in rec.items():
            if k != "epoch" and isinstance(v, int | float) and math.isfinite(v):
                self._w.add_scalar(k, float(v), step)
        self._w.flush()

    def close(self) -> None:
        self._w.close()


def open_log(kind: str | None, out_dir: Path) -> CsvLog | TensorBoardLog | None:
    """The logger ``train.logger`` names, writing under ``out_dir/logs`` (None: no log)."""
    if kind is None:
        return None
    if kind == "csv":
        return CsvLog(out_dir / "logs" / "metrics.csv")
    if kind == "tensorboard":
        return TensorBoardLog(out_dir / "logs" / "tensorboard")
    raise SnapfitError(f"train.logger must be one of {', '.join(LOGGERS)} or null, got {kind!r}")
