"""``snapfit merge out=DIR sources=[A,B,...]``: one dataset from several, without re-encoding.

The sources' Parquet data files are moved (``mode=move``, ``os.replace``) or hard-linked
(``mode=link``: the sources stay intact) into the new dataset's
``data/chunk-XXX/file-XXX.parquet`` layout, numbered in trial-id order; only new metadata is
written (``meta/trials.parquet`` with each trial's new file, ``meta/info.json`` with the
counts, the checksums the sources' info.json recorded, and ``provenance.writes[-1].sources``
listing every source). Both need the sources on the filesystem of ``out``.

Steps, so that nothing is half-written or lost:
1. every source is checked (``validate``: format, checksums, contents; ``verify=false``
   keeps only the cheap checks) under its lock, and so are the channel tables (equal) and
   trial ids (disjoint), before anything moves;
2. the dataset is built in ``.<out name>.merging`` next to ``out``; the planned moves are
   written to its ``.snapfit-merge.json`` before the first one, so a merge killed part-way
   is undone (the files moved back) by the next merge into the same ``out``; an error
   undoes them at once;
3. the result is validated and renamed to ``out``; a moved-from source then has its
   metadata removed (it holds no data any more) and its directory too once it is empty.

Trial ids are kept: the data files hold them, so shifting ids would mean rewriting the data
(``snapfit.benchmarks.datasets.merge_datasets`` does that, through the writer).
``splits=reassign`` (default) draws the default seeded 80/10/10 per part over the merged
trials (the first source's split seed), exactly what one writer of all the trials would
have drawn; ``splits=keep`` keeps each trial's split from its source.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq
from omegaconf import MISSING

from snapfit.dataset.atomic import fsync_dir, read_json, write_json_atomic
from snapfit.dataset.card import CARD
from snapfit.dataset.journal import JOURNAL
from snapfit.dataset.lock import LOCK_NAME, reader_lock, writer_lock
from snapfit.dataset.schema import TRIAL_SCHEMA, channels_from_table
from snapfit.dataset.store import FILES_PER_CHUNK, switch_meta, write_meta
from snapfit.errors import SnapfitError

MODES = ("move", "link")
SPLIT_MODES = ("reassign", "keep")
MERGE_JOURNAL = ".snapfit-merge.json"
JOURNAL_FORMAT = "snapfit-merge/1"


@dataclass
class MergeConf:
    """Schema of ``conf/merge.yaml`` (values there; types and ranges here)."""

    out: str = MISSING
    sources: list[str] = MISSING
    mode: str = MISSING
    splits: str = MISSING
    verify: bool = MISSING

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise SnapfitError(f"mode must be move or link, not {self.mode!r}")
        if self.splits not in SPLIT_MODES:
            raise SnapfitError(f"splits must be reassign or keep, not {self.splits!r}")
        if self.sources is not MISSING and not self.sources:
            raise SnapfitError("sources must name at least one dataset")


def store() -> None:
    """Register the schema in hydra's ConfigStore (``snapfit.schemas`` calls it)."""
    from hydra.core.config_store import ConfigStore

    ConfigStore.instance().store(name="merge_schema", node=MergeConf)


@dataclass
class _Source:
    path: Path
    info: dict[str, Any]
    trials: pa.Table

    @property
    def first_id(self) -> int:
        ids = self.trials.column("trial_id").to_pylist()
        return min(ids) if ids else sys.maxsize


def merge(
    sources: list[str | Path],
    out: str | Path,
    *,
    mode: str = "move",
    splits: str = "reassign",
    verify: bool = True,
    provenance: dict[str, Any] | None = None,
    allow_empty_out: bool = False,
) -> dict[str, Any]:
    """Merge ``sources`` into the new dataset ``out`` (see the module docstring); return
    its info.json. ``provenance``: this write's record (default: ``snapfit merge``), to
    which the source listing is added. ``allow_empty_out``: ``out`` may be an empty dir."""
    if mode not in MODES or splits not in SPLIT_MODES:
        raise SnapfitError(f"bad merge mode {mode!r} / splits {splits!r}")
    out = Path(out).absolute()
    paths = [Path(s).absolute() for s in sources]
    if not paths:
        raise SnapfitError("sources must name at least one dataset")
    _check_out(out, paths, allow_empty_out)
    tmp = out.parent / f".{out.name}.merging"
    with _merge_lock(out), contextlib.ExitStack() as locks:
        recover(tmp)
        loaded = [_load(p, locks, mode, verify) for p in paths]
        _check_compatible(loaded)
        _check_same_fs(loaded, out)
        loaded.sort(key=lambda s: s.first_id)
        moves: list[list[str]] = []
        try:
            info = _build(tmp, loaded, mode, splits, provenance, moves)
            if verify:
                from snapfit.dataset.validate import validate

                validate(tmp)
            os.rename(tmp, out)  # out absent (or, allow_empty_out, an empty dir)
            fsync_dir(out.parent)
        except BaseException:
            _abort(tmp, moves, mode)
            raise
        (out / MERGE_JOURNAL).unlink(missing_ok=True)
        if mode == "move":
            for s in loaded:
                _retire(s.path)
    return info


