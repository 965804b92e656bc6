"""Hydra plumbing shared by every command: compose-time checks and error reporting."""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any

import hydra
from hydra import compose, initialize_config_module
from hydra.core.global_hydra import GlobalHydra
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.errors import HydraException
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from snapfit import interrupt
from snapfit.errors import EXIT_INTERRUPTED, EXIT_USAGE, SnapfitError
from snapfit.extras import from_import_error, launcher_hint
from snapfit.schemas import register
from snapfit.structured import check

CONF_MODULE = "snapfit.conf"


def _first_of_sweeps(overrides: list[str], multirun: bool) -> list[str]:
    """Replace each sweep (``a=1,2``, ``range(...)``) by its first value so the
    composition check sees a single concrete config."""
    parsed = OverridesParser.create().parse_overrides(overrides)
    out = []
    for o in parsed:
        if o.is_sweep_override():
            if not multirun:
                raise SnapfitError(
                    f"`{o.input_line}` is a sweep: add -m to run one job per value, "
                    f"or give a list as {o.get_key_element()}=[...]"
                )
            first = next(iter(o.sweep_string_iterator()))
            out.append(f"{o.get_key_element()}={first}")
        else:
            out.append(o.input_line)
    return out


def _one_line(err: BaseException) -> str:
    msg = str(err).strip().splitlines()
    text = msg[0] if msg else err.__class__.__name__
    cause = err.__cause__
    if cause is not None and str(cause).strip():
        text = f"{text.rstrip('.')}: {str(cause).strip().splitlines()[0]}"
    return text


def check_overrides(config: str, overrides: list[str]) -> DictConfig:
    """Compose the config the way the app will; raise SnapfitError on a bad override."""
    hydra_args = [a for a in overrides if not a.startswith("-")]
    multirun = bool({"-m", "--multirun"}.intersection(overrides))
    register(config)
    try:
        concrete = _first_of_sweeps(hydra_args, multirun)
        GlobalHydra.instance().clear()
        with initialize_config_module(CONF_MODULE, version_base="1.3"):
            cfg = compose(config, overrides=concrete, return_hydra_config=True)
        check(cfg)  # keys the schemas do not declare, ranges: still before any work
        return cfg
    except SnapfitError as e:
        raise SnapfitError(f"bad override for `{config}`: {e}") from None
    except (HydraException, OmegaConfBaseException, ValueError) as e:
        hint = launcher_hint(str(e))
        if hint:
            raise SnapfitError(f"`{config}`: {hint}") from None
        raise SnapfitError(f"bad override for `{config}`: {_one_line(e)}") from None
    finally:
        GlobalHydra.instance().clear()


def fail(message: str) -> None:
    print(f"snapfit: {message}", file=sys.stderr)
    sys.exit(EXIT_USAGE)


def guarded(fn: Callable[[DictConfig], Any], cfg: DictConfig) -> Any:
    """Run a command body; user errors become one line on stderr and exit 2."""
    try:
        interrupt.begin_work()
        return fn(cfg)
    except SnapfitError as e:
        fail(str(e))
    except OmegaConfBaseException as e:
        # e.g. a mandatory ``???`` value not given on the command line
        key = getattr(e, "full_key", None)
        if e.__class__.__name__ == "MissingMandatoryValue" and key:
            fail(f"missing required value {key!r} (give it as {key}=...)")
        fail(_one_line(e))
    except KeyboardInterrupt:
        print("snapfit: interrupted", file=sys.stderr)
        sys.exit(EXIT_INTERRUPTED)
    except ModuleNotFoundError as e:
        _fail_missing_extra(e)
    except OSError as e:
        # the last net for file errors a command did not name itself (a full disk,
        # a file size limit, a vanished mount): one line naming the file
        fail(_os_error(e))


def _fail_missing_extra(e: ModuleNotFoundError) -> None:
    """A module an optional extra provides: one line naming the extra; anything else
    is a broken install and keeps its traceback."""
    name = sys.argv[0].removeprefix("snapfit ") if sys.argv else "this command"
    err = from_import_error(f"`snapfit {name}`", e)
    if err is None:
        raise e
    fail(str(err))


def _os_error(e: OSError) -> str:
    why = e.strerror or _one_line(e)
    return f"{e.filename}: {why}" if e.filename else why


def run_command(name: str, config: str, resolve: Callable[[], Callable], argv: list[str]) -> None:
    info_flags = {"--help", "-h", "--hydra-help", "--cfg", "-c", "--info", "--resolve"}
    if not info_flags.intersection(argv):
        try:
            check_overrides(config, argv)
        except SnapfitError as e:
            fail(str(e))
    register(config)
    sys.argv = [f"snapfit {name}", *argv]
    try:
        fn = resolve()
    except ModuleNotFoundError as e:  # the command's module imports an extra's package
        _fail_missing_extra(e)

    @hydra.main(config_path="pkg://snapfit.conf", config_name=config, version_base="1.3")
    def app(cfg: DictConfig) -> Any:
        return guarded(fn, cfg)

    app()


def to_container(cfg: DictConfig) -> dict[str, Any]:
    return OmegaConf.to_container(cfg, resolve=True)  # type: ignore[return-value]
