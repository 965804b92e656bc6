"""``train.select``: which validation score keeps the best epoch and stops the run."""

from __future__ import annotations

from pathlib import Path

import pytest

from snapcli import tiny_run_cfg
from snapfit.errors import SnapfitError
from snapfit.models.config import TrainConfig
from snapfit.models.train import run


def _kept(history: list[dict], key: str) -> int:
    """The epoch the stated rule keeps: best score, a tie to the lower validation loss."""
    return max(history, key=lambda r: (r[key], -r["val_loss"], -r["epoch"]))["epoch"]


@pytest.mark.parametrize(("select", "key"), [("f1", "val_f1"), ("auprc", "val_auprc")])
def test_the_kept_epoch_is_the_best_by_the_selected_score(
    fixture_ds: Path, tmp_path: Path, select: str, key: str
) -> None:
    cfg = tiny_run_cfg(fixture_ds, epochs=5, patience=10, select=select)
    result = run(cfg, tmp_path / select)
    history = result["history"]
    assert len(history) == 5 and all(key in r for r in history)
    assert result["timing"]["best_epoch"] == _kept(history, key)


def test_patience_counts_epochs_without_a_better_selected_score(
    fixture_ds: Path, tmp_path: Path
) -> None:
    result = run(tiny_run_cfg(fixture_ds, epochs=8, patience=1, select="auprc"), tmp_path / "r")
    scores = [r["val_auprc"] for r in result["history"]]
    # it stopped at the first epoch that did not beat the best so far (or ran all 8)
    stop = next((i for i in range(1, len(scores)) if scores[i] <= max(scores[:i])), None)
    assert len(scores) == (8 if stop is None else stop + 1)


def test_an_unknown_select_is_refused() -> None:
    with pytest.raises(SnapfitError, match="train.select must be f1 or auprc"):
        TrainConfig(select="loss")


def test_eval_every_validates_every_kth_epoch_and_the_last(
    fixture_ds: Path, tmp_path: Path
) -> None:
    """``train.eval_every=2``: epochs 2, 4 and the last (5) are validated, the others
    carry empty validation keys (so a csv log keeps its columns); the kept epoch is the
    best of the validated ones."""
    cfg = tiny_run_cfg(fixture_ds, epochs=5, patience=10, eval_every=2, logger="csv")
    result = run(cfg, tmp_path / "r")
    history = result["history"]
    assert [r["epoch"] for r in history] == [1, 2, 3, 4, 5]
    assert [r["val_f1"] is not None for r in history] == [False, True, False, True, True]
    validated = [r for r in history if r["val_f1"] is not None]
    assert result["timing"]["best_epoch"] == _kept(validated, "val_f1")
    header = (tmp_path / "r" / "logs" / "metrics.csv").read_text().splitlines()[0]
    assert "val_f1" in header.split(",")


def test_eval_every_zero_is_refused() -> None:
    with pytest.raises(SnapfitError, match="eval_every"):
        TrainConfig(eval_every=0)
