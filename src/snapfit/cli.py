"""``snapfit <command> [key=value ...]`` — every command is a hydra app.

Each command has its own primary config ``conf/<config>.yaml``, so hydra's
``-m`` multirun, launchers (``hydra/launcher=joblib``) and ``--cfg job`` work
everywhere. Overrides are composed once up front: an unknown key or group
option is reported in one sentence with exit code 2 instead of hydra's
multi-line error.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from dataclasses import dataclass

from snapfit import interrupt
from snapfit.errors import EXIT_INTERRUPTED, EXIT_USAGE


@dataclass(frozen=True)
class Command:
    target: str  # "module:function" taking the composed DictConfig
    config: str  # primary config name in snapfit/conf
    help: str
    needs: tuple[str, ...] = ()  # modules of optional extras (snapfit.extras) it cannot run without


COMMANDS: dict[str, Command] = {
    "synth": Command(
        "snapfit.synth.shards:main",
        "synth",
        "synthesise a dataset with MuJoCo physics",
        needs=("mujoco",),
    ),
    "validate": Command(
        "snapfit.dataset.validate:main", "validate", "check a dataset against the snapfit/1 format"
    ),
    "merge": Command(
        "snapfit.dataset.merge:main",
        "merge",
        "datasets -> one dataset (files moved, not re-encoded)",
    ),
    "info": Command("snapfit.dataset.summary:main", "info", "summarise a dataset's trials"),
    "plot": Command("snapfit.dataset.plots:main", "plot", "PNG grids of snap signatures per part"),
    "ingest": Command(
        # lerobot= is read there; every other input goes on to snapfit.dataset.ingest:main
        "snapfit.dataset.ingest_lerobot:main",
        "ingest",
        "ROS 2 MCAP / CSV / Parquet / LeRobot v3 -> dataset",
    ),
    "export": Command(
        "snapfit.dataset.export:main", "export", "dataset trials -> ROS 2 MCAP / LeRobot v3"
    ),
    "label propose": Command(
        "snapfit.dataset.labels:propose_main",
        "label_propose",
        "propose snap onsets from transients",
    ),
    "label apply": Command(
        "snapfit.dataset.labels:apply_main", "label_apply", "merge a corrected label file"
    ),
    "download": Command(
        "snapfit.loaders.download:main", "download", "fetch a published dataset by name"
    ),
    "publish": Command(
        "snapfit.dataset.publish:publish_main",
        "publish",
        "pack a dataset into a versioned archive + registry entry",
    ),
    "train": Command(
        "snapfit.models.train:main", "train", "train a detector, write metrics + checkpoint"
    ),
    "eval": Command(
        "snapfit.models.evaluate:main", "eval", "re-evaluate a checkpoint on a dataset"
    ),
    "bench": Command(
        "snapfit.benchmarks.bench:main", "bench", "hydra sweeps -> the paper's tables"
    ),
    "bench aggregate": Command(
        "snapfit.benchmarks.aggregate:main", "bench_aggregate", "rebuild tables from a sweep dir"
    ),
    "closedloop": Command(
        "snapfit.closedloop.app:main",
        "closedloop",
        "bimanual DS + VIC insertion, detector in loop",
        needs=("mujoco",),
    ),
    "viz": Command(
        "snapfit.viz.app:main", "viz", "rerun recordings of trials and episodes", needs=("rerun",)
    ),
    "demo": Command(
        "snapfit.demo:main",
        "demo",
        "the main job: run the whole pipeline end to end",
        needs=("mujoco", "rerun"),
    ),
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


def missing_module(modules: tuple[str, ...]) -> str | None:
    """The first of ``modules`` that cannot be imported (found, not imported: cheap)."""
    for m in modules:
        try:
            if importlib.util.find_spec(m) is None:
                return m
        except (ImportError, ValueError):
            return m
    return None


def _exit_on_sigterm() -> None:
    """SIGTERM (a scheduler's stop, `kill`) unwinds like Ctrl-C: ``finally`` blocks and
    context managers run, so a multirun's launcher shuts its workers down and temporary
    files are removed, instead of the process vanishing with its workers left running."""
    import signal
    import threading

    def stop(signum: int, frame: object) -> None:
        raise SystemExit(128 + signum)

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, stop)


def main(argv: list[str] | None = None) -> None:
    _exit_on_sigterm()
    interrupt.hold_during_startup()
    try:
        _main(argv)
        interrupt.begin_work()  # a command that ended without work: a held Ctrl-C now
    except KeyboardInterrupt:
        print("snapfit: interrupted", file=sys.stderr)
        sys.exit(EXIT_INTERRUPTED)


def _main(argv: list[str] | None) -> None:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help", "help"):
        print(usage())
        sys.exit(0 if argv else EXIT_USAGE)
    name, rest = argv[0], argv[1:]
    if rest and f"{name} {rest[0]}" in COMMANDS:  # two-word commands: `label propose`
        name, rest = f"{name} {rest[0]}", rest[1:]
    if name not in COMMANDS:
        print(
            f"snapfit: unknown command {name!r}; run `snapfit --help` for the list", file=sys.stderr
        )
        sys.exit(EXIT_USAGE)
    cmd = COMMANDS[name]
    missing = missing_module(cmd.needs)
    if missing:  # before hydra, torch or any work: one line naming the extra
        from snapfit.extras import missing_extra

        print(f"snapfit: {missing_extra(f'`snapfit {name}`', missing)}", file=sys.stderr)
        sys.exit(EXIT_USAGE)
    from snapfit.app import run_command

    module, func = cmd.target.split(":")
    run_command(name, cmd.config, lambda: getattr(importlib.import_module(module), func), rest)


if __name__ == "__main__":
    main()
