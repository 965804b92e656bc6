"""``snapfit download name=NAME``: fetch a published dataset by name, verified and cached.

Registry entries (``snapfit/data/datasets.yaml``, plus ``registry=FILE``) give
URLs (mirrors, tried in order), the archive's sha256 and size, its format.
A fetch:
1. downloads the archive with pooch (requests underneath) to a temporary
   file in ``<cache>/.partial/``; a failed attempt (dropped connection,
   truncation, 5xx, checksum mismatch) is retried from the start, since pooch
   does not resume, then the next mirror is tried; a 4xx goes straight to the
   next mirror;
2. checks its size and sha256 against the registry (pooch moves the file to
   its name only once the hash matches);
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
import logging
import os
import re
import shutil
import sys
import tarfile
import zipfile
from dataclasses import asdict
from pathlib import Path, PurePosixPath
from urllib.parse import urlparse
from urllib.request import url2pathname

import pooch
import requests

from snapfit import __version__
from snapfit.dataset.atomic import fsync_dir
from snapfit.dataset.layout import DOWNLOAD_MARKER as MARKER
from snapfit.dataset.layout import cache_root, info_path
from snapfit.dataset.registry import Entry, check_url, load_registry
from snapfit.dataset.validate import validate
from snapfit.errors import SnapfitError

CHUNK = 1 << 16


# -- transfer (pooch) --------------------------------------------------------------------


class _Truncated(ValueError):
    """A short file. A ValueError, so pooch retries it as it does a hash mismatch."""


class _Fail(Exception):
    """A failure another attempt would repeat (4xx, missing file). Not a ValueError or a
    RequestException, so pooch does not retry it: the next mirror is tried."""


def _why(e: Exception) -> str:
    """A short reason for a requests error (its str() is a nested repr of urllib3 objects)."""
    if isinstance(e, requests.Timeout):
        return "timed out"
    m = re.search(r"\[Errno -?\d+\] [^\"')]+", str(e))
    return f"connection failed ({m.group(0) if m else e.__class__.__name__})"


class _Downloader:
    """One URL's downloader for ``pooch.Pooch.fetch``: pooch's HTTPDownloader (requests)
    for http(s), a file copy for file: mirrors. It sorts failures into retried (raised
    as ValueError / RequestException, which pooch's ``retry_if_failed`` loop catches) and
    final (``_Fail``), checks the byte count, and counts attempts for the error message."""

    def __init__(self, size: int, timeout_s: float, progressbar: bool) -> None:
        self.size = size
        self.attempts = 0
        headers = {"User-Agent": f"snapfit/{__version__}"}
        self.http = pooch.HTTPDownloader(
            progressbar=progressbar, chunk_size=CHUNK, timeout=timeout_s, headers=headers
        )

    def __call__(self, url: str, output_file: str, pup: pooch.Pooch | None) -> None:
        self.attempts += 1
        if url.startswith("file:"):
            src = Path(url2pathname(urlparse(url).path))
            try:
                shutil.copyfile(src, output_file)
            except OSError as e:  # missing or unreadable: another attempt would repeat it
                raise _Fail(f"cannot read {src} ({e.strerror or e.__class__.__name__})") from None
        else:
            try:
                self.http(url, output_file, pup)
            except requests.HTTPError as e:
                code = e.response.status_code
                why = f"HTTP {code} {e.response.reason}"
                if code >= 500 or code in (408, 429):
                    raise requests.HTTPError(why) from None  # retried by pooch
                raise _Fail(why) from None
            except requests.exceptions.ChunkedEncodingError:
                # the connection dropped before Content-Length bytes arrived
                got = os.path.getsize(output_file)
                raise _Truncated(f"transfer truncated ({got} of {self.size} bytes)") from None
        got = os.path.getsize(output_file)
        if got < self.size:  # a server that sent no Content-Length and stopped short
            raise _Truncated(f"transfer truncated ({got} of {self.size} bytes)")
        if got > self.size:
            raise _Truncated(f"file larger than registered ({got} bytes, not {self.size})")


def _download(
    entry: Entry, work: Path, fname: str, retries: int, timeout_s: float, progressbar: bool
) -> str:
    """Fetch the archive to ``work/fname`` with pooch, trying each mirror ``retries`` times.

    pooch streams to a temporary file in ``work``, checks the sha256 and only then moves
    it to ``fname``; a failed attempt's temporary file is deleted. Returns the URL that
    gave the verified file."""
    for url in entry.urls:
        check_url(url)  # every mirror, before any transfer
    errors = []
    for url in entry.urls:
        pup = pooch.create(
            path=work,
            base_url="",
            registry={fname: f"sha256:{entry.sha256}"},
            urls={fname: url},
            retry_if_failed=max(1, retries) - 1,
        )
        get = _Downloader(entry.size, timeout_s, progressbar)
        try:
            pup.fetch(fname, downloader=get)
            return url
        except _Fail as e:
            errors.append(f"{url}: {e}")
            continue
        except _Truncated as e:
            why = str(e)
        except ValueError as e:  # pooch's hash check
            why = (
                f"sha256 mismatch (the registry says {entry.sha256[:12]}...)"
                if "hash" in str(e)
                else str(e)
            )
        except requests.HTTPError as e:
            why = str(e)
        except requests.RequestException as e:
            why = _why(e)
        errors.append(f"{url}: {why} after {get.attempts} attempt(s)")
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


def _reverified(final: Path, name: str) -> Path:
    """A cached copy is re-checked (sizes, and sha256 whenever a file changed since the
    last check): an edited cache must not be reported as verified."""
    from snapfit.dataset.guard import check_integrity

    try:
        check_integrity(final)
    except SnapfitError as e:
        raise SnapfitError(
            f"{name}: the cached copy was altered ({e}); fetch it again with force=true"
        ) from None
    return final


def fetch(
    name: str,
    cache_dir: str | Path | None = None,
    *,
    registry: str | Path | None = None,
    force: bool = False,
    retries: int = 3,
    timeout_s: float = 30.0,
    progressbar: bool = False,
) -> Path:
    """The local directory of dataset ``name``, downloading and verifying it if needed.

    ``retries`` is the number of attempts per mirror; ``progressbar`` shows pooch's tqdm bar."""
    entries = load_registry(registry)
    if name not in entries:
        known = sorted(entries) or "none published yet; give registry=FILE"
        raise SnapfitError(f"no dataset named {name!r} in the registry (known: {known})")
    entry = entries[name]
    root = cache_root(cache_dir)
    final = root / "datasets" / f"{name}-{entry.sha256[:12]}"
    if not force and _installed(final, entry):
        return _reverified(final, name)  # offline: the marker is written only after validation
    work = root / ".partial"
    work.mkdir(parents=True, exist_ok=True)
    tag = f"{name}-{entry.sha256[:12]}.{os.getpid()}"  # concurrent fetches do not collide
    part = work / f"{tag}.{entry.archive}"
    tree = work / f"{tag}.extract"
    shutil.rmtree(tree, ignore_errors=True)
    log = pooch.get_logger()
    level = log.level
    log.setLevel(logging.WARNING)  # pooch's per-attempt INFO lines would bury our one sentence
    try:
        url = _download(entry, work, part.name, retries, timeout_s, progressbar)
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
        log.setLevel(level)
        part.unlink(missing_ok=True)
        shutil.rmtree(tree, ignore_errors=True)
    return final


# -- publish -----------------------------------------------------------------------------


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
        progressbar=sys.stderr.isatty() if cfg.progress is None else bool(cfg.progress),
    )
    c = json.loads(info_path(path).read_text())["counts"]
    print(f"{cfg.name}: {path} ({c['trials']} trials, {c['samples']} samples, verified)")
