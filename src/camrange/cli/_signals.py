"""SIGTERM and SIGHUP end a run as Ctrl-C does: what was written is finished, one line says so.

Python turns SIGINT (Ctrl-C) into :class:`KeyboardInterrupt`, which the
commands catch to finish what they write (``measure`` writes ``summary.json``
and closes its videos). SIGTERM (``kill``, ``timeout``, ``docker stop``,
systemd) and SIGHUP (the terminal closed) killed the process on the spot,
saying nothing, writing no summary and leaving the videos unplayable. While
:func:`terminated_as_interrupted` is active they raise :class:`Terminated`, a
``KeyboardInterrupt``, so every path that handles Ctrl-C handles them; the exit
code is the shell's for the signal (``128 + n``: 143 for SIGTERM, 129 for
SIGHUP; 130 for Ctrl-C). A signal ignored when camrange starts (``nohup``) stays
ignored.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading
from collections.abc import Iterator

__all__ = ["Terminated", "exit_code", "received", "said", "say", "terminated_as_interrupted"]

#: The signals that end a run as Ctrl-C does, where the platform has them.
SIGNALS: tuple[signal.Signals, ...] = tuple(
    getattr(signal, name) for name in ("SIGTERM", "SIGHUP") if hasattr(signal, name)
)


class Terminated(KeyboardInterrupt):
    """A SIGTERM or SIGHUP, raised where the program was, so that it ends as after Ctrl-C."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


#: The signals received while :func:`terminated_as_interrupted` is active, SIGINT included.
_received: list[int] = []
#: Whether the end has been said (by :func:`say`): said once, by the command or by the CLI.
_said: list[bool] = [False]


def _terminate(signum: int, _frame: object) -> None:
    _received.append(signum)
    raise Terminated(signum)


def _interrupt(signum: int, _frame: object) -> None:
    _received.append(signum)  # Typer turns the KeyboardInterrupt into an exit code of 130
    raise KeyboardInterrupt


@contextlib.contextmanager
def terminated_as_interrupted() -> Iterator[None]:
    """Within the block SIGTERM and SIGHUP raise :class:`Terminated`, and every signal is noted.

    Outside the main thread, nothing changes (handlers are the main thread's).
    """
    _received.clear()
    _said[0] = False
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {}
    handlers = {sig: _terminate for sig in SIGNALS}
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:  # not ignored (`cmd &`)
        handlers[signal.SIGINT] = _interrupt
    for sig, handler in handlers.items():
        before = signal.getsignal(sig)
        if before is signal.SIG_IGN:  # nohup, or a parent that wants it ignored
            continue
        previous[sig] = before
        signal.signal(sig, handler)
    try:
        yield
    finally:
        for sig, before in previous.items():
            signal.signal(sig, before)


def received() -> bool:
    """Whether Ctrl-C, SIGTERM or SIGHUP came during the run."""
    return bool(_received)


def _signum(exc: BaseException | None) -> int | None:
    """The signal behind *exc* (None: Ctrl-C); without *exc*, the last one received (None: none or SIGINT)."""
    if exc is None:
        n = _received[-1] if _received else None
        return None if n == signal.SIGINT else n
    return exc.signum if isinstance(exc, Terminated) else None


def exit_code(exc: BaseException | None = None) -> int:
    """The exit code after *exc* (or the last signal received): ``128 + n``, 130 for Ctrl-C.

    Examples
    --------
    >>> exit_code(Terminated(15)), exit_code(KeyboardInterrupt())
    (143, 130)
    """
    n = _signum(exc)
    return 128 + (signal.SIGINT if n is None else n)


def said(exc: BaseException | None = None) -> str:
    """How the end is said: ``interrupted`` (Ctrl-C), ``terminated (SIGTERM)``, ``terminated (SIGHUP)``.

    Examples
    --------
    >>> said(Terminated(15)), said(KeyboardInterrupt())
    ('terminated (SIGTERM)', 'interrupted')
    """
    n = _signum(exc)
    return "interrupted" if n is None else f"terminated ({signal.Signals(n).name})"


def say(what_stays: str = "", exc: BaseException | None = None) -> int:
    """Say the end on stderr once (``camrange: interrupted; <what_stays>``) and give its exit code."""
    if not _said[0]:
        _said[0] = True
        sys.stderr.write(f"camrange: {said(exc)}{'; ' + what_stays if what_stays else ''}\n")
        sys.stderr.flush()
    return exit_code(exc)
