"""``snapfit <command> [key=value ...]`` — every command is a hydra app.

Each command has its own primary config ``conf/<config>.yaml``, so hydra's
``-m`` multirun, launchers (``hydra/launcher=joblib``) and ``--cfg job`` work
everywhere. Overrides are composed once up front: an unknown key or group
option is reported in one sentence with exit code 2 instead of hydra's
multi-line error.
"""

from __future__ import annotations

import importlib
import sys
from dataclasses import dataclass

EXIT_USAGE = 2


@dataclass(frozen=True)
class Command:
    target: str  # "module:function" taking the composed DictConfig
    config: str  # primary config name in snapfit/conf
    help: str


COMMANDS: dict[str, Command] = {
    "validate": Command(
        "snapfit.dataset.validate:main", "validate", "check a dataset against the snapfit/1 format"
    ),
    "info": Command("snapfit.dataset.summary:main", "info", "summarise a dataset's trials"),
    "demo": Command("snapfit.demo:main", "demo", "the main job: run the whole pipeline end to end"),
}


def usage() -> str:
    width = max(map(len, COMMANDS))
    lines = [
        "usage: snapfit <command> [key=value ...] [-m] [--cfg job] [hydra overrides]",
        "",
        "commands:",
    ]
    lines += [f"  {name:<{width}}  {cmd.help}" for name, cmd in sorted(COMMANDS.items())]
    lines += [
        "",
        "`snapfit <command> --help` shows a command's config; `-m a=1,2` sweeps (hydra multirun).",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help", "help"):
        print(usage())
        sys.exit(0 if argv else EXIT_USAGE)
    name, rest = argv[0], argv[1:]
    if name not in COMMANDS:
        print(
            f"snapfit: unknown command {name!r}; run `snapfit --help` for the list", file=sys.stderr
        )
        sys.exit(EXIT_USAGE)
    from snapfit.app import run_command

    cmd = COMMANDS[name]
    module, func = cmd.target.split(":")
    run_command(name, cmd.config, lambda: getattr(importlib.import_module(module), func), rest)


if __name__ == "__main__":
    main()
