"""Every `snapfit ...` line the README shows composes against its command's config.

Execution of each command is covered by the area tests; this keeps the README from
drifting: a renamed key, group or command makes this test fail.
"""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from snapfit.app import check_overrides
from snapfit.benchmarks.speed import AREAS
from snapfit.cli import COMMANDS

README = Path(__file__).parents[1] / "README.md"


def readme_commands() -> list[str]:
    blocks = re.findall(r"```bash\n(.*?)```", README.read_text(), flags=re.S)
    lines = [ln.strip() for b in blocks for ln in b.splitlines()]
    return [ln for ln in lines if ln.startswith(("snapfit ", "python -m snapfit."))]


def split_command(line: str) -> tuple[str, list[str]]:
    words = shlex.split(line, comments=True)
    assert words[0] == "snapfit"
    if len(words) > 2 and f"{words[1]} {words[2]}" in COMMANDS:
        return f"{words[1]} {words[2]}", words[3:]
    return words[1], words[2:]


def test_readme_shows_commands() -> None:
    assert len(readme_commands()) >= 20


@pytest.mark.parametrize("line", readme_commands())
def test_readme_command_composes(line: str) -> None:
    if line.startswith("python -m snapfit.benchmarks.speed"):
        assert shlex.split(line, comments=True)[3] in AREAS
        return
    if line.startswith("python -m"):
        return
    name, args = split_command(line)
    assert name in COMMANDS, f"README shows unknown command {name!r}"
    check_overrides(COMMANDS[name].config, args)
