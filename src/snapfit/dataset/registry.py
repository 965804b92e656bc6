"""The dataset registry (``snapfit/data/datasets.yaml`` + a lab's own): its entries, and the
URLs a fetch accepts. Read by ``snapfit.loaders.download`` (fetch), written for by
``snapfit.dataset.publish``."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any
from urllib.parse import urlparse

import yaml

from snapfit.dataset.schema import FORMAT_VERSION
from snapfit.errors import SnapfitError

LOOPBACK = {"127.0.0.1", "::1", "localhost"}


@dataclass(frozen=True)
class Entry:
    name: str
    urls: tuple[str, ...]
    sha256: str
    size: int
    archive: str = "tar.gz"  # tar.gz | zip
    format: str = FORMAT_VERSION
    version: str = "1"
    description: str = ""
    license: str = ""
    extra: dict[str, Any] = field(default_factory=dict)


def _parse_registry(text: str, where: str) -> dict[str, Entry]:
    try:
        raw = yaml.safe_load(text) or {}
    except yaml.YAMLError as e:
        raise SnapfitError(f"not valid YAML ({e.__class__.__name__})", where) from None
    items = raw.get("datasets") if isinstance(raw, dict) else None
    if not isinstance(items, dict):
        raise SnapfitError("a registry needs a `datasets:` mapping of name -> entry", where)
    out = {}
    for name, e in items.items():
        try:
            urls = e.get("urls") or [e["url"]]
            entry = Entry(
                name=str(name),
                urls=tuple(str(u) for u in urls),
                sha256=str(e["sha256"]).lower(),
                size=int(e["size"]),
                archive=str(e.get("archive", "tar.gz")),
                format=str(e.get("format", FORMAT_VERSION)),
                version=str(e.get("version", "1")),
                description=str(e.get("description", "")),
                license=str(e.get("license", "")),
            )
        except (KeyError, TypeError, ValueError, AttributeError) as err:
            raise SnapfitError(f"registry entry {name!r} is incomplete ({err})", where) from None
        if len(entry.sha256) != 64 or any(c not in "0123456789abcdef" for c in entry.sha256):
            raise SnapfitError(f"registry entry {name!r}: sha256 must be 64 hex digits", where)
        if entry.archive not in ("tar.gz", "zip"):
            raise SnapfitError(f"registry entry {name!r}: archive must be tar.gz or zip", where)
        out[entry.name] = entry
    return out


def load_registry(registry: str | Path | None = None) -> dict[str, Entry]:
    """The shipped registry, with entries of ``registry`` (a YAML file; default
    ``$SNAPFIT_REGISTRY``, so ``snapfit.loaders.open(name)`` sees a lab's own) added."""
    shipped = resources.files("snapfit").joinpath("data", "datasets.yaml")
    entries = _parse_registry(shipped.read_text(), "snapfit/data/datasets.yaml")
    registry = registry or os.environ.get("SNAPFIT_REGISTRY") or None
    if registry is not None:
        path = Path(registry)
        if not path.is_file():
            raise SnapfitError("registry file not found", path)
        entries.update(_parse_registry(path.read_text(), str(path)))
    return entries


def check_url(url: str) -> None:
    """Refuse a URL before pooch sees it: https anywhere, http only on loopback, file: local."""
    u = urlparse(url)
    if u.scheme == "https" or u.scheme == "file":
        return
    if u.scheme == "http" and u.hostname in LOOPBACK:
        return
    raise SnapfitError(
        f"refusing {url!r}: only https URLs (http only on loopback, file: for local mirrors)"
    )
