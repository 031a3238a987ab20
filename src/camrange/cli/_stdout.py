"""Standard output that names itself when it cannot be written.

A command's output on a closed stdout (``camrange camera new ... >&-``) used to
vanish with exit code 0, Python having no ``sys.stdout`` then, and one on a
full disk (``> /dev/full``) was said as ``No space left on device``, naming no
file. While the CLI runs, :func:`named_stdout` puts in a stream that raises
:class:`OSError` naming ``standard output`` for both, which the CLI's ``main``
says in one line with exit code 2 (``camrange: error: standard output: it is
closed``). A reader that closes the pipe early (``EPIPE``) keeps its errno, and
click's quiet handling of it.
"""

from __future__ import annotations

import errno
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

__all__ = ["STDOUT_NAME", "named_stdout"]

#: How an error names the process's standard output (the ``filename`` of its :class:`OSError`).
STDOUT_NAME = "standard output"


class _NamedStdout:
    """*stream* (``sys.stdout``, or ``None`` when it is closed) whose write errors name it."""

    def __init__(self, stream: Any) -> None:
        self._stream = stream

    def write(self, text: str) -> int:
        if self._stream is None:
            if not text:
                return 0
            raise OSError(errno.EBADF, "it is closed", STDOUT_NAME)
        try:
            return int(self._stream.write(text))
        except OSError as exc:
            raise _named(exc) from None

    def flush(self) -> None:
        if self._stream is None:
            return
        try:
            self._stream.flush()
        except OSError as exc:
            raise _named(exc) from None

    def isatty(self) -> bool:
        return self._stream is not None and bool(self._stream.isatty())

    def fileno(self) -> int:
        if self._stream is None:
            raise OSError(errno.EBADF, "it is closed", STDOUT_NAME)
        return int(self._stream.fileno())

    @property
    def encoding(self) -> str:
        return "utf-8" if self._stream is None else str(self._stream.encoding)

    @property
    def errors(self) -> str:
        return "strict" if self._stream is None else str(self._stream.errors)

    def __getattr__(self, name: str) -> Any:
        if self._stream is None:
            raise AttributeError(name)
        return getattr(self._stream, name)


def _named(exc: OSError) -> OSError:
    """*exc* with ``standard output`` as its file (its errno kept: click's ``EPIPE`` handling reads it)."""
    if exc.errno is None or exc.filename is not None:
        return exc
    return OSError(exc.errno, exc.strerror, STDOUT_NAME)


@contextmanager
def named_stdout() -> Iterator[None]:
    """``sys.stdout`` whose failures name it, for the duration of the block; then the old one back.

    Inside the block, writing to a closed stdout raises ``OSError(EBADF, "it
    is closed", "standard output")``, and an ``OSError`` from writing or
    flushing an open one (``ENOSPC``, ``EIO``, ``EPIPE``) is raised again with
    ``standard output`` as its ``filename``.
    """
    previous = sys.stdout
    sys.stdout = _NamedStdout(previous)  # type: ignore[assignment,unused-ignore]
    try:
        yield
    finally:
        sys.stdout = previous
