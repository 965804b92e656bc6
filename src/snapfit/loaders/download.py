"""``snapfit download name=NAME``: fetch a published dataset by name, verified and cached.

Registry entries (``snapfit/data/datasets.yaml``, plus ``registry=FILE``) give
URLs (mirrors, tried in order), the archive's sha256 and size, its format.
A fetch:
1. streams the archive to ``<cache>/.partial/`` (urllib; an interrupted
   transfer is retried and resumed with an HTTP Range request);
2. checks its size and sha256 against the registry;
3. extracts it into a private directory, refusing absolute paths, ``..``,
   links that point outside and device files;
4. ``validate()``s the dataset, writes a marker naming the archive's sha256,
   and renames the directory to ``<cache>/datasets/<name>-<sha12>`` in one step.
Only directories that reached step 4 are ever returned, so a wrong checksum,
a truncated transfer, a server error or a hostile archive leaves nothing that
``fetch`` (or ``snapfit.loaders.open``) would accept. A cached dataset opens
with no network. URLs must be https, except http on loopback and file: URLs
(tests, local mirrors).

The cache is ``$SNAPFIT_CACHE``, else ``$SNAPFIT_DATA``, else
``$XDG_CACHE_HOME/snapfit`` (default ``~/.cache/snapfit``).
"""

from __future__ import annotations

import gzip
import json
import os
import shutil
import tarfile
import time
import urllib.error
import urllib.request
import zipfile
from dataclasses import asdict, dataclass, field
from http.client import HTTPException
from importlib import resources
from pathlib import Path, PurePosixPath
from typing import Any
from urllib.parse import urlparse

import yaml

from snapfit import __version__
from snapfit.dataset.atomic import fsync_dir, sha256_file
from snapfit.dataset.schema import FORMAT_VERSION
from snapfit.dataset.validate import validate
from snapfit.errors import SnapfitError

MARKER = ".snapfit-download.json"
CHUNK = 1 << 16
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


# -- registry ----------------------------------------------------------------------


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


def cache_root(cache_dir: str | Path | None = None) -> Path:
    if cache_dir:
        return Path(cache_dir)
    for var in ("SNAPFIT_CACHE", "SNAPFIT_DATA"):
        if os.environ.get(var):
            return Path(os.environ[var])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "snapfit"


# -- transfer --------------------------------------------------------------------------


def _check_url(url: str) -> None:
    u = urlparse(url)
    if u.scheme == "https" or u.scheme == "file":
        return
    if u.scheme == "http" and u.hostname in LOOPBACK:
        return
    raise SnapfitError(
        f"refusing {url!r}: only https URLs (http only on loopback, file: for local mirrors)"
    )


class _Retry(Exception):
    """A failure worth another attempt (network, truncation, 5xx)."""


class _Fail(Exception):
    """A failure of this URL that another attempt would repeat (4xx): try the next mirror."""


def _attempt(url: str, part: Path, timeout_s: float) -> None:
    have = part.stat().st_size if part.exists() else 0
    headers = {"User-Agent": f"snapfit/{__version__}"}
    if have and not url.startswith("file:"):
        headers["Range"] = f"bytes={have}-"
    req = urllib.request.Request(url, headers=headers)
    try:
        with urllib.request.urlopen(req, timeout=timeout_s) as resp:
            status = getattr(resp, "status", 200) or 200
            mode = "ab" if have and status == 206 else "wb"  # server ignored Range: start over
            expected = resp.headers.get("Content-Length")
            got = 0
            with open(part, mode) as f:
                while chunk := resp.read(CHUNK):
                    f.write(chunk)
                    got += len(chunk)
            if expected is not None and got < int(expected):
                raise _Retry(f"transfer truncated ({got} of {expected} bytes)")
    except urllib.error.HTTPError as e:
        if e.code >= 500 or e.code in (408, 429):
            raise _Retry(f"HTTP {e.code} {e.reason}") from None
        raise _Fail(f"HTTP {e.code} {e.reason}") from None
    except (urllib.error.URLError, HTTPException, ConnectionError, TimeoutError, OSError) as e:
        reason = getattr(e, "reason", None) or e
        raise _Retry(f"transfer failed ({reason.__class__.__name__}: {reason})") from None


