"""Concurrent writers (issue 13): the dataset lock serialises appends.

Two appends started 0, 0.02 and 0.05 s apart, 10 times each: both trial sets end
up in the dataset, or one writer failed with one line; the dataset always
validates. A stress run appends from 4 processes while a reader validates and
reads: no error, no lost trial. ``SNAPFIT_STRESS_S`` sets its length (default 10 s,
so that ``make test`` stays short; the issue's 30 s run is ``SNAPFIT_STRESS_S=30``).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from snapfit.dataset import Dataset, validate, write_dataset
from trialgen import channels, fixture_trials

WORKER = str(Path(__file__).with_name("appender.py"))
SNAPFIT = str(Path(sys.executable).parent / "snapfit")


def _worker(*args: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, WORKER, *args],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "OMP_NUM_THREADS": "1"},
    )


@pytest.fixture(scope="module")
def base(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("conc") / "base"
    write_dataset(path, fixture_trials(4), channels(), trials_per_file=2)
    return path


def test_two_appends_at_nearly_the_same_moment(base: Path, tmp_path: Path) -> None:
    a, b = _worker("serve"), _worker("serve")  # imported once, then 30 append pairs
    try:
        for offset in (0.0, 0.02, 0.05):
            for rep in range(10):
                path = tmp_path / f"d-{offset}-{rep}"
                shutil.copytree(base, path, symlinks=True)
                at = time.monotonic() + 0.05
                cmds = [(a, 100, at), (b, 200, at + offset)]
                for p, start, t in cmds:
                    p.stdin.write(json.dumps({"path": str(path), "start": start, "n": 3, "at": t}))
                    p.stdin.write("\n")
                    p.stdin.flush()
                results = [json.loads(p.stdout.readline()) for p, _, _ in cmds]
                ids = set(Dataset(path).trials.index)
                validate(path)
                for (_, start, _), res in zip(cmds, results, strict=True):
                    mine = {start, start + 1, start + 2}
                    if res["ok"]:
                        assert mine <= ids, (offset, rep, res)
                    else:  # a refusal is allowed, as one line, and leaves nothing behind
                        assert "\n" not in res["error"] and not mine & ids, res
                assert any(r["ok"] for r in results), results
                assert {0, 1, 2, 3} <= ids
    finally:
        for p in (a, b):
            p.stdin.close()
            p.wait(timeout=30)
    # the writer that found the lock taken said so (one line each time) and waited
    err = a.stderr.read() + b.stderr.read()
    assert "holds the lock; waiting" in err and "Traceback" not in err, err[-2000:]


def test_two_cli_ingests_at_once(tmp_path: Path) -> None:
    """The real CLI: two `snapfit ingest` into one new dataset, started together."""
    csv = tmp_path / "t.csv"
    csv.write_text("t,load_axial\n" + "".join(f"{i / 100:.2f},{i % 7}\n" for i in range(150)))
    out = tmp_path / "ds"
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    procs = [
        subprocess.Popen(
            [SNAPFIT, "ingest", f"csv={csv}", f"out={out}", f"first_trial_id={tid}"],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=env,
        )
        for tid in (0, 10)
    ]
    results = [(p.wait(timeout=120), p.stderr.read()) for p in procs]
    for rc, err in results:
        assert "Traceback" not in err, err
        assert rc == 0 or (rc == 2 and len(err.strip().splitlines()) == 1), err
    assert validate(out)["counts"]["trials"] == sum(rc == 0 for rc, _ in results)


def test_stress_four_writers_one_reader(base: Path, tmp_path: Path) -> None:
    seconds = float(os.environ.get("SNAPFIT_STRESS_S", "10"))
    path = tmp_path / "stress"
    shutil.copytree(base, path, symlinks=True)
    writers = [_worker("loop", str(path), str(1000 * (k + 1)), str(seconds)) for k in range(4)]
    reader = _worker("read", str(path), str(seconds))
    committed: set[int] = set()
    for p in writers:
        out, err = p.communicate(timeout=seconds + 120)
        assert p.returncode == 0, err[-2000:]
        committed |= set(json.loads(out))
    out, err = reader.communicate(timeout=seconds + 120)
    assert reader.returncode == 0, err[-2000:]
    assert json.loads(out)["checks"] > 0
    info = validate(path)
    ids = set(Dataset(path).trials.index)
    assert committed <= ids and ids == committed | {0, 1, 2, 3}  # no loss, nothing extra
    assert info["counts"]["trials"] == len(ids)
