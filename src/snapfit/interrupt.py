"""Ctrl-C that always ends in one line and exit 130, whenever it comes.

Two places in a command's life cannot take a KeyboardInterrupt:

- **start-up** (hydra composing the config, the command's modules importing): omegaconf
  builds its nodes under context managers whose cleanup fails on a half-built node, so
  the interrupt turns into an ``AttributeError`` traceback, exit 1;
- **a module's import**: torch's and mujoco's pybind11 extensions run Python code from
  C++ while they initialise, and an exception raised there cannot unwind through C++:
  the process aborts (``terminate called after throwing pybind11::error_already_set``,
  SIGABRT, exit -6).

So until the command's own work begins, Ctrl-C is held (nothing has been written yet)
and raised as the work begins; a second Ctrl-C during start-up exits at once. During the
work it is raised where it lands, so ``finally`` blocks remove temporary files, except
inside an import, where it is retried every 20 ms and raised once the import returns.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from types import FrameType

from snapfit.errors import EXIT_INTERRUPTED

_RETRY_S = 0.02
_pending = False


def _in_main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


def _interrupted_now() -> None:
    print("snapfit: interrupted", file=sys.stderr, flush=True)
    os._exit(EXIT_INTERRUPTED)


def _held(signum: int, frame: FrameType | None) -> None:
    global _pending
    if _pending:  # pressed twice: start-up is taking too long for the user
        _interrupted_now()
    _pending = True


def _inside_import(frame: FrameType | None) -> bool:
    while frame is not None:
        if frame.f_code.co_filename.startswith("<frozen importlib"):
            return True
        frame = frame.f_back
    return False


def _raise_outside_imports(signum: int, frame: FrameType | None) -> None:
    if _inside_import(frame):
        signal.signal(signal.SIGALRM, _raise_outside_imports)
        signal.setitimer(signal.ITIMER_REAL, _RETRY_S)
        return
    raise KeyboardInterrupt


def hold_during_startup() -> None:
    """From the first line of ``main``. A SIGINT the parent ignores stays ignored."""
    if _in_main_thread() and signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, _held)


def begin_work() -> None:
    """First thing in a command's body: a Ctrl-C held during start-up is raised here."""
    global _pending
    if not _in_main_thread() or signal.getsignal(signal.SIGINT) not in (
        _held,
        _raise_outside_imports,
        signal.default_int_handler,
    ):
        return
    signal.signal(signal.SIGINT, _raise_outside_imports)
    if _pending:
        _pending = False
        raise KeyboardInterrupt
