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
import hashlib
import json
import os
from pathlib import Path
from typing import Any

from snapfit.dataset.lock import LOCK_NAME, _why, reader_lock, writer_lock  # noqa: F401
from snapfit.errors import SnapfitError, ValidationError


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
