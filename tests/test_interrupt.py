"""Ctrl-C is held during start-up and inside imports (snapfit.interrupt), in this process.

The end-to-end case (a real `snapfit train` interrupted while it imports) is
tests/test_bad_input.py::test_sigint_during_imports; these pin the two mechanisms
without depending on when the signal lands."""

from __future__ import annotations

import os
import signal
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from snapfit import interrupt


@pytest.fixture
def handlers() -> Iterator[None]:
    saved = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGALRM)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.setitimer(signal.ITIMER_REAL, 0)
    signal.signal(signal.SIGINT, saved[0])
    signal.signal(signal.SIGALRM, saved[1])
    interrupt._pending = False


def test_a_ctrl_c_during_startup_is_raised_when_the_work_begins(handlers: None) -> None:
    interrupt.hold_during_startup()
    os.kill(os.getpid(), signal.SIGINT)
    time.sleep(0.05)  # the handler runs here: held, not raised
    with pytest.raises(KeyboardInterrupt):
        interrupt.begin_work()
    interrupt.begin_work()  # raised once, not again


def test_an_ignored_sigint_stays_ignored(handlers: None) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    interrupt.hold_during_startup()
    interrupt.begin_work()
    assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN


def test_a_ctrl_c_inside_an_import_is_raised_after_it(
    handlers: None, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The module signals itself halfway through its body and still runs to its end: an
    interrupt raised there would have aborted a pybind11 extension's initialisation."""
    (tmp_path / "slow_to_import.py").write_text(
        "import os, signal, time\n"
        "os.kill(os.getpid(), signal.SIGINT)\n"
        "time.sleep(0.1)\n"
        "FINISHED = True\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    interrupt.begin_work()
    with pytest.raises(KeyboardInterrupt):
        import slow_to_import  # noqa: F401

        time.sleep(1.0)  # the retry (every 20 ms) lands here, after the import
    assert sys.modules.pop("slow_to_import").FINISHED


def test_a_ctrl_c_during_the_work_is_raised_where_it_lands(handlers: None) -> None:
    interrupt.begin_work()
    with pytest.raises(KeyboardInterrupt):
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(1.0)
