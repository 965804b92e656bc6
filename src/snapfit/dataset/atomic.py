"""Write-then-rename helpers, so a crash never leaves a half-written file in place."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from pathlib import Path
from typing import Any


def fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def temp_sibling(path: Path) -> Path:
    """A hidden name in the same directory (so the rename is atomic, and
    globs such as ``data/**/*.parquet`` never see it)."""
    return path.with_name(f".{path.name}.{os.getpid()}.partial")


def replace_into(tmp: Path, final: Path) -> None:
    with open(tmp, "rb") as f:
        os.fsync(f.fileno())
    os.replace(tmp, final)
    fsync_dir(final.parent)


def write_bytes_atomic(path: Path, payload: bytes) -> None:
    tmp = temp_sibling(path)
    tmp.write_bytes(payload)
    replace_into(tmp, path)


def _json_default(x: Any) -> Any:
    """numpy scalars as numbers; anything else JSON cannot hold (a Path ...) as its str."""
    item = getattr(x, "item", None)
    return item() if callable(item) else str(x)


def to_json(obj: Any) -> str:
    """snapfit's one JSON format (info.json, metrics.json, summary.json ...)."""
    return json.dumps(obj, indent=2, sort_keys=True, default=_json_default) + "\n"


def write_json_atomic(path: Path, obj: Any) -> None:
    write_bytes_atomic(path, to_json(obj).encode())


def replace_dir(src: Path, dst: Path) -> None:
    """Move a finished directory into place; an old one is swapped out, then removed."""
    if dst.exists():
        old = dst.with_name(f".{dst.name}.old-{os.getpid()}")
        os.replace(dst, old)
        os.replace(src, dst)
        shutil.rmtree(old, ignore_errors=True)
    else:
        os.replace(src, dst)


def sha256_file(path: Path, bufsize: int = 1 << 20) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while chunk := f.read(bufsize):
            h.update(chunk)
    return h.hexdigest()


def write_text_atomic(path: Path, text: str) -> None:
    write_bytes_atomic(path, text.encode())


def save_figure_atomic(fig: Any, path: Path, **savefig: Any) -> Path:
    """A matplotlib figure as a PNG, renamed into place, then closed."""
    import matplotlib.pyplot as plt

    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.partial.png")  # savefig wants the suffix
    fig.savefig(tmp, **{"dpi": 110, "format": "png", **savefig})
    plt.close(fig)
    replace_into(tmp, path)
    return path


def read_json(path: Path, what: str, fmt: str | None = None) -> Any:
    """A JSON file a writer here made (of format ``fmt``: its "format" field), or one line
    naming the file and what is wrong."""
    from snapfit.errors import SnapfitError

    if not path.is_file():
        raise SnapfitError(f"not a {what} (no {path.name})", path.parent)
    try:
        doc = json.loads(path.read_text())
    except json.JSONDecodeError as e:
        raise SnapfitError(f"{path.name} is not valid JSON ({e.msg})", path) from None
    except (OSError, UnicodeDecodeError) as e:
        raise SnapfitError(f"{path.name} is unreadable ({e})", path) from None
    if fmt is not None and (not isinstance(doc, dict) or doc.get("format") != fmt):
        found = doc.get("format") if isinstance(doc, dict) else None
        raise SnapfitError(f"unknown {what} format {found!r} (expected {fmt!r})", path)
    return doc
