"""``snapfit publish``: pack a dataset into a versioned, reproducible archive + registry entry
(the writer side of ``snapfit download``)."""

from __future__ import annotations

import gzip
import io
import os
import re
import tarfile
from pathlib import Path, PurePosixPath
from typing import Any

import yaml

from snapfit.dataset.atomic import sha256_file
from snapfit.dataset.card import CARD, card_text
from snapfit.dataset.journal import JOURNAL
from snapfit.dataset.layout import DOWNLOAD_MARKER as MARKER
from snapfit.dataset.lock import LOCK_NAME
from snapfit.dataset.registry import check_url
from snapfit.dataset.schema import FORMAT_VERSION
from snapfit.dataset.validate import validate
from snapfit.errors import SnapfitError

_SAFE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,99}$")


def _check_name(name: str, version: str) -> None:
    """The name and version become a file name and an archive root: no '/', no '..'."""
    for what, value in (("name", name), ("version", version)):
        if not _SAFE_NAME.match(str(value)) or ".." in str(value):
            raise SnapfitError(
                f"{what}={value!r} is not a plain name (letters, digits, '.', '_', '-'; "
                "no '/' or '..')"
            )


def publish(
    dataset: str | Path,
    out_dir: str | Path,
    name: str,
    version: str = "1",
    url_base: str | None = None,
    description: str = "",
    license: str = "CC-BY-4.0",
) -> dict[str, Any]:
    """Pack a validated dataset into ``<out_dir>/<name>-v<version>.tar.gz`` and return its
    registry entry. The archive is reproducible: sorted members, zero mtimes and owners.

    ``url_base`` is where the archive will be served; without it the entry's ``urls``
    holds the bare file name, which ``fetch`` refuses until it is made a real URL."""
    _check_name(name, version)
    src = Path(dataset)
    info = validate(src)
    # the card at the archive's root: a regular file (a hub shows it), with this name,
    # license and description; the dataset's own symlink to meta/README.md is left out
    card = card_text(info, name=name, license=license, description=description).encode()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    fname = f"{name}-v{version}.tar.gz"
    target = out / fname
    tmp = target.with_name(f".{fname}.partial")
    with (
        open(tmp, "wb") as raw,  # streamed: a paper-scale dataset need not fit in memory
        gzip.GzipFile(filename="", fileobj=raw, mode="wb", mtime=0, compresslevel=6) as gz,
        tarfile.open(fileobj=gz, mode="w", format=tarfile.PAX_FORMAT) as tar,
    ):
        skip = {MARKER, LOCK_NAME, JOURNAL}  # per-machine state, not dataset content
        paths = sorted(p for p in src.rglob("*") if p.name not in skip and p != src / CARD)
        for p in [src, *paths]:
            if p.name.endswith(".partial"):
                continue
            rel = (
                PurePosixPath(name, *p.relative_to(src).parts) if p != src else PurePosixPath(name)
            )
            ti = tar.gettarinfo(str(p), arcname=str(rel))
            ti.mtime, ti.uid, ti.gid, ti.uname, ti.gname = 0, 0, 0, "", ""
            ti.mode = 0o755 if ti.isdir() else 0o644 if ti.isfile() else ti.mode
            if ti.isfile():
                with open(p, "rb") as f:
                    tar.addfile(ti, f)
            else:
                tar.addfile(ti)
            if p == src:
                ci = tarfile.TarInfo(str(PurePosixPath(name, CARD)))
                ci.size, ci.mode = len(card), 0o644
                tar.addfile(ci, io.BytesIO(card))
    size, digest = tmp.stat().st_size, sha256_file(tmp)
    os.replace(tmp, target)
    return {
        name: {
            "version": version,
            "format": FORMAT_VERSION,
            "urls": [f"{url_base.rstrip('/')}/{fname}" if url_base else fname],
            "sha256": digest,
            "size": size,
            "archive": "tar.gz",
            "description": description,
            "license": license,
        }
    }


def publish_main(cfg) -> None:
    """``snapfit publish dataset=DIR out=DIR2 name=NAME [url_base=https://...]``."""
    url_base = cfg.get("url_base") or None
    if url_base:
        check_url(url_base)  # a registry entry fetch would refuse is no use
    entry = publish(
        cfg.dataset,
        cfg.out,
        cfg.name,
        version=str(cfg.get("version", "1")),
        url_base=url_base,
        description=cfg.get("description") or "",
        license=cfg.get("license") or "CC-BY-4.0",
    )
    e = entry[cfg.name]
    fname = f"{cfg.name}-v{e['version']}.tar.gz"
    print(f"packed {cfg.dataset} -> {Path(cfg.out) / fname} ({e['size']} bytes)")
    if url_base:
        print(f"registry entry (add under `datasets:` once {fname} is served at {e['urls'][0]}):")
    else:
        print(
            f"registry entry (upload {fname}, replace its `urls:` with the https URL it is "
            "served at, then add it under `datasets:`):"
        )
    print(yaml.safe_dump(entry, sort_keys=False).rstrip())
