"""Recordings in, ``.rrd`` file (or live viewer) out.

Every trial or episode is its own rerun recording (own ``recording_id``, own
``time`` timeline starting at 0, named "trial 12 · usb_c · fr3 · success") under
one application id, so one blueprint fits them all. Several recordings go into
ONE ``.rrd``: the viewer (0.41) opens such a file as a dataset whose table lists
every trial, one click each — the trial selector. Each recording is saved to a
temp file, then rerun's own ``rerun rrd merge`` (the CLI shipped with rerun-sdk)
joins the stores: rerun files cannot be concatenated (each carries a footer).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

import rerun as rr
import rerun.blueprint as rrb
import rerun_cli

from snapfit.dataset.atomic import replace_into
from snapfit.errors import SnapfitError

APP_ID = "snapfit"
TIMELINE = "time"


@dataclass(frozen=True)
class RecordingJob:
    """One recording to produce: its id, display name and a function logging into it."""

    recording_id: str
    name: str
    log: Callable[[rr.RecordingStream], None]


def time_column(t) -> rr.TimeColumn:
    """The shared ``time`` timeline: seconds since the trial's (episode's) first sample."""
    return rr.TimeColumn(TIMELINE, duration=t)


def new_recording(job: RecordingJob) -> rr.RecordingStream:
    # a fixed recording id per trial: re-logging a trial replaces it in a running viewer
    return rr.RecordingStream(APP_ID, recording_id=job.recording_id)


def _rerun_exe() -> str:
    exe = Path(rerun_cli.__file__).parent / "rerun"
    if not exe.is_file():
        raise SnapfitError("rerun CLI binary missing from the rerun-sdk install", exe)
    return str(exe)


def _save_one(job: RecordingJob, path: Path, blueprint: rrb.Blueprint | None) -> None:
    rec = new_recording(job)
    rec.save(path, default_blueprint=blueprint)
    rec.send_recording_name(job.name)
    job.log(rec)
    # disconnect finalises the file sink (footer + manifest) so the file is complete now
    rec.flush()
    rec.disconnect()


def merge_rrd(parts: list[Path], out: Path) -> None:
    """Join recordings stored in separate files into one multi-recording file."""
    with open(out, "wb") as f:
        proc = subprocess.run(
            [_rerun_exe(), "rrd", "merge", *map(str, parts)],
            stdout=f,
            stderr=subprocess.PIPE,
            env={**os.environ, "RERUN_ANALYTICS": "0"},
        )
    if proc.returncode != 0:
        tail = proc.stderr.decode(errors="replace").strip().splitlines()[-1:]
        raise SnapfitError(f"rerun rrd merge failed: {' '.join(tail)}", out)


def write_rrd(
    jobs: Iterable[RecordingJob],
    out: str | Path,
    blueprint: rrb.Blueprint,
    timings: dict[str, float] | None = None,
) -> int:
    """Write every job's recording (plus the default blueprint) to ``out`` atomically.

    Returns the number of recordings written; ``timings`` (if given) receives the
    seconds spent logging (``log_s``) and merging (``merge_s``).
    """
    t0 = time.perf_counter()
    out = Path(out)
    if out.suffix != ".rrd":
        raise SnapfitError("output must be a .rrd file", out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmpdir = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        parts: list[Path] = []
        for k, job in enumerate(jobs):
            part = tmpdir / f"{k:06d}.rrd"
            # the blueprint goes in once; merged files keep that one blueprint store
            _save_one(job, part, blueprint if k == 0 else None)
            parts.append(part)
        if not parts:
            raise SnapfitError("nothing to write (no trials selected)", out)
        t1 = time.perf_counter()
        staged = tmpdir / "merged.rrd"
        if len(parts) == 1:
            staged = parts[0]
        else:
            merge_rrd(parts, staged)
        replace_into(staged, out)
        if timings is not None:
            timings.update(log_s=t1 - t0, merge_s=time.perf_counter() - t1)
        return len(parts)
    finally:
        shutil.rmtree(tmpdir, ignore_errors=True)


def spawn(jobs: Iterable[RecordingJob], blueprint: rrb.Blueprint, port: int = 9876) -> int:
    """Send every recording to a (spawned or already running) native viewer on ``port``."""
    n = 0
    for job in jobs:
        rec = new_recording(job)
        # spawn() starts a viewer only if nothing listens on the port yet, then connects
        rec.spawn(port=port, default_blueprint=blueprint)
        rec.send_recording_name(job.name)
        job.log(rec)
        rec.flush()
        n += 1
    return n
