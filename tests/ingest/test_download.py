"""Downloads against a real HTTP server on 127.0.0.1 (threaded, stopped by the fixture)."""

from __future__ import annotations

import hashlib
import io
import os
import subprocess
import sys
import tarfile
from collections.abc import Iterator
from http.server import BaseHTTPRequestHandler
from pathlib import Path

import pytest
import yaml
from ingest_helpers import make_cfg, snapfit

from loopback import LoopbackServer
from snapfit import loaders
from snapfit.dataset import open_dataset, write_dataset
from snapfit.dataset.publish import publish, publish_main
from snapfit.errors import SnapfitError
from snapfit.loaders.download import fetch, load_registry
from snapfit.loaders.download import main as download_main
from trialgen import channels, fixture_trials


class Server(LoopbackServer):
    """Routes: path -> (body, behaviour); behaviour in
    ok | truncate | short | error | flaky (the first request truncated, later ones ok)."""

    def __init__(self) -> None:
        self.routes: dict[str, tuple[bytes, str]] = {}
        self.requests: list[tuple[str, str | None]] = []
        srv = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args) -> None:  # keep pytest output clean
                pass

            def do_GET(self) -> None:
                first = all(p != self.path for p, _ in srv.requests)
                srv.requests.append((self.path, self.headers.get("Range")))
                body, how = srv.routes.get(self.path, (b"", "missing"))
                if how == "missing":
                    self.send_error(404)
                elif how == "error":
                    self.send_error(500, "Internal Server Error")
                elif how == "truncate" or (how == "flaky" and first):
                    self.send_response(200)
                    self.send_header("Content-Length", str(len(body)))
                    self.end_headers()
                    self.wfile.write(body[: len(body) // 2])  # then the connection drops
                    self.close_connection = True
                elif how == "short":  # no Content-Length: only the registry's size tells
                    self.send_response(200)
                    self.end_headers()
                    self.wfile.write(body[: len(body) // 2])
                    self.close_connection = True
                else:
                    self.send_response(200)
                    self.send_header("Content-Length", str(len(body)))
                    self.end_headers()
                    self.wfile.write(body)

        super().__init__(Handler)


@pytest.fixture
def server() -> Iterator[Server]:
    s = Server()
    try:
        yield s
    finally:
        s.stop()


@pytest.fixture(scope="module")
def archive(tmp_path_factory) -> tuple[bytes, dict]:
    root = tmp_path_factory.mktemp("pub")
    write_dataset(root / "ds", fixture_trials(4), channels())
    entry = publish(root / "ds", root / "out", "tiny", description="4 fixture trials")
    return (root / "out" / "tiny-v1.tar.gz").read_bytes(), entry["tiny"]


def registry(tmp_path: Path, url: str, body: bytes, entry: dict, **over) -> Path:
    e = {**entry, "urls": [url], **over}
    p = tmp_path / "registry.yaml"
    p.write_text(yaml.safe_dump({"datasets": {"tiny": e}}))
    return p


def accepted(cache: Path) -> list[Path]:
    """What the cache offers: installed dataset dirs, plus any file left in the work area."""
    found = list((cache / "datasets").iterdir()) if (cache / "datasets").exists() else []
    found += list((cache / ".partial").iterdir()) if (cache / ".partial").exists() else []
    return found


def test_good_archive_installs_and_opens_offline(server, archive, tmp_path, monkeypatch) -> None:
    body, entry = archive
    server.routes["/tiny-v1.tar.gz"] = (body, "ok")
    reg = registry(tmp_path, f"{server.url}/tiny-v1.tar.gz", body, entry)
    cache = tmp_path / "cache"
    env = {**os.environ, "SNAPFIT_CACHE": str(cache)}
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "snapfit.cli",
            "download",
            "name=tiny",
            f"registry={reg}",
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    assert "4 trials" in r.stdout and "verified" in r.stdout
    path = cache / "datasets" / f"tiny-{entry['sha256'][:12]}"
    assert path.is_dir() and not list((cache / ".partial").iterdir())
    assert len(open_dataset(path)) == 4
    server.stop()  # offline from here on: no server, and a second fetch must not need one
    server.routes.clear()
    assert fetch("tiny", cache, registry=reg) == path
    monkeypatch.setenv("SNAPFIT_CACHE", str(cache))
    monkeypatch.setenv("SNAPFIT_REGISTRY", str(reg))
    ds = loaders.open("tiny")  # the Python API, offline
    assert ds.path == path and len(ds) == 4


def test_retries_a_dropped_transfer(server, archive, tmp_path) -> None:
    body, entry = archive
    server.routes["/tiny-v1.tar.gz"] = (body, "flaky")
    reg = registry(tmp_path, f"{server.url}/tiny-v1.tar.gz", body, entry)
    path = fetch("tiny", tmp_path / "cache", registry=reg, retries=2)
    assert len(open_dataset(path)) == 4
    # pooch starts over (no Range resume): two full GETs, the first cut short
    assert server.requests == [("/tiny-v1.tar.gz", None)] * 2


def test_mirrors_tried_in_order(server, archive, tmp_path) -> None:
    body, entry = archive
    server.routes["/down.tar.gz"] = (body, "error")
    server.routes["/tiny-v1.tar.gz"] = (body, "ok")
    urls = [
        f"{server.url}/gone.tar.gz",
        f"{server.url}/down.tar.gz",
        f"{server.url}/tiny-v1.tar.gz",
    ]
    reg = registry(tmp_path, "", body, entry, urls=urls)
    path = fetch("tiny", tmp_path / "cache", registry=reg, retries=2)
    assert len(open_dataset(path)) == 4
    marker = yaml.safe_load((path / ".snapfit-download.json").read_text())
    assert marker["url"] == urls[2]
    # a 404 is final for its mirror, a 500 is retried, the third mirror serves
    assert [p for p, _ in server.requests] == [
        "/gone.tar.gz",
        *["/down.tar.gz"] * 2,
        "/tiny-v1.tar.gz",
    ]
    server.routes.clear()
    reg = registry(tmp_path, "", body, {**entry, "sha256": "1" * 64}, urls=urls)
    with pytest.raises(SnapfitError) as err:
        fetch("tiny", tmp_path / "cache2", registry=reg, retries=1)
    assert all(f"{u}: HTTP 404" in str(err.value) for u in urls)


@pytest.mark.parametrize(
    "case, match",
    [
        ("checksum", r"sha256 mismatch \(the registry says 000000000000\.\.\.\) after 2 attempt"),
        ("truncated", r"transfer truncated \(\d+ of \d+ bytes\) after 2 attempt\(s\)"),
        ("short", r"transfer truncated \(\d+ of \d+ bytes\) after 2 attempt\(s\)"),
        ("server_error", r"HTTP 500 Internal Server Error after 2 attempt\(s\)"),
        ("not_found", r"HTTP 404 Not Found; nothing"),
        ("refused", r"connection failed \(\[Errno \d+\] .+\) after 2 attempt\(s\)"),
    ],
)
def test_bad_transfer_installs_nothing(server, archive, tmp_path, case, match) -> None:
    body, entry = archive
    routes = {"checksum": "ok", "truncated": "truncate", "server_error": "error"}
    how = {**routes, "not_found": "missing"}.get(case, case)
    server.routes["/tiny-v1.tar.gz"] = (body, how)
    over = {"sha256": "0" * 64} if case == "checksum" else {}
    url = f"{server.url}/tiny-v1.tar.gz"
    if case == "refused":
        server.stop()  # nothing listens on the port any more
    reg = registry(tmp_path, url, body, entry, **over)
    cache = tmp_path / "cache"
    with pytest.raises(SnapfitError, match=match) as err:
        fetch("tiny", cache, registry=reg, retries=2)
    msg = str(err.value)
    assert (
        "\n" not in msg
        and msg.startswith(f"tiny: cannot fetch dataset 'tiny': {url}: ")
        and "nothing was installed" in msg
    )
    assert accepted(cache) == []
    if case == "not_found":
        assert len(server.requests) == 1  # a 4xx is not retried


def _hostile(body: bytes, member: tarfile.TarInfo, payload: bytes = b"x") -> bytes:
    """The good archive plus one hostile member."""
    out = io.BytesIO()
    with (
        tarfile.open(fileobj=io.BytesIO(body), mode="r:gz") as src,
        tarfile.open(fileobj=out, mode="w:gz") as dst,
    ):
        for m in src.getmembers():
            dst.addfile(m, src.extractfile(m) if m.isfile() else None)
        member.size = len(payload) if member.isfile() else 0
        dst.addfile(member, io.BytesIO(payload) if member.isfile() else None)
    return out.getvalue()


@pytest.mark.parametrize(
    "name, kind, link",
    [
        ("../evil.txt", tarfile.REGTYPE, ""),
        ("/tmp/evil.txt", tarfile.REGTYPE, ""),
        ("tiny/escape", tarfile.SYMTYPE, "../../outside"),
        ("tiny/abs_link", tarfile.SYMTYPE, "/etc/passwd"),
        ("tiny/hard", tarfile.LNKTYPE, "../evil.txt"),
    ],
)
def test_path_traversal_rejected(server, archive, tmp_path, name, kind, link) -> None:
    body, entry = archive
    m = tarfile.TarInfo(name)
    m.type, m.linkname = kind, link
    bad = _hostile(body, m)
    server.routes["/tiny-v1.tar.gz"] = (bad, "ok")
    reg = registry(
        tmp_path,
        f"{server.url}/tiny-v1.tar.gz",
        bad,
        entry,
        sha256=hashlib.sha256(bad).hexdigest(),
        size=len(bad),
    )
    cache = tmp_path / "cache"
    with pytest.raises(SnapfitError, match=f"unsafe archive member '{name}'"):
        fetch("tiny", cache, registry=reg)
    assert accepted(cache) == []
    assert not (tmp_path / "evil.txt").exists() and not (cache / "evil.txt").exists()


def test_only_https_off_loopback(archive, tmp_path) -> None:
    body, entry = archive
    reg = registry(tmp_path, "http://example.com/tiny-v1.tar.gz", body, entry)
    with pytest.raises(SnapfitError, match="only https URLs"):
        fetch("tiny", tmp_path / "cache", registry=reg)


def test_file_mirror_and_registry_listing(archive, tmp_path, monkeypatch, capsys) -> None:
    body, entry = archive
    f = tmp_path / "mirror" / "tiny-v1.tar.gz"
    f.parent.mkdir()
    f.write_bytes(body)
    reg = registry(tmp_path, f.as_uri(), body, entry)
    assert len(open_dataset(fetch("tiny", tmp_path / "cache", registry=reg))) == 4
    monkeypatch.delenv("SNAPFIT_REGISTRY", raising=False)
    assert load_registry() == {}  # nothing is published: the shipped registry is honest
    download_main(make_cfg("download"))
    assert "no datasets are published" in capsys.readouterr().out
    r = snapfit("download", "name=paper_fr3")
    assert r.returncode == 2 and "no dataset named 'paper_fr3'" in r.stderr


def test_publish_is_reproducible(tmp_path, capsys) -> None:
    write_dataset(tmp_path / "ds", fixture_trials(2), channels())
    a = publish(tmp_path / "ds", tmp_path / "a", "x")["x"]
    assert a["urls"] == ["x-v1.tar.gz"]  # no invented host: the bare file name until uploaded
    cfg = make_cfg("publish", f"dataset={tmp_path / 'ds'}", f"out={tmp_path / 'b'}", "name=x")
    publish_main(cfg)
    out = capsys.readouterr().out
    assert "upload x-v1.tar.gz, replace its `urls:`" in out
    b = yaml.safe_load(out.split("):\n", 1)[1])["x"]
    assert (
        a["sha256"] == b["sha256"] and a["size"] == (tmp_path / "a" / "x-v1.tar.gz").stat().st_size
    )
    assert (tmp_path / "b" / "x-v1.tar.gz").read_bytes() == (
        tmp_path / "a" / "x-v1.tar.gz"
    ).read_bytes()
    # a bare file name is not fetchable: one sentence says why
    reg = registry(tmp_path, "x-v1.tar.gz", b"", b)
    with pytest.raises(SnapfitError, match="refusing 'x-v1.tar.gz': only https"):
        fetch("tiny", tmp_path / "cache", registry=reg)


def test_publish_command_with_url_base(tmp_path) -> None:
    write_dataset(tmp_path / "ds", fixture_trials(2), channels())
    base = f"dataset={tmp_path / 'ds'}", f"out={tmp_path / 'o'}", "name=x", "version=2"
    r = snapfit("publish", *base, "url_base=https://data.example.org/snapfit/")
    assert r.returncode == 0, r.stderr
    e = yaml.safe_load(r.stdout.split("):\n", 1)[1])["x"]
    assert e["urls"] == ["https://data.example.org/snapfit/x-v2.tar.gz"] and e["version"] == "2"
    assert e["size"] == (tmp_path / "o" / "x-v2.tar.gz").stat().st_size
    r = snapfit("publish", *base, "url_base=http://data.example.org")
    assert r.returncode == 2 and "only https URLs" in r.stderr


def _zip_of(ds: Path, extra: str | None = None) -> bytes:
    """A zip of a dataset as a zip tool makes it: the ``meta`` symlink followed."""
    import zipfile

    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as z:
        for p in sorted(ds.rglob("*")):
            rel = p.relative_to(ds)
            if rel.parts[0].startswith(".meta"):
                continue
            if p.is_symlink() and p.is_dir():  # meta -> .meta-000001: store its files
                for q in sorted(p.resolve().iterdir()):
                    z.write(q, f"tiny/{rel}/{q.name}")
            elif p.is_file():
                z.write(p, f"tiny/{rel}")
        if extra:
            z.writestr(extra, b"x")
    return out.getvalue()


@pytest.mark.parametrize("hostile", [None, "../evil.txt"])
def test_zip_archives(server, tmp_path, hostile) -> None:
    write_dataset(tmp_path / "ds", fixture_trials(3), channels())
    body = _zip_of(tmp_path / "ds", hostile)
    server.routes["/tiny.zip"] = (body, "ok")
    entry = {"sha256": hashlib.sha256(body).hexdigest(), "size": len(body), "archive": "zip"}
    reg = registry(tmp_path, f"{server.url}/tiny.zip", body, entry)
    cache = tmp_path / "cache"
    if hostile is None:
        assert len(open_dataset(fetch("tiny", cache, registry=reg))) == 3
    else:
        with pytest.raises(SnapfitError, match="unsafe archive member '../evil.txt'"):
            fetch("tiny", cache, registry=reg)
        assert accepted(cache) == []
