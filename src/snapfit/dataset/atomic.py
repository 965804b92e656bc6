"""Write-then-rename helpers, so a crash never leaves a half-written file in place."""

from __future__ import annotations

import hashlib
import json
import os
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


def write_json_atomic(path: Path, obj: Any) -> None:
    write_bytes_atomic(path, (json.dumps(obj, indent=2, sort_keys=True) + "\n").encode())


def sha256_file(path: Path, bufsize: int = 1 << 20) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while chunk := f.read(bufsize):
            h.update(chunk)
    return h.hexdigest()


def write_text_atomic(path: Path, text: str) -> None:
    write_bytes_atomic(path, text.encode())


def save_figure_atomic(fig: Any, path: Path, dpi: int = 110) -> Path:
    """A matplotlib figure as a PNG (closed afterwards), renamed into place."""
    import matplotlib.pyplot as plt

    tmp = path.with_name(f".{path.name}.{os.getpid()}.partial.png")  # savefig wants the suffix
    fig.savefig(tmp, dpi=dpi)
    plt.close(fig)
    replace_into(tmp, path)
    return path
