"""``snapfit bench preset=...`` (no ``-m``): every table of a preset, each its own multirun.

Each table runs as the exact ``snapfit bench -m table=<name> ...`` command it prints
(a real hydra multirun in a subprocess, with the launcher the user chose), into
``out/<table>/``; up to ``bench.table_slots`` sweeps at a time, in plan order, so a
table of one job does not leave the other cores idle; then ``out/`` is aggregated into
one set of tables and plots and the wall time is printed. The dataset is resolved once, per
robot mix, before the first sweep, so every table runs on the same data. Jobs that
are the same computation in two tables (SnapNet in Tables IV and V) run once: the
later table reuses the finished cell (``bench.reuse``), keyed by config, data and
the code digest taken at the start.
"""

from __future__ import annotations

import contextlib
import os
import re
import shlex
import signal
import subprocess
import sys
import threading
import time
from importlib import resources
from pathlib import Path
from typing import Any

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from snapfit.benchmarks.datasets import ensure_dataset
from snapfit.benchmarks.records import PLAN_NAME, override_key, source_digest
from snapfit.dataset.atomic import write_json_atomic
from snapfit.errors import SnapfitError

_NOT_PASSED = {"table", "out", "tables", "dataset", "robots"}
# Cells a table takes over from earlier ones (``bench.reuse``): it starts once those have
# finished, or it would train them again. Only an efficiency rule: results are the same.
# Table III's floor and MiniRocket rows on joint velocity are Table IV's (302 of the 4571
# CPU s of the 3-seed paper bench at c5c5c39 went to computing them twice).
REUSES_FROM = {
    "ablation": ("methods",),
    "sensor_modalities": ("methods",),
    "streaming_gap": ("methods", "sensor_modalities"),
}
_HYDRA_NOT_PASSED = {"hydra.mode", "hydra.sweep.dir", "hydra.run.dir"}


def table_robots(table: str) -> list[str] | None:
    """The ``robots`` a table's config asks of the synthetic dataset (None: the default)."""
    node = OmegaConf.create(
        resources.files("snapfit.conf").joinpath(f"table/{table}.yaml").read_text()
    )
    return list(node["robots"]) if "robots" in node else None


def _value(path: Path) -> str:
    """A path as a hydra override value: bare when it can be, else single-quoted."""
    text = str(path)
    if re.fullmatch(r"[\w/.\-]+", text):
        return text
    return "'" + text.replace("\\", "\\\\").replace("'", "\\'") + "'"


def table_command(
    table: str, out: Path, dataset: Path, code: str, passthrough: list[str]
) -> list[str]:
    """The `snapfit bench -m ...` arguments of one table's sweep (printed, then run)."""
    return [
        "bench",
        "-m",
        f"table={table}",
        f"dataset={_value(dataset)}",
        f"hydra.sweep.dir={_value(out / table)}",
        f"bench.reuse={_value(out / '.reuse')}",
        f"+bench.code={code}",
        *passthrough,
    ]


def run_preset(cfg: DictConfig) -> dict[str, Any]:
    from snapfit.benchmarks.aggregate import aggregate

    hc = HydraConfig.get()
    chosen = hc.runtime.choices.get("table")
    tables = [chosen] if chosen else list(cfg.bench.tables)
    if not tables:
        raise SnapfitError("no tables to run: give table=<name> or a preset with bench.tables")
    known = sorted(
        f.name.removesuffix(".yaml")
        for f in resources.files("snapfit.conf").joinpath("table").iterdir()
        if f.name.endswith(".yaml")
    )
    unknown = [t for t in tables if t not in known]
    if unknown:
        raise SnapfitError(f"unknown tables {unknown}; known: {', '.join(known)}")
    out = Path(cfg.out)
    if out.exists() and any(out.iterdir()):
        raise SnapfitError("output directory is not empty; give a new out=DIR", out)
    passthrough = [o for o in hc.overrides.task if override_key(o) not in _NOT_PASSED]
    # hydra's own overrides too (hydra/launcher=submitit_slurm, hydra.launcher.n_jobs=4 ...):
    # they are meant for the sweeps, which is where launchers act
    passthrough += [o for o in hc.overrides.hydra if override_key(o) not in _HYDRA_NOT_PASSED]
    t0 = time.perf_counter()
    load0 = os.getloadavg()[0]
    code = source_digest()
    datasets: dict[str, Path] = {}  # one dataset per robot mix, resolved once for all tables
    for table in tables:
        robots = table_robots(table) or list(cfg.robots)
        key = ",".join(robots)
        if key not in datasets:
            datasets[key] = ensure_dataset(OmegaConf.merge(cfg, {"robots": robots}))
    env = dict(os.environ, OMP_NUM_THREADS=str(cfg.bench.threads_per_job))
    commands = {
        t: table_command(
            t, out, datasets[",".join(table_robots(t) or list(cfg.robots))], code, passthrough
        )
        for t in tables
    }
    # the plan first: `snapfit bench aggregate` of a partial run names the tables not started
    out.mkdir(parents=True, exist_ok=True)
    write_json_atomic(out / PLAN_NAME, {"tables": tables, "commands": commands})
    codes = run_sweeps(commands, int(cfg.bench.get("table_slots", 1)), env)
    crashed = [f"{t} (exit {rc})" for t, rc in codes.items() if rc != 0]
    written = aggregate(out)
    wall = time.perf_counter() - t0
    status = ", ".join(f"{n} {s}" for s, n in sorted(written["status"].items()))
    print(
        f"bench: {len(tables)} tables, {written['jobs']} jobs ({status}) in {wall:.1f} s "
        f"wall, {written['cpu_s']:.0f} CPU s in jobs (load avg {load0:.1f} at start, "
        f"{os.getloadavg()[0]:.1f} at end) -> {out}",
        flush=True,
    )
    if crashed:
        raise SnapfitError(f"sweeps that did not finish: {', '.join(crashed)}", out)
    return {"out": str(out), "wall_s": wall, **written}


