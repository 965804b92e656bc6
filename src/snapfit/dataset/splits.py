"""The stored train/val/test split: per part, a seeded permutation cut 80/10/10, with at
least one val and one test trial over the whole dataset when it has enough trials."""

from __future__ import annotations

import numpy as np
import pyarrow as pa

from snapfit.dataset.schema import SPLITS


def split_counts(n: dict[str, int], fractions, have: dict[str, int]) -> dict[str, list[int]]:
    """[n_train, n_val, n_test] per part: each part's share rounded, then, if that leaves
    the whole dataset without a val or a test trial (small data: 4 trials a part round to
    0 and 0), one is taken from the part with the most training trials left, keeping at
    least one training trial in every part where it can (and one overall).
    ``have``: trials already given each split."""
    out = {}
    for part in sorted(n):
        k = n[part]
        n_val, n_test = int(round(fractions[1] * k)), int(round(fractions[2] * k))
        out[part] = [k - n_val - n_test, n_val, n_test]
    for col, name in ((2, "test"), (1, "val")):
        if have.get(name, 0) + sum(v[col] for v in out.values()) > 0:
            continue
        # prefer a part that keeps a training trial; else any, while one trains overall
        spare = [p for p in sorted(out) if out[p][0] >= 2]
        if not spare and have.get("train", 0) + sum(v[0] for v in out.values()) >= 2:
            spare = [p for p in sorted(out) if out[p][0] >= 1]
        if spare:
            p = max(spare, key=lambda q: (out[q][0], q))
            out[p][0] -= 1
            out[p][col] += 1
    return out


def assign_splits(trials: pa.Table, seed: int, fractions=(0.8, 0.1, 0.1)) -> list[str]:
    """Default split column: per part, a seeded permutation cut 80/10/10 (``split_counts``:
    at least one val and one test trial overall whenever there are enough trials).

    Deterministic given the set of trials; the loaders offer the other splits.
    """
    parts = trials.column("part").to_pylist()
    ids = trials.column("trial_id").to_pylist()
    given = trials.column("split").to_pylist()
    out = list(given)
    todo = {part: [i for i, p in enumerate(parts) if p == part and not given[i]] for part in parts}
    have = {s: sum(1 for g in given if g == s) for s in SPLITS}
    counts = split_counts({p: len(v) for p, v in todo.items()}, fractions, have)
    for part in sorted(todo):
        idx = sorted(todo[part], key=lambda i: ids[i])
        rng = np.random.default_rng([seed, sum(map(ord, part))])
        order = rng.permutation(len(idx))
        _, n_val, n_test = counts[part]
        for rank, k in enumerate(order):
            split = "test" if rank < n_test else "val" if rank < n_test + n_val else "train"
            out[idx[k]] = split
    assert all(s in SPLITS for s in out)
    return out


def split_notes(parts: list[str], splits: list[str]) -> list[str]:
    """One line naming the parts too small for a trial in every split (empty if none)."""
    short = []
    for part in sorted(set(parts)):
        got = [s for p, s in zip(parts, splits, strict=True) if p == part]
        if any(got.count(s) == 0 for s in SPLITS):
            counts = "/".join(str(got.count(s)) for s in SPLITS)
            short.append(f"{part} ({counts})")
    if not short:
        return []
    return [
        f"{len(short)} part(s) too small for a trial in every split (train/val/test): "
        + ", ".join(short)
        + "; the dataset as a whole gets at least one val and one test trial (from 3 trials)"
    ]