# -- checks -------------------------------------------------------------------------------
def _check_out(out: Path, paths: list[Path], allow_empty_out: bool) -> None:
    from snapfit.dataset.guard import check_out_dir

    check_out_dir(out)
    if out.exists() and not (allow_empty_out and out.is_dir() and not any(out.iterdir())):
        raise SnapfitError("already exists; merge writes a new dataset, choose a new out=", out)
    seen: set[Path] = set()
    for p in paths:
        if p.resolve() in seen:
            raise SnapfitError("is given twice in sources=", p)
        seen.add(p.resolve())
        if out.resolve().is_relative_to(p.resolve()):
            raise SnapfitError("out= lies inside this source; choose out= elsewhere", p)


def _load(path: Path, locks: contextlib.ExitStack, mode: str, verify: bool) -> _Source:
    from snapfit.dataset.guard import _cheap_check
    from snapfit.dataset.validate import read_info, validate

    read_info(path)  # not a dataset: said before a lock file lands in it
    # a move empties the source: nobody may append meanwhile; a link only reads it
    locks.enter_context(writer_lock(path) if mode == "move" else reader_lock(path))
    if verify:
        info = validate(path, locked=True)
    else:
        info = read_info(path)
        _cheap_check(path, info)
    trials = pq.read_table(path / "meta" / "trials.parquet").cast(TRIAL_SCHEMA)
    return _Source(path, info, trials)


def _check_compatible(loaded: list[_Source]) -> None:
    first = loaded[0]
    channels = channels_from_table(first.info["channels"])
    owner: dict[int, Path] = {}
    for s in loaded:
        if channels_from_table(s.info["channels"]) != channels:
            raise SnapfitError(
                f"its channel table differs from that of {first.path}; cannot merge", s.path
            )
        if float(s.info["sample_rate_hz"]) != float(first.info["sample_rate_hz"]):
            raise SnapfitError(f"its sample rate differs from that of {first.path}", s.path)
        for tid in s.trials.column("trial_id").to_pylist():
            if tid in owner:
                raise SnapfitError(
                    f"trial ids overlap: trial {tid} is in {owner[tid]} too "
                    "(merge keeps trial ids; give sources with disjoint ids)",
                    s.path,
                )
            owner[tid] = s.path


def _check_same_fs(loaded: list[_Source], out: Path) -> None:
    anchor = out.parent
    while not anchor.exists():  # out= may lie in folders not made yet
        anchor = anchor.parent
    dev = anchor.stat().st_dev
    for s in loaded:
        if s.path.stat().st_dev != dev:
            raise SnapfitError(
                f"is on another filesystem than {out.parent}; a move or hard link cannot "
                "cross filesystems (copy the source next to out= first)",
                s.path,
            )


# -- building -----------------------------------------------------------------------------
def _plan(tmp: Path, loaded: list[_Source]) -> tuple[list[list[str]], list[dict], dict]:
    """(moves [src, dst], trial rows with their new file, known file entries)."""
    moves, rows, files = [], [], {}
    index = 0
    for s in loaded:
        by_file: dict[str, list[dict[str, Any]]] = {}
        for r in s.trials.to_pylist():
            by_file.setdefault(r["file"], []).append(r)
        for old in sorted(by_file, key=lambda f: min(r["trial_id"] for r in by_file[f])):
            rel = f"data/chunk-{index // FILES_PER_CHUNK:03d}/file-{index:03d}.parquet"
            index += 1
            moves.append([str(s.path / old), str(tmp / rel)])
            entry = s.info["files"][old]
            files[rel] = {"sha256": entry["sha256"], "bytes": entry["bytes"]}
            rows += [{**r, "file": rel} for r in by_file[old]]
        audio = s.path / "audio"
        for r in s.trials.to_pylist():
            wav = audio / f"trial-{r['trial_id']:06d}.npz"
            if wav.is_file():
                moves.append([str(wav), str(tmp / "audio" / wav.name)])
    return moves, rows, files