def _relay(table: str, proc: subprocess.Popen, prefix: bool) -> None:
    """Copy a sweep's output to ours line by line (tagged with its table when several run)."""
    assert proc.stdout is not None
    for line in proc.stdout:
        sys.stdout.write(f"[{table}] {line}" if prefix else line)
        sys.stdout.flush()


def run_sweeps(commands: dict[str, list[str]], slots: int, env: dict[str, str]) -> dict[str, int]:
    """Run each table's sweep, at most ``slots`` at once, in plan order; a table waits for
    the earlier tables it reuses cells from. Returns each table's exit code.

    Each sweep runs in its own process group; if this process stops early (an error,
    Ctrl-C, SIGTERM from a scheduler) the running sweeps are stopped with their whole
    group, so no launcher worker goes on writing into ``out/``."""
    running: dict[str, tuple[subprocess.Popen, threading.Thread]] = {}
    try:  # the CLI turns SIGTERM into SystemExit (snapfit.cli), so this runs on it too
        return _run_sweeps(commands, max(1, slots), env, running)
    finally:
        for proc, _ in running.values():
            _stop_group(proc)


def _stop_group(proc: subprocess.Popen, grace_s: float = 10.0) -> None:
    """SIGTERM to a sweep's process group (the sweep and its launcher's workers), then
    SIGKILL to whatever of it is left after ``grace_s``."""
    try:
        os.killpg(proc.pid, signal.SIGTERM)
    except ProcessLookupError:
        return
    deadline = time.monotonic() + grace_s
    while time.monotonic() < deadline:
        proc.poll()  # reap the sweep itself, or its zombie keeps the group alive
        if not _group_alive(proc.pid):
            return
        time.sleep(0.2)
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    return True


def _run_sweeps(
    commands: dict[str, list[str]],
    slots: int,
    env: dict[str, str],
    running: dict[str, tuple[subprocess.Popen, threading.Thread]],
) -> dict[str, int]:
    pending = list(commands)
    codes: dict[str, int] = {}

    def ready(table: str) -> bool:
        return all(d in codes or d not in commands for d in REUSES_FROM.get(table, ()))

    while pending or running:
        for table in [t for t in pending if ready(t)][: slots - len(running)]:
            args = commands[table]
            print(f"bench: [{table}] snapfit {' '.join(shlex.quote(a) for a in args)}", flush=True)
            proc = subprocess.Popen(
                [sys.executable, "-m", "snapfit.cli", *args],
                env=env,
                stdout=subprocess.PIPE,
                stderr=subprocess.STDOUT,
                text=True,
                bufsize=1,
                start_new_session=True,  # its own process group: stopped as one (above)
            )
            relay = threading.Thread(target=_relay, args=(table, proc, slots > 1), daemon=True)
            relay.start()
            running[table] = (proc, relay)
            pending.remove(table)
        if not running:  # nothing ready and nothing to wait for: a cycle in REUSES_FROM
            raise SnapfitError(f"tables {pending} wait on tables that never run")
        time.sleep(0.2)
        for table, (proc, relay) in list(running.items()):
            rc = proc.poll()
            if rc is None:
                continue
            relay.join()
            codes[table] = rc
            del running[table]
            if rc != 0:
                print(f"bench: [{table}] the sweep exited with code {rc}", flush=True)
    return codes
