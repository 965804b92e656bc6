"""Writing snapfit/1 datasets: append trials, commit metadata atomically.

Commit protocol (the reason ``meta`` is a symlink):
1. new data files are written under hidden temp names, then renamed to new,
   never-reused names ``data/chunk-XXX/file-XXX.parquet`` (old files are never touched);
2. the complete new metadata (``trials.parquet``, the card ``README.md``, then
   ``info.json``) is written into a fresh ``.meta-<generation>/`` directory;
3. ``meta`` is switched to it with one atomic ``rename(2)`` of a symlink.
Before step 3 the directory either has no ``meta`` (a new dataset: it does not
validate) or still has the old, complete metadata (an append: the old trials
validate unchanged; the unlisted new data files are named in ``.snapfit-journal.json``,
written before the renames, so the next writer removes exactly those).
The whole append runs under the dataset's exclusive lock (``guard.writer_lock``);
readers hold it shared while they read ``meta/``. A writer never removes a file it
cannot prove it wrote (its hidden staging names, its journal's list), and a new
dataset is only ever created in an absent or empty directory.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from snapfit import __version__
from snapfit.dataset.atomic import (
    fsync_dir,
    sha256_file,
    temp_sibling,
    write_json_atomic,
    write_text_atomic,
)
from snapfit.dataset.card import CARD, card_text, link_root_card
from snapfit.dataset.journal import JOURNAL, is_staging_name, journal_files
from snapfit.dataset.lock import LOCK_NAME, writer_lock
from snapfit.dataset.schema import (
    FORMAT_VERSION,
    SAMPLE_RATE_HZ,
    TRIAL_SCHEMA,
    Channel,
    Trial,
    channel_table,
    channels_from_table,
    data_schema,
)
from snapfit.dataset.splits import assign_splits, split_notes  # noqa: F401  (re-exported)
from snapfit.errors import SnapfitError
from snapfit.provenance import git_sha  # noqa: F401  (moved; re-exported for old callers)

FILES_PER_CHUNK = 1000
PARQUET_OPTIONS: dict[str, Any] = dict(
    compression="zstd", compression_level=3, use_dictionary=False, write_statistics=True
)
NAN_POLICY = {
    "nan": "forbidden in every column",
    "null": "allowed only in channels marked nullable (absent sensor, ingest gap)",
}


def _foreign_entries(root: Path) -> list[Path]:
    """What in ``root`` is neither ours (lock, journal, staging) nor an empty directory."""
    out = []
    for p in sorted(root.rglob("*")):
        rel = p.relative_to(root)
        if rel.parts[0] in (LOCK_NAME, JOURNAL) or any(is_staging_name(x) for x in rel.parts):
            continue
        if p.is_dir() and not p.is_symlink():
            continue
        out.append(p)
    return out


def check_new_dataset_dir(path: str | Path) -> None:
    """Refuse ``path`` as a new dataset unless it is absent, empty, or holds only what
    an interrupted snapfit write left (cheap; the writer repeats it under the lock)."""
    root = Path(path)
    if (root / "meta" / "info.json").exists():
        return  # an existing dataset: the writer validates it
    if root.exists() and not root.is_dir():
        raise SnapfitError("out= is a file, not a directory", root)
    if not root.is_dir():
        return
    unfinished = journal_files(root)
    foreign = [
        p for p in _foreign_entries(root) if p.relative_to(root).as_posix() not in unfinished
    ]
    if foreign:
        rel = foreign[0].relative_to(root).as_posix()
        raise SnapfitError(
            f"is not empty and not a snapfit dataset (no meta/info.json; it holds {rel!r}"
            + (f" and {len(foreign) - 1} more" if len(foreign) > 1 else "")
            + "); choose a new or empty out=",
            root,
        )


def trial_table(trials: list[Trial], channels: list[Channel]) -> pa.Table:
    """Concatenate trials into one Arrow table sorted by (trial_id, t)."""
    n_total = sum(t.n_samples for t in trials)
    cols: dict[str, Any] = {
        "trial_id": np.concatenate(
            [np.full(t.n_samples, t.meta.trial_id, np.int64) for t in trials]
        )
        if trials
        else np.empty(0, np.int64),
        "t": np.concatenate([np.arange(t.n_samples) / SAMPLE_RATE_HZ for t in trials])
        if trials
        else np.empty(0),
    }
    arrays = [pa.array(cols["trial_id"]), pa.array(cols["t"])]
    for ch in channels:
        parts = []
        for tr in trials:
            v = tr.data.get(ch.name)
            if v is None:
                if not ch.nullable:
                    raise SnapfitError(f"trial {tr.meta.trial_id} lacks channel {ch.name!r}")
                v = np.full(tr.n_samples, np.nan, np.float32)
            v = np.asarray(v, dtype=np.float32)
            if v.shape != (tr.n_samples,):
                raise SnapfitError(
                    f"trial {tr.meta.trial_id}: channel {ch.name!r} has shape {v.shape}, "
                    f"expected ({tr.n_samples},)"
                )
            if not ch.nullable and not np.isfinite(v).all():
                raise SnapfitError(
                    f"trial {tr.meta.trial_id}: channel {ch.name!r} holds NaN/inf "
                    "but is not nullable"
                )
            parts.append(v)
        values = np.concatenate(parts) if parts else np.empty(0, np.float32)
        mask = np.isnan(values) if ch.nullable else None
        arrays.append(pa.array(values, type=pa.float32(), mask=mask))
    assert all(len(a) == n_total for a in arrays)
    return pa.Table.from_arrays(arrays, schema=data_schema(channels))


class DatasetWriter:
    """Create a dataset or append trials to one; nothing is visible until ``commit``.

    >>> with DatasetWriter(path, channels) as w:
    ...     for trial in trials:
    ...         w.add(trial)

    Leaving the ``with`` block by an exception discards the staged files.
    """

    def __init__(
        self,
        path: str | Path,
        channels: list[Channel] | None = None,
        *,
        trials_per_file: int = 64,
        provenance: dict[str, Any] | None = None,
        split_seed: int = 0,
    ) -> None:
        self.path = Path(path)
        self.trials_per_file = trials_per_file
        self.provenance = dict(provenance or {})
        self.split_seed = split_seed
        self.split_notes: list[str] = []  # set by commit: parts too small for every split
        self._buffer: list[Trial] = []
        self._staged: list[tuple[Path, Path]] = []  # (tmp, final)
        self._new_rows: list[dict[str, Any]] = []
        # The lock is held from before the metadata is read until the commit (or the
        # discard): two appends can then never interleave.
        self._lock: contextlib.ExitStack | None = None
        if not (self.path / "meta" / "info.json").exists():
            check_new_dataset_dir(self.path)  # before the lock file lands in a user's folder
        self._lock = contextlib.ExitStack()
        try:
            self._lock.enter_context(writer_lock(self.path))
            self._remove_own_leftovers()
            self._old = self._load_existing()
            self._setup(channels)
        except BaseException:
            self.close()
            raise

    def _setup(self, channels: list[Channel] | None) -> None:
        if self._old is not None:
            old_channels = channels_from_table(self._old["info"]["channels"])
            if channels is not None and channels != old_channels:
                raise SnapfitError("cannot append: channel table differs", self.path)
            self.channels = old_channels
            self.split_seed = self._old["info"]["split"]["seed"]
        elif channels is None:
            raise SnapfitError("a new dataset needs a channel table", self.path)
        else:
            self.channels = list(channels)
        self._ids = set(self._old["trials"].column("trial_id").to_pylist()) if self._old else set()
        self._next_file = self._first_free_file_index()

    # -- reading what is there -------------------------------------------------
    def _load_existing(self) -> dict[str, Any] | None:
        meta = self.path / "meta"
        if not (meta / "info.json").exists():
            check_new_dataset_dir(self.path)
            return None
        from snapfit.dataset.validate import validate

        # refuse to append to something broken; we hold the lock already
        info = validate(self.path, locked=True)
        return {"info": info, "trials": pq.read_table(meta / "trials.parquet")}

    def _first_free_file_index(self) -> int:
        listed = set(self._old["info"]["files"]) if self._old else set()
        used = [int(Path(f).stem.split("-")[1]) for f in listed if f.startswith("data/")]
        return max(used, default=-1) + 1

    def _remove_own_leftovers(self) -> None:
        """Remove what an interrupted earlier write left: its staging names and the
        data files its journal lists but the committed metadata does not."""
        if not self.path.is_dir():
            return
        listed = set()
        with contextlib.suppress(OSError, ValueError, KeyError):
            listed = set(json.loads((self.path / "meta" / "info.json").read_text())["files"])
        for rel in journal_files(self.path) - listed:
            (self.path / rel).unlink(missing_ok=True)
        current = (self.path / "meta").resolve().name if (self.path / "meta").is_symlink() else None
        for p in [*self.path.iterdir(), *self.path.glob("data/chunk-*/.*")]:
            if is_staging_name(p.name) and p.name != current:
                if p.is_dir() and not p.is_symlink():
                    shutil.rmtree(p, ignore_errors=True)
                else:
                    p.unlink(missing_ok=True)
        (self.path / JOURNAL).unlink(missing_ok=True)

    # -- editing metadata ------------------------------------------------------
    @property
    def existing_trials(self) -> pa.Table | None:
        """The committed trial table (None for a new dataset)."""
        return self._old["trials"] if self._old else None

    def replace_trial_metadata(self, trials: pa.Table) -> None:
        """Stage an edited trial table (labels, outcomes, extra) for the next commit.

        Where the samples live may not change: trial ids, files, row ranges and
        n_samples must equal the committed ones, so data files stay untouched.
        """
        if self._old is None:
            raise SnapfitError("no committed trials to edit", self.path)
        fixed = ["trial_id", "file", "row_start", "row_stop", "n_samples"]
        old = self._old["trials"].sort_by("trial_id").select(fixed)
        trials = trials.cast(TRIAL_SCHEMA)
        if not trials.sort_by("trial_id").select(fixed).equals(old):
            raise SnapfitError("a metadata edit may not move, add or drop trials", self.path)
        self._old = {**self._old, "trials": trials}

    # -- adding ----------------------------------------------------------------
    def add(self, trial: Trial) -> None:
        tid = int(trial.meta.trial_id)
        if tid in self._ids:
            raise SnapfitError(f"trial_id {tid} is already in the dataset", self.path)
        self._ids.add(tid)
        self._buffer.append(trial)
        if len(self._buffer) >= self.trials_per_file:
            self._flush()

    def _flush(self) -> None:
        if not self._buffer:
            return
        trials = sorted(self._buffer, key=lambda t: t.meta.trial_id)
        self._buffer = []
        index = self._next_file
        self._next_file += 1
        rel = f"data/chunk-{index // FILES_PER_CHUNK:03d}/file-{index:03d}.parquet"
        final = self.path / rel
        final.parent.mkdir(parents=True, exist_ok=True)
        tmp = temp_sibling(final)
        table = trial_table(trials, self.channels)
        # One row group per trial: a per-trial read touches exactly one group.
        try:
            with pq.ParquetWriter(tmp, table.schema, **PARQUET_OPTIONS) as pw:
                start = 0
                for tr in trials:
                    pw.write_table(table.slice(start, tr.n_samples), row_group_size=tr.n_samples)
                    self._new_rows.append(tr.meta.row(tr.n_samples, rel, start))
                    start += tr.n_samples
        except BaseException:
            tmp.unlink(missing_ok=True)  # a full disk must not leave a half file behind
            raise
        self._staged.append((tmp, final))

    # -- committing ------------------------------------------------------------
    def commit(self) -> dict[str, Any]:
        if self._lock is None:
            raise SnapfitError("this writer was already committed or discarded", self.path)
        try:
            return self._commit()
        finally:
            self.close()

    def _commit(self) -> dict[str, Any]:
        self._flush()
        # The journal names the files about to appear, so that after a crash the next
        # writer can prove they are its own leftovers (and remove only those).
        rels = [final.relative_to(self.path).as_posix() for _, final in self._staged]
        write_json_atomic(self.path / JOURNAL, {"pid": os.getpid(), "files": rels})
        for tmp, final in self._staged:
            with open(tmp, "rb") as f:
                os.fsync(f.fileno())
            os.replace(tmp, final)
            fsync_dir(final.parent)
        self._staged = []

        new = pa.Table.from_pylist(self._new_rows, schema=TRIAL_SCHEMA)
        trials = pa.concat_tables([self._old["trials"], new]) if self._old else new
        generation = (self._old["info"]["generation"] + 1) if self._old else 1
        files: dict[str, Any] = dict(self._old["info"]["files"]) if self._old else {}
        provenance = dict(self._old["info"]["provenance"]) if self._old else {}
        if self.provenance:
            provenance["writes"] = [*provenance.get("writes", []), self.provenance]
        meta_dir, info = write_meta(
            self.path,
            trials,
            self.channels,
            files=files,
            provenance=provenance,
            split_seed=self.split_seed,
            generation=generation,
        )
        switch_meta(self.path, meta_dir)
        (self.path / JOURNAL).unlink(missing_ok=True)
        final = pq.read_table(meta_dir / "trials.parquet", columns=["part", "split"])
        self.split_notes = split_notes(
            final.column("part").to_pylist(), final.column("split").to_pylist()
        )
        return info

    def discard(self) -> None:
        for tmp, _ in self._staged:
            tmp.unlink(missing_ok=True)
        self._staged = []
        self._buffer = []
        self.close()

    def close(self) -> None:
        """Release the writer lock (commit and discard do)."""
        if self._lock is not None:
            self._lock.close()
            self._lock = None

    def __del__(self) -> None:
        with contextlib.suppress(Exception):
            self.close()

    def __enter__(self) -> DatasetWriter:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.commit()
        else:
            self.discard()


def write_meta(
    root: Path,
    trials: pa.Table,
    channels: list[Channel],
    *,
    files: dict[str, Any],
    provenance: dict[str, Any],
    split_seed: int,
    generation: int,
) -> tuple[Path, dict[str, Any]]:
    """Write ``root/.meta-<generation>/`` (trials.parquet, then info.json) for ``trials``,
    whose data files are in place already; ``switch_meta`` then makes it the metadata.

    ``files`` holds the entries (sha256, bytes) of data files known already: only the
    others are hashed. Empty splits are drawn (``assign_splits``) with ``split_seed``."""
    trials = trials.cast(TRIAL_SCHEMA).sort_by("trial_id")
    trials = trials.set_column(
        trials.schema.get_field_index("split"),
        "split",
        pa.array(assign_splits(trials, split_seed), pa.string()),
    )
    meta_dir = root / f".meta-{generation:06d}"
    if meta_dir.exists():
        shutil.rmtree(meta_dir)
    meta_dir.mkdir(parents=True)
    pq.write_table(trials, meta_dir / "trials.parquet", **PARQUET_OPTIONS)
    info = _info(root, trials, meta_dir, channels, files, provenance, split_seed, generation)
    # the dataset card, generated from info.json: before info.json, which is written last
    write_text_atomic(meta_dir / CARD, card_text(info))
    write_json_atomic(meta_dir / "info.json", info)
    fsync_dir(meta_dir)
    return meta_dir, info


def _info(root, trials, meta_dir, channels, files, provenance, split_seed, generation):
    files = dict(files)
    files.pop("meta/trials.parquet", None)
    rows_per_file = Counter()
    trials_per_file = Counter()
    for f, n in zip(
        trials.column("file").to_pylist(), trials.column("n_samples").to_pylist(), strict=True
    ):
        rows_per_file[f] += n
        trials_per_file[f] += 1
    for rel in sorted(rows_per_file):
        if rel not in files:
            p = root / rel
            files[rel] = {"sha256": sha256_file(p), "bytes": p.stat().st_size}
        files[rel] = {**files[rel], "rows": rows_per_file[rel], "trials": trials_per_file[rel]}
    tp = meta_dir / "trials.parquet"
    files["meta/trials.parquet"] = {
        "sha256": sha256_file(tp),
        "bytes": tp.stat().st_size,
        "rows": trials.num_rows,
    }
    col = {name: trials.column(name).to_pylist() for name in ("robot", "part", "outcome")}
    provenance = dict(provenance)
    provenance.setdefault("package", f"snapfit {__version__}")
    return {
        "format": FORMAT_VERSION,
        "sample_rate_hz": SAMPLE_RATE_HZ,
        "generation": generation,
        "channels": channel_table(channels),
        "robots": sorted(set(col["robot"])),
        "parts": sorted(set(col["part"])),
        "counts": {
            "trials": trials.num_rows,
            "samples": int(sum(trials.column("n_samples").to_pylist())),
            "files": len(rows_per_file),
            "by_outcome": dict(sorted(Counter(col["outcome"]).items())),
            "by_part": dict(sorted(Counter(col["part"]).items())),
        },
        "split": {"seed": split_seed, "fractions": [0.8, 0.1, 0.1], "stratify": "part"},
        "nan_policy": NAN_POLICY,
        "provenance": provenance,
        "files": dict(sorted(files.items())),
    }


def switch_meta(root: Path, meta_dir: Path) -> None:
    """Make ``meta`` point at ``meta_dir`` with one atomic rename (the commit point)."""
    link = root / "meta"
    if link.is_dir() and not link.is_symlink():
        # A copy made with symlinks dereferenced (tar -h, a download): move the
        # plain directory aside so the symlink protocol applies from now on.
        old = root / f".meta-{meta_dir.name.split('-')[1]}-plain"
        os.rename(link, old)
        link.symlink_to(old.name)
    old_target = link.resolve() if link.is_symlink() else None
    tmp = root / f".meta-link.{os.getpid()}"
    if tmp.is_symlink() or tmp.exists():
        tmp.unlink()
    os.symlink(meta_dir.name, tmp)
    os.replace(tmp, link)  # the commit point
    fsync_dir(root)
    link_root_card(root)  # README.md -> meta/README.md (once; it follows every switch)
    if old_target is not None and old_target != meta_dir.resolve():
        shutil.rmtree(old_target, ignore_errors=True)


def write_dataset(
    path: str | Path, trials: list[Trial], channels: list[Channel], **kw: Any
) -> dict[str, Any]:
    """Write (or append) ``trials`` in one call and return the new info.json."""
    w = DatasetWriter(path, channels, **kw)
    try:
        for tr in trials:
            w.add(tr)
    except BaseException:
        w.discard()
        raise
    return w.commit()
