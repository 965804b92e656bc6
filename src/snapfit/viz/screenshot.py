"""Render a written ``.rrd`` to PNG with rerun's own viewer, headless (no display needed).

    python -m snapfit.viz.screenshot trial.rrd docs/img/viz_trial.png [--time S] [--trial-list]

The viewer runs as ``rerun --headless`` on a free 127.0.0.1 port and is driven over
its gRPC control API (``rerun.experimental.ViewerClient``): open the file, wait until
it is loaded, put the time cursor at ``--time`` (paused), save a screenshot. It
needs a graphics adapter; on a machine without a GPU, Mesa's software Vulkan
(``apt-get install mesa-vulkan-drivers``, lavapipe) is enough.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import shutil
import socket
import subprocess
import tempfile
import time
from pathlib import Path

import rerun_cli

from snapfit.dataset.atomic import write_bytes_atomic
from snapfit.errors import SnapfitError
from snapfit.viz.rrd import TIMELINE


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def render(
    rrd: str | Path,
    png: str | Path,
    at_s: float | None = None,
    size: str = "1600x1000",
    settle_s: float = 8.0,
    trial_list: bool = False,
) -> Path:
    """Screenshot of ``rrd`` as the viewer's default blueprint shows it; returns ``png``.

    ``trial_list``: show instead the viewer's page for the whole file, where every
    recording (trial) of the file is one row to click.
    """
    from rerun.experimental import ViewerClient

    rrd, png = Path(rrd).resolve(), Path(png).resolve()
    if not rrd.is_file():
        raise SnapfitError("no such .rrd file", rrd)
    png.parent.mkdir(parents=True, exist_ok=True)
    os.environ.setdefault("RERUN_ANALYTICS", "0")
    exe = str(Path(rerun_cli.__file__).parent / "rerun")
    # window size is a CLI flag only, so start the headless viewer ourselves, then attach
    port = free_port()
    # the viewer keeps a scratch dir under TMPDIR: give it a private one, removed afterwards
    scratch = tempfile.mkdtemp(prefix="snapfit-screenshot-")
    proc = subprocess.Popen(
        [
            exe,
            "--headless",
            "--bind",
            "127.0.0.1",
            "--port",
            str(port),
            "--window-size",
            size,
            "--hide-welcome-screen",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env={**os.environ, "TMPDIR": scratch},
    )
    try:
        return _shoot(ViewerClient, port, proc, rrd, png, at_s, settle_s, trial_list)
    except SnapfitError:
        raise
    except Exception as e:  # noqa: BLE001 - the viewer died mid-conversation (no adapter)
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(timeout=5)  # a dying viewer drops the connection before it exits
        if proc.poll() is not None:
            raise SnapfitError(_NO_ADAPTER.format(rc=proc.returncode)) from e
        raise
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        shutil.rmtree(scratch, ignore_errors=True)


_NO_ADAPTER = (
    "headless rerun viewer exited ({rc}); it needs a graphics adapter "
    "(a GPU, or Mesa's software Vulkan: apt-get install mesa-vulkan-drivers)"
)


def _shoot(viewer_client, port, proc, rrd, png, at_s, settle_s, trial_list) -> Path:
    """Drive the started viewer: open ``rrd``, place the cursor, save the screenshot."""
    client = _connect(viewer_client, port, proc)
    client.open(str(rrd))
    deadline = time.monotonic() + 60
    while client.get_state().loading and time.monotonic() < deadline:
        time.sleep(0.5)
    if trial_list:
        # the viewer registers a multi-recording .rrd in its own catalog as a dataset
        # (named after the application id) whose segments are the recordings
        state = client.get_state()
        dataset_id = state.active_recording.split(":")[1]
        client.open(f"{state.catalog_url}/entry/{dataset_id}")
    elif at_s is not None:
        client.set_time(TIMELINE, duration=float(at_s), play_state="paused")
    else:
        client.set_time(TIMELINE, play_state="paused")
    # let the software rasteriser paint and the start-up notifications fade out
    time.sleep(settle_s)
    write_bytes_atomic(png, client.take_screenshot())
    return png


def _connect(viewer_client: type, port: int, proc) -> object:
    deadline = time.monotonic() + 30
    last: Exception | None = None
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise SnapfitError(_NO_ADAPTER.format(rc=proc.returncode))
        try:
            client = viewer_client.connect(f"rerun+http://127.0.0.1:{port}/proxy")
            client.get_state()
            return client
        except Exception as e:  # noqa: BLE001 - not listening yet; retry until the deadline
            last = e
            time.sleep(0.5)
    raise SnapfitError(f"headless rerun viewer did not answer on port {port} ({last})")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("rrd")
    ap.add_argument("png")
    ap.add_argument("--time", type=float, default=None, help="time cursor [s], paused")
    ap.add_argument("--size", default="1600x1000", help="viewer window, logical points")
    ap.add_argument("--trial-list", action="store_true", help="the file's list of recordings")
    args = ap.parse_args(argv)
    out = render(args.rrd, args.png, args.time, args.size, trial_list=args.trial_list)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
