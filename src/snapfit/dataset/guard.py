"""Guards around datasets and output paths: the writer lock, the integrity check
readers run before work starts, and the out= checks every command makes first.

- ``writer_lock(root)``: an exclusive ``fcntl.flock`` on ``root/.snapfit.lock``
  held for a whole append (load, stage, commit). A second writer says it is
  waiting, then waits up to ``$SNAPFIT_LOCK_TIMEOUT`` s (default 600) and fails
  with one line. Readers take the same lock shared while they read ``meta/``, so
  they never see one generation's info.json with another's trials.parquet.
- ``check_integrity(root)``: cheap checks (format, listed files present with the
  listed sizes) every time; the full ``validate`` (sha256, contents) when the
  dataset was never verified on this machine or any listed file changed since.
  The stamp is keyed by each file's size, mtime, ctime and inode (ctime cannot be
  set back by a user, so an edit with a restored mtime still re-verifies).
- ``check_out_dir(path)`` / ``check_out_file(path)``: out= is writable, not a
  file, not a symlink loop — checked before the work, not after it.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import hashlib
import json
import os
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from snapfit.errors import SnapfitError, ValidationError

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


def _stamp_dir() -> Path:
    for var in ("SNAPFIT_CACHE", "SNAPFIT_DATA"):
        if os.environ.get(var):
            return Path(os.environ[var]) / "verified"
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "snapfit" / "verified"


def _fingerprint(root: Path, info: dict[str, Any]) -> list[list[Any]]:
    """(name, size, mtime, ctime, inode) of info.json and every listed file."""
    out = []
    for rel in ["meta/info.json", *sorted(info["files"])]:
        st = (root / rel).stat()
        out.append([rel, st.st_size, st.st_mtime_ns, st.st_ctime_ns, st.st_ino])
    return out


def _cheap_check(root: Path, info: dict[str, Any]) -> None:
    for rel, entry in info["files"].items():
        p = root / rel
        if not p.is_file():
            raise ValidationError("listed in meta/info.json but missing", p)
        if p.stat().st_size != entry.get("bytes"):
            raise ValidationError(
                f"has {p.stat().st_size} bytes, meta/info.json says {entry.get('bytes')}", p
            )


def check_integrity(root: str | Path) -> dict[str, Any]:
    """Raise ValidationError (one line) unless ``root`` is an intact dataset; return info."""
    from snapfit.dataset.validate import read_info, validate

    root = Path(root)
    with reader_lock(root):
        info = read_info(root)
        _cheap_check(root, info)
        key = hashlib.sha256(str(root.resolve()).encode()).hexdigest()[:24]
        stamp = _stamp_dir() / f"{key}.json"
        fp = _fingerprint(root, info)
        try:
            if json.loads(stamp.read_text()) == fp:
                return info
        except (OSError, ValueError):
            pass
        info = validate(root, locked=True)
        with contextlib.suppress(OSError):  # a read-only cache only costs a re-check next time
            from snapfit.dataset.atomic import write_json_atomic

            stamp.parent.mkdir(parents=True, exist_ok=True)
            write_json_atomic(stamp, fp)
    return info


# -- out= paths ---------------------------------------------------------------------------


def _why(e: OSError) -> str:
    if e.errno == errno.ELOOP:
        return "a symlink loop"
    return e.strerror or e.__class__.__name__


def check_out_dir(path: str | Path, what: str = "out=") -> Path:
    """Make sure ``path`` is (or can become) a writable directory; raise one line if not.

    Nothing is created: the probe file goes into ``path`` or, if it does not exist
    yet, into its nearest existing parent (a probe, not ``os.access``: root passes
    every access check yet cannot write to /sys or a read-only mount)."""
    p = Path(path)
    try:
        os.stat(p)  # ELOOP for a symlink loop
        exists = True
    except FileNotFoundError:
        exists = False
    except OSError as e:
        raise SnapfitError(f"{what} cannot be used ({_why(e)})", p) from None
    if exists and not p.is_dir():
        raise SnapfitError(f"{what} is a file, not a directory", p)
    probe_in = p
    while not probe_in.exists():
        if probe_in.is_symlink():
            raise SnapfitError(f"{what} lies under a dangling symlink", probe_in)
        probe_in = probe_in.parent
    if not probe_in.is_dir():
        raise SnapfitError(f"{what} lies under a file, not a directory", probe_in)
    probe = probe_in / f".snapfit-probe.{os.getpid()}"
    try:
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as e:
        raise SnapfitError(f"{what} is not writable ({_why(e)})", p) from None
    return p


def check_out_file(path: str | Path, what: str = "out=") -> Path:
    """A file to be written: its directory must be writable and it may not be a directory."""
    p = Path(path)
    try:
        os.stat(p)
    except FileNotFoundError:
        pass
    except OSError as e:
        raise SnapfitError(f"{what} cannot be written ({_why(e)})", p) from None
    if p.is_dir():
        raise SnapfitError(f"{what} is a directory, not a file", p)
    check_out_dir(p.parent, f"the directory of {what}")
    return p
