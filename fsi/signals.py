"""Clean stops on SIGINT (Ctrl-C) and SIGTERM.

:func:`install` (the CLI calls it first) makes both signals raise :class:`Stop`, a
``KeyboardInterrupt``, so that a stop during start-up unwinds through
the ``finally`` clauses (a staging folder removed, no temporary file left) and the CLI exits
with 128 + the signal number (130, 143) and a one-line message.

Inside a time loop, :func:`polling` turns a signal into a request (:func:`requested`) that the
loop checks once per step, so it stops between steps with a consistent state. Inside
:func:`deferred` (the clean-up: last snapshot, summary), a second signal is noted and
ignored so that the clean-up finishes; a third one raises :class:`Stop` again (the files
already written stay whole: every write is atomic).
"""

from __future__ import annotations

import contextlib
import logging
import signal

log = logging.getLogger("fsi")

SIGNALS = (signal.SIGINT, signal.SIGTERM)
_state = {"mode": "raise", "requested": None, "extra": 0}


class Stop(KeyboardInterrupt):
    """A stop signal raised into the main thread (a KeyboardInterrupt for existing handlers)."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum

    @property
    def exit_code(self) -> int:
        return 128 + self.signum


def _handler(signum, frame) -> None:
    mode = _state["mode"]
    if mode == "raise":
        # noted as well: a raise inside a ctypes callback (Numba's JIT calls back from llvmlite)
        # is printed and swallowed, so there only the note is left, for the time loop to stop on
        _state["requested"] = signum
        if frame is not None and "llvmlite" in frame.f_code.co_filename:
            return
        raise Stop(signum)
    if _state["requested"] is None:
        _state["requested"] = signum
        log.warning("%s: stopping after this step", signal.Signals(signum).name)
        return
    _state["extra"] += 1
    if mode == "defer" and _state["extra"] < 2:
        log.warning("still writing the output; a further signal aborts that (files stay whole)")
        return
    if mode == "poll":
        log.warning("stopping after this step (already requested)")
        return
    raise Stop(signum)


def install() -> None:
    """SIGINT and SIGTERM raise :class:`Stop` (main thread only)."""
    for s in SIGNALS:
        signal.signal(s, _handler)
    _state.update(mode="raise", requested=None, extra=0)


def requested() -> int | None:
    """The signal number of a stop requested while polling, else None."""
    return _state["requested"]


@contextlib.contextmanager
def _mode(mode: str):
    before = _state["mode"]
    _state["mode"] = mode
    try:
        yield
    finally:
        _state["mode"] = before


def polling():
    """Within: a signal sets :func:`requested` instead of raising."""
    return _mode("poll")


def deferred():
    """Within: the first signals are noted, not raised (a clean-up that must finish)."""
    return _mode("defer")