def _download(entry: Entry, part: Path, retries: int, timeout_s: float) -> str:
    """Fetch the archive to ``part``; return the URL that gave a verified file."""
    errors = []
    for url in entry.urls:
        _check_url(url)
        part.unlink(missing_ok=True)
        last = ""
        for attempt in range(1, max(1, retries) + 1):
            try:
                _attempt(url, part, timeout_s)
                last = ""  # an earlier attempt's failure no longer matters
                break
            except _Fail as e:
                last = str(e)
                break
            except _Retry as e:
                last = f"{e} after {attempt} attempt(s)"
                if attempt < retries:
                    time.sleep(min(0.2 * 2 ** (attempt - 1), 2.0))
        if last:
            errors.append(f"{url}: {last}")
            continue
        size = part.stat().st_size
        if size != entry.size:
            what = "transfer truncated" if size < entry.size else "file larger than registered"
            errors.append(f"{url}: {what} ({size} bytes, the registry says {entry.size})")
            continue
        digest = sha256_file(part)
        if digest != entry.sha256:
            errors.append(
                f"{url}: sha256 mismatch (got {digest[:12]}..., the registry says "
                f"{entry.sha256[:12]}...)"
            )
            continue
        return url
    part.unlink(missing_ok=True)
    raise SnapfitError(
        f"cannot fetch dataset {entry.name!r}: " + "; ".join(errors) + "; nothing was installed"
    )


# -- safe extraction ---------------------------------------------------------------------


def _unsafe_name(name: str) -> bool:
    p = PurePosixPath(name.replace("\\", "/"))
    return p.is_absolute() or ".." in p.parts or (len(name) > 1 and name[1] == ":")


def _escapes(member_name: str, link: str) -> bool:
    """Does a symlink at ``member_name`` pointing to ``link`` leave the archive root?"""
    if link.startswith("/") or "\\" in link:
        return True
    depth = 0
    for part in [*PurePosixPath(member_name).parent.parts, *PurePosixPath(link).parts]:
        if part == "..":
            depth -= 1
            if depth < 0:
                return True
        elif part not in (".", ""):
            depth += 1
    return False


def safe_extract(archive: Path, dest: Path, kind: str) -> None:
    """Extract ``archive`` into ``dest`` or raise naming the first unsafe member."""
    dest.mkdir(parents=True)
    try:
        if kind == "zip":
            with zipfile.ZipFile(archive) as z:
                for info in z.infolist():
                    is_link = (info.external_attr >> 16) & 0o170000 == 0o120000
                    if _unsafe_name(info.filename) or is_link:
                        raise SnapfitError(
                            f"unsafe archive member {info.filename!r} (absolute, '..' or a link)",
                            archive,
                        )
                z.extractall(dest)
            return
        with tarfile.open(archive, "r:gz") as tar:
            members = tar.getmembers()
            for m in members:
                bad = _unsafe_name(m.name)
                if m.issym():
                    bad = bad or _escapes(m.name, m.linkname)
                elif m.islnk():
                    bad = bad or _unsafe_name(m.linkname)
                elif not (m.isfile() or m.isdir()):
                    bad = True  # devices, fifos
                if bad:
                    raise SnapfitError(
                        f"unsafe archive member {m.name!r} (absolute, '..', a link out of the "
                        "target or a device)",
                        archive,
                    )
            # the stdlib's own 'data' filter as a second line of defence
            tar.extractall(dest, members=members, filter="data")
    except (tarfile.TarError, zipfile.BadZipFile, EOFError, OSError, gzip.BadGzipFile) as e:
        raise SnapfitError(f"not a readable {kind} archive ({e})", archive) from None


def _dataset_root(tree: Path, archive: Path) -> Path:
    if (tree / "meta" / "info.json").exists():
        return tree
    subs = [p for p in tree.iterdir() if p.is_dir() and (p / "meta" / "info.json").exists()]
    if len(subs) != 1:
        raise SnapfitError("the archive holds no snapfit dataset (no meta/info.json)", archive)
    return subs[0]


# -- fetch -------------------------------------------------------------------------------


def _installed(final: Path, entry: Entry) -> bool:
    try:
        marker = json.loads((final / MARKER).read_text())
    except (OSError, json.JSONDecodeError):
        return False
    return marker.get("sha256") == entry.sha256


