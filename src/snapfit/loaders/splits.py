"""Trial-level splits: every window of a trial lands in the same split.

* ``random``: 80/10/10 stratified by part. ``seed: null`` uses the split column
  stored with the dataset (written by the store with the same rule); an integer
  seed redraws it with the store's own rule (``assign_splits``).
* ``kfold``: ``k`` folds stratified by part; fold ``fold`` is the test set, a
  stratified ``val_fraction`` of the rest is validation.
* ``lopo``: leave one part out (test = all trials of ``part``).
* ``cross_robot``: train/val on ``train_robot``, test on ``test_robot``.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pyarrow as pa

from snapfit.dataset.store import assign_splits
from snapfit.errors import SnapfitError
from snapfit.loaders.config import KINDS, SplitSpec  # noqa: F401  (defined there, used here)


def _per_part_permutation(trials: pd.DataFrame, seed: int) -> list[np.ndarray]:
    """For each part (sorted), its trial ids in a seeded random order."""
    out = []
    for part in sorted(trials["part"].unique()):
        ids = np.sort(trials.loc[trials["part"] == part, "trial_id"].to_numpy())
        rng = np.random.default_rng([seed, sum(map(ord, part)), 11])
        out.append(ids[rng.permutation(len(ids))])
    return out


def _carve_val(trials: pd.DataFrame, ids: np.ndarray, frac: float, seed: int) -> np.ndarray:
    """A stratified ``frac`` of ``ids``; at least one trial overall when rounding per part
    leaves none (small data), taken from the part with the most trials left (it keeps one)."""
    sub = trials[trials["trial_id"].isin(ids)]
    perms = _per_part_permutation(sub, seed + 1)
    sizes = [int(round(frac * len(p))) for p in perms]
    if sum(sizes) == 0:
        spare = [k for k, p in enumerate(perms) if len(p) >= 2]
        if spare:
            sizes[max(spare, key=lambda k: (len(perms[k]), -k))] = 1
    val = [p[:n] for p, n in zip(perms, sizes, strict=True)]
    return np.concatenate(val) if val else np.empty(0, np.int64)


def split_trials(trials: pd.DataFrame, spec: SplitSpec) -> dict[str, np.ndarray]:
    """Trial ids of ``train``, ``val`` and ``test`` (sorted, disjoint)."""
    all_ids = trials["trial_id"].to_numpy()
    seed = 0 if spec.seed is None else int(spec.seed)
    if spec.name == "random":
        if spec.seed is None:
            col = trials["split"].to_numpy()
        else:
            table = pa.table(
                {
                    "trial_id": all_ids,
                    "part": trials["part"].to_numpy(),
                    "split": [""] * len(all_ids),
                }
            )
            col = np.asarray(assign_splits(table, seed))
        out = {s: all_ids[col == s] for s in ("train", "val", "test")}
    else:
        if spec.name == "kfold":
            if not 0 <= spec.fold < spec.k:
                raise SnapfitError(f"kfold: fold must be in 0..{spec.k - 1}, got {spec.fold}")
            test = np.concatenate(
                [p[spec.fold :: spec.k] for p in _per_part_permutation(trials, seed)]
            )
        elif spec.name == "lopo":
            parts = sorted(trials["part"].unique())
            if spec.part not in parts:
                raise SnapfitError(f"lopo: part must be one of {parts}, got {spec.part!r}")
            test = all_ids[trials["part"].to_numpy() == spec.part]
        else:
            robots = trials["robot"].to_numpy()
            for r in (spec.train_robot, spec.test_robot):
                if r not in set(robots):
                    raise SnapfitError(
                        f"cross_robot: no trials of robot {r!r} (dataset has {sorted(set(robots))})"
                    )
            test = all_ids[robots == spec.test_robot]
            all_ids = all_ids[robots == spec.train_robot]
        rest = np.setdiff1d(all_ids, test)
        val = _carve_val(trials, rest, spec.val_fraction, seed)
        out = {"train": np.setdiff1d(rest, val), "val": val, "test": test}
    out = {k: np.sort(v.astype(np.int64)) for k, v in out.items()}
    for k, v in out.items():
        if len(v) == 0:
            raise SnapfitError(
                f"split {spec.name!r} leaves the {k} set empty ({len(trials)} trial(s); "
                "snapfit eval can use subset=all, which needs no split)"
            )
    for line in split_notes(trials, out):
        if line not in _SAID:  # once per process: train and eval call this per run
            _SAID.add(line)
            print(f"note: split {spec.name!r}: {line}")
    return out


_SAID: set[str] = set()


def split_notes(trials: pd.DataFrame, out: dict[str, np.ndarray]) -> list[str]:
    """One line naming the parts without a trial in some split (small data), else none."""
    from snapfit.dataset.store import split_notes as notes

    where = {int(t): k for k, v in out.items() for t in v}
    ids = trials["trial_id"].astype(int).tolist()
    keep = [i for i, t in enumerate(ids) if t in where]
    parts = [str(trials["part"].iloc[i]) for i in keep]
    return notes(parts, [where[ids[i]] for i in keep])
