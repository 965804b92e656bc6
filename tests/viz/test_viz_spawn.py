"""spawn=true: recordings go over gRPC to a running viewer (here rerun's headless proxy server,
which saves what it receives, so the test needs no display)."""

from __future__ import annotations

import os
import socket
import subprocess
import time
from pathlib import Path

import rerun_cli
from viz_rrdread import recordings

from snapfit.app import check_overrides
from snapfit.dataset import Dataset
from snapfit.viz.app import main


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def wait_listening(port: int, proc: subprocess.Popen, timeout: float = 30.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert proc.poll() is None, "rerun server exited"
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.2)
    raise TimeoutError(f"nothing listens on {port}")


def test_spawn_sends_every_trial_to_the_running_viewer(tiny_dataset: Path, tmp_path: Path) -> None:
    port, saved = free_port(), tmp_path / "received.rrd"
    exe = Path(rerun_cli.__file__).parent / "rerun"
    server = subprocess.Popen(
        [exe, "--serve-grpc", "--bind", "127.0.0.1", "--port", str(port), "--save", saved],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env={**os.environ, "RERUN_ANALYTICS": "0"},
    )
    try:
        wait_listening(port, server)
        main(
            check_overrides(
                "viz",
                [
                    f"dataset={tiny_dataset}",
                    "trial=[1,2]",
                    "spawn=true",
                    f"port={port}",
                    f"out={tmp_path / 'unused.rrd'}",
                ],
            )
        )
        time.sleep(1.0)  # let the server drain the stream into its file
    finally:
        server.terminate()
        server.wait(timeout=20)
    assert not (tmp_path / "unused.rrd").exists()  # spawn writes no file of its own
    recs = recordings(saved)
    assert sorted(recs) == ["trial-1", "trial-2"]
    n = int(Dataset(tiny_dataset).trials.loc[2, "n_samples"])
    assert recs["trial-2"]["/signals/load_axial"].rows == n
