from __future__ import annotations

import subprocess
import sys
from pathlib import Path


def snapfit(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "snapfit.cli", *args], capture_output=True, text=True
    )


def test_help_lists_commands() -> None:
    r = snapfit("--help")
    assert r.returncode == 0
    from snapfit.cli import COMMANDS

    for name, cmd in COMMANDS.items():
        assert any(
            line.strip().startswith(name) and cmd.help in line for line in r.stdout.splitlines()
        )


def test_unknown_command() -> None:
    r = snapfit("frobnicate")
    assert r.returncode == 2
    assert r.stderr.strip() == (
        "snapfit: unknown command 'frobnicate'; run `snapfit --help` for the list"
    )


def test_unknown_key_one_line(tmp_path) -> None:
    r = snapfit("validate", f"path={tmp_path}", "colour=red")
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1 and "colour" in r.stderr
    assert "Traceback" not in r.stderr


def test_unknown_key_in_sweep(tmp_path) -> None:
    r = snapfit("validate", "-m", f"path={tmp_path}", "colour=red,blue")
    assert r.returncode == 2 and "colour" in r.stderr


def test_missing_required_value() -> None:
    r = snapfit("validate")
    assert r.returncode == 2
    assert "dataset" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_missing_dataset_dir(tmp_path) -> None:
    r = snapfit("validate", f"path={tmp_path / 'nope'}")
    assert r.returncode == 2 and "no such dataset directory" in r.stderr


def test_multirun_works_for_any_command(tiny_dataset, tmp_path) -> None:
    r = snapfit(
        "info",
        "-m",
        f"path={tiny_dataset},{tiny_dataset}",
        f"hydra.sweep.dir={tmp_path / 'sweep'}",
        "hydra/launcher=joblib",
        "hydra.launcher.n_jobs=2",
    )
    assert r.returncode == 0, r.stderr
    assert r.stdout.count("trials=12") == 2


def test_sweep_without_multirun_is_one_sentence(tmp_path) -> None:
    r = snapfit("validate", "path=a,b")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "add -m" in r.stderr and "Traceback" not in r.stderr


def test_path_is_a_deprecated_alias_of_dataset(tiny_dataset: Path) -> None:
    new = snapfit("validate", f"dataset={tiny_dataset}")
    old = snapfit("validate", f"path={tiny_dataset}")
    assert new.returncode == old.returncode == 0
    assert "deprecated" in old.stderr and "deprecated" not in new.stderr
    assert new.stdout == old.stdout