def fetch(
    name: str,
    cache_dir: str | Path | None = None,
    *,
    registry: str | Path | None = None,
    force: bool = False,
    retries: int = 3,
    timeout_s: float = 30.0,
) -> Path:
    """The local directory of dataset ``name``, downloading and verifying it if needed."""
    entries = load_registry(registry)
    if name not in entries:
        known = sorted(entries) or "none published yet; give registry=FILE"
        raise SnapfitError(f"no dataset named {name!r} in the registry (known: {known})")
    entry = entries[name]
    root = cache_root(cache_dir)
    final = root / "datasets" / f"{name}-{entry.sha256[:12]}"
    if not force and _installed(final, entry):
        return final  # offline: the marker is written only after validation
    work = root / ".partial"
    work.mkdir(parents=True, exist_ok=True)
    tag = f"{name}-{entry.sha256[:12]}.{os.getpid()}"
    part = work / f"{tag}.{entry.archive}.part"
    tree = work / f"{tag}.extract"
    shutil.rmtree(tree, ignore_errors=True)
    try:
        url = _download(entry, part, retries, timeout_s)
        safe_extract(part, tree, entry.archive)
        ds = _dataset_root(tree, part)
        info = validate(ds)
        if info.get("format") != entry.format:
            raise SnapfitError(f"format {info.get('format')!r}, the registry says {entry.format!r}")
        marker = {"name": name, "sha256": entry.sha256, "url": url, "entry": asdict(entry)}
        (ds / MARKER).write_text(json.dumps(marker, indent=2, sort_keys=True) + "\n")
        final.parent.mkdir(parents=True, exist_ok=True)
        if final.exists():  # a forced refresh, or a stale copy without a marker
            trash = work / f"{tag}.old"
            os.rename(final, trash)
            shutil.rmtree(trash, ignore_errors=True)
        try:
            os.rename(ds, final)  # the install point
        except OSError:
            if not _installed(final, entry):  # not a concurrent fetch that won the race
                raise
        fsync_dir(final.parent)
    except SnapfitError as e:
        raise SnapfitError(f"{name}: {e}") from None
    finally:
        part.unlink(missing_ok=True)
        shutil.rmtree(tree, ignore_errors=True)
    return final


# -- publish -----------------------------------------------------------------------------


def publish(
    dataset: str | Path,
    out_dir: str | Path,
    name: str,
    version: str = "1",
    url_base: str = "https://REPLACE-WITH-WHERE-YOU-UPLOAD",
    description: str = "",
    license: str = "CC-BY-4.0",
) -> dict[str, Any]:
    """Pack a validated dataset into ``<out_dir>/<name>-v<version>.tar.gz`` and return its
    registry entry. The archive is reproducible: sorted members, zero mtimes and owners."""
    src = Path(dataset)
    validate(src)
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
        paths = sorted(p for p in src.rglob("*") if p.name != MARKER)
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
    size, digest = tmp.stat().st_size, sha256_file(tmp)
    os.replace(tmp, target)
    return {
        name: {
            "version": version,
            "format": FORMAT_VERSION,
            "urls": [f"{url_base.rstrip('/')}/{fname}"],
            "sha256": digest,
            "size": size,
            "archive": "tar.gz",
            "description": description,
            "license": license,
        }
    }


# -- command -------------------------------------------------------------------------------


def main(cfg) -> None:
    if not cfg.name:
        entries = load_registry(cfg.registry)
        if not entries:
            print(
                "no datasets are published in the registry yet "
                "(snapfit/data/datasets.yaml); pass registry=FILE for your own"
            )
        for e in entries.values():
            size = f"{e.size / 1e6:.1f} MB" if e.size >= 1e5 else f"{e.size / 1e3:.1f} kB"
            print(f"{e.name}  v{e.version}  {size}  {e.license}  {e.description}")
        return
    path = fetch(
        cfg.name,
        cfg.cache_dir,
        registry=cfg.registry,
        force=bool(cfg.force),
        retries=int(cfg.retries),
        timeout_s=float(cfg.timeout_s),
    )
    c = json.loads((path / "meta" / "info.json").read_text())["counts"]
    print(f"{cfg.name}: {path} ({c['trials']} trials, {c['samples']} samples, verified)")


def publish_main(cfg) -> None:
    """``snapfit publish dataset=DIR out=DIR2 name=NAME`` (for the lead to register)."""
    entry = publish(
        cfg.dataset,
        cfg.out,
        cfg.name,
        version=str(cfg.get("version", "1")),
        url_base=cfg.get("url_base") or "https://REPLACE-WITH-WHERE-YOU-UPLOAD",
        description=cfg.get("description") or "",
        license=cfg.get("license") or "CC-BY-4.0",
    )
    e = entry[cfg.name]
    print(f"packed {cfg.dataset} -> {Path(cfg.out) / Path(e['urls'][0]).name} ({e['size']} bytes)")
    print("registry entry (add under `datasets:` once uploaded):")
    print(yaml.safe_dump(entry, sort_keys=False).rstrip())
