"""Dataset locks: one writer at a time for a whole append, readers share.

``writer_lock`` takes an exclusive ``flock`` on ``<dataset>/.snapfit.lock`` (a second writer
waits, saying so, up to ``$SNAPFIT_LOCK_TIMEOUT`` s, then fails with one line);
``reader_lock`` a shared one while ``meta/`` is read. Imported by the writer, the reader and
validate alike, so it imports nothing of them.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import os
import sys
import time
from collections.abc import Iterator
from pathlib import Path

from snapfit.errors import SnapfitError

LOCK_NAME = ".snapfit.lock"
POLL_S = 0.05
_HELD: set[str] = set()  # datasets this process holds the writer lock of


# -- locking ------------------------------------------------------------------------------


def _lock_timeout() -> float:
    try:
        return float(os.environ.get("SNAPFIT_LOCK_TIMEOUT", "600"))
    except ValueError:
        return 600.0


@contextlib.contextmanager
def writer_lock(root: Path, timeout_s: float | None = None) -> Iterator[None]:
    """Hold the dataset's exclusive writer lock (creating ``root`` if needed)."""
    root = Path(root)
    try:
        root.mkdir(parents=True, exist_ok=True)
        key = str(root.resolve())
        if key in _HELD:  # flock would make us wait for ourselves
            raise SnapfitError("this process is already writing this dataset", root)
        fd = os.open(root / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as e:
        raise SnapfitError(f"cannot create the dataset here ({_why(e)})", root) from None
    try:
        _acquire(fd, fcntl.LOCK_EX, root, _lock_timeout() if timeout_s is None else timeout_s)
        _HELD.add(key)
        yield
    finally:
        _HELD.discard(key)
        os.close(fd)  # closing releases the lock


def _acquire(fd: int, mode: int, root: Path, timeout_s: float) -> None:
    deadline = time.monotonic() + timeout_s
    told = False
    while True:
        try:
            fcntl.flock(fd, mode | fcntl.LOCK_NB)
            return
        except BlockingIOError:
            pass
        if time.monotonic() >= deadline:
            raise SnapfitError(
                f"another snapfit process is writing this dataset; gave up after {timeout_s:g} s "
                "(set SNAPFIT_LOCK_TIMEOUT to wait longer)",
                root,
            )
        if not told and mode == fcntl.LOCK_EX:
            print(
                f"snapfit: {root}: another snapfit process holds the lock; waiting", file=sys.stderr
            )
            told = True
        # polling (not a blocking flock) keeps the timeout and lets readers in between
        time.sleep(POLL_S)


@contextlib.contextmanager
def reader_lock(root: Path) -> Iterator[None]:
    """Hold the lock shared while reading ``meta/``; no lock file (an old or
    read-only dataset) means nobody writes there with this protocol."""
    try:
        if str(Path(root).resolve()) in _HELD:
            raise OSError("this process holds the writer lock: reading is safe")
        fd = os.open(Path(root) / LOCK_NAME, os.O_RDONLY)
    except OSError:
        yield
        return
    try:
        _acquire(fd, fcntl.LOCK_SH, Path(root), _lock_timeout())
        yield
    finally:
        os.close(fd)


# -- integrity ----------------------------------------------------------------------------


def _why(e: OSError) -> str:
    if e.errno == errno.ELOOP:
        return "a symlink loop"
    return e.strerror or e.__class__.__name__