def _build(tmp, loaded, mode, splits, provenance, moves) -> dict[str, Any]:
    planned, rows, files = _plan(tmp, loaded)
    if splits == "reassign":
        rows = [{**r, "split": ""} for r in rows]
    tmp.mkdir(parents=True)
    write_json_atomic(
        tmp / MERGE_JOURNAL, {"format": JOURNAL_FORMAT, "mode": mode, "moves": planned}
    )
    for src, dst in planned:  # the journal lists them first: a kill is undone next time
        Path(dst).parent.mkdir(parents=True, exist_ok=True)
        moves.append([src, dst])
        if mode == "move":
            os.replace(src, dst)
        else:
            os.link(src, dst)
    for d in {Path(dst).parent for _, dst in planned}:
        fsync_dir(d)
    record = dict(provenance or {"generator": "snapfit merge"})
    record["merge"] = {"mode": mode, "splits": splits}
    record["sources"] = [_listing(s) for s in loaded]
    first = loaded[0].info
    meta_dir, info = write_meta(
        tmp,
        pa.Table.from_pylist(rows, schema=TRIAL_SCHEMA),
        channels_from_table(first["channels"]),
        files=files,
        provenance={"writes": [record]},
        split_seed=int(first["split"]["seed"]),
        generation=1,
    )
    switch_meta(tmp, meta_dir)
    return info


def _listing(s: _Source) -> dict[str, Any]:
    ids = s.trials.column("trial_id").to_pylist()
    return {
        "path": str(s.path),
        "trials": len(ids),
        "trial_ids": [min(ids), max(ids)] if ids else [],
        "files": s.info["counts"]["files"],
        "provenance": s.info.get("provenance"),
    }


# -- undoing, recovering, retiring -------------------------------------------------------
def _abort(tmp: Path, moves: list[list[str]], mode: str) -> None:
    _undo(moves, mode)
    shutil.rmtree(tmp, ignore_errors=True)


def _undo(moves: list[list[str]], mode: str) -> None:
    """Put moved files back where they came from (links need nothing: the copy goes)."""
    if mode != "move":
        return
    for src, dst in reversed(moves):
        if Path(dst).exists() and not Path(src).exists():
            Path(src).parent.mkdir(parents=True, exist_ok=True)
            os.replace(dst, src)


def recover(tmp: Path) -> None:
    """Undo a merge that was killed while building ``tmp``, then remove ``tmp``."""
    if not tmp.exists():
        return
    journal = tmp / MERGE_JOURNAL
    if journal.is_file():
        doc = read_json(journal, "merge journal", JOURNAL_FORMAT)
        _undo(doc["moves"], doc["mode"])
        print(f"snapfit: {tmp}: undid an interrupted merge (files moved back)", file=sys.stderr)
    shutil.rmtree(tmp)


def _retire(root: Path) -> None:
    """A moved-from source: remove its metadata and emptied dirs (nothing else)."""
    meta = root / "meta"
    if meta.is_symlink():
        target = meta.resolve()
        meta.unlink()
        shutil.rmtree(target, ignore_errors=True)
    elif meta.is_dir():
        shutil.rmtree(meta)
    for name in (JOURNAL, LOCK_NAME):
        (root / name).unlink(missing_ok=True)
    card = root / CARD
    if card.is_symlink() and card.readlink() == Path("meta", CARD):  # the card link, ours
        card.unlink()
    for d in sorted((p for p in root.rglob("*") if p.is_dir()), reverse=True):
        with contextlib.suppress(OSError):
            d.rmdir()  # only if empty
    with contextlib.suppress(OSError):
        root.rmdir()
    if root.exists():
        left = sorted(p.relative_to(root).as_posix() for p in root.iterdir())
        print(
            f"snapfit: {root}: its data was moved; kept the folder for what is not the "
            f"dataset's ({', '.join(left[:3])}{' ...' if len(left) > 3 else ''})",
            file=sys.stderr,
        )


@contextlib.contextmanager
def _merge_lock(out: Path):
    if not out.parent.is_dir():  # nothing there to race for (nor to write on bad input)
        yield
        return
    path = out.parent / f".{out.name}.merge.lock"
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise SnapfitError("another snapfit merge is writing this out= now", out) from None
    try:
        yield
    finally:
        with contextlib.suppress(OSError):
            path.unlink()  # ours: we hold the lock
        os.close(fd)


def main(cfg) -> None:
    sources = [str(s) for s in cfg.sources]
    info = merge(sources, str(cfg.out), mode=cfg.mode, splits=cfg.splits, verify=cfg.verify)
    c = info["counts"]
    how = "moved" if cfg.mode == "move" else "hard-linked"
    print(
        f"{cfg.out}: merged {len(sources)} datasets — {c['trials']} trials, {c['samples']} "
        f"samples, {c['files']} data files {how} (none re-encoded), outcomes {c['by_outcome']}"
    )
