"""A write killed by a signal part-way never yields a half dataset.

The child process kills itself with SIGKILL at the N-th ``os.replace`` the
store performs (every data-file rename, the metadata switch), and once at a
random moment; the parent then checks what is on disk.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from snapfit.dataset import Dataset, validate
from snapfit.errors import ValidationError

CHILD = textwrap.dedent(
    """
    import os, signal, sys
    sys.path.insert(0, {tests!r})
    from trialgen import channels, fixture_trials
    import snapfit.dataset.store as store

    kill_at = int(sys.argv[2])
    calls = [0]
    real_replace = os.replace

    def replace(src, dst):
        calls[0] += 1
        if calls[0] == kill_at:
            os.kill(os.getpid(), signal.SIGKILL)
        real_replace(src, dst)

    store.os.replace = replace
    store.write_dataset(sys.argv[1], fixture_trials(int(sys.argv[3]), start=int(sys.argv[4])),
                        channels(), trials_per_file=4)
    print("completed", calls[0])
    """
)


def run_child(path: Path, kill_at: int, n: int, start: int) -> subprocess.CompletedProcess:
    script = CHILD.format(tests=str(Path(__file__).parents[1]))
    return subprocess.run(
        [sys.executable, "-c", script, str(path), str(kill_at), str(n), str(start)],
        capture_output=True,
        text=True,
    )


def replace_count(tmp_path: Path, n: int, path: Path | None = None, start: int = 0) -> int:
    r = run_child(path or tmp_path / "count", 10**9, n, start)
    assert r.returncode == 0, r.stderr
    return int(r.stdout.split()[1])


def test_killed_new_write_never_validates(tmp_path: Path) -> None:
    total = replace_count(tmp_path, 10)
    assert total >= 5  # 3 data files + metadata files + the meta switch + the card link
    for k in range(1, total + 1):
        path = tmp_path / f"new{k}"
        r = run_child(path, k, 10, 0)
        assert r.returncode == -signal.SIGKILL
        if k == total:
            # the last rename links README.md -> meta/README.md, after the commit point:
            # the dataset is complete, its card in meta/, and the next write links it
            assert validate(path)["counts"]["trials"] == 10
            assert (path / "meta/README.md").is_file() and not (path / "README.md").exists()
            continue
        with pytest.raises(ValidationError):
            validate(path)


def test_killed_append_keeps_old_dataset(tiny_dataset: Path, tmp_path: Path) -> None:
    import shutil

    old_info = json.loads((tiny_dataset / "meta/info.json").read_text())
    old_trial = Dataset(tiny_dataset).read_trial(7)
    counted = tmp_path / "count-append"
    shutil.copytree(tiny_dataset, counted, symlinks=True)
    total = replace_count(tmp_path, 9, counted, 100)  # the card is linked already: no link
    for k in range(1, total + 1):
        path = tmp_path / f"app{k}"
        shutil.copytree(tiny_dataset, path, symlinks=True)
        r = run_child(path, k, 9, 100)
        assert r.returncode == -signal.SIGKILL
        info = validate(path)  # still a valid dataset ...
        assert info["counts"] == old_info["counts"]  # ... with exactly the old trials
        assert Dataset(path).read_trial(7).equals(old_trial)
        # and the next append cleans up the orphans and succeeds
        r = run_child(path, 10**9, 9, 100)
        assert r.returncode == 0, r.stderr
        assert validate(path)["counts"]["trials"] == 21


def test_sigterm_at_random_moment(tiny_dataset: Path) -> None:
    script = CHILD.format(tests=str(Path(__file__).parents[1]))
    p = subprocess.Popen([sys.executable, "-c", script, str(tiny_dataset), "0", "300", "500"])
    time.sleep(1.5)
    p.send_signal(signal.SIGKILL)
    p.wait()
    info = validate(tiny_dataset)
    assert info["counts"]["trials"] in (12, 312)
