"""Paths that give data once, from a writer thread: a FIFO (``mkfifo``) or a pipe at /dev/fd/N.

The pipe is what bash's process substitution ``<(cat cam.yml)`` gives a
command. Shared by the tests of every reader that takes such a path.
"""

from __future__ import annotations

import contextlib
import os
import threading
from collections.abc import Iterator
from pathlib import Path

import pytest

__all__ = ["fed", "posix_only"]

posix_only = pytest.mark.skipif(not (hasattr(os, "mkfifo") and os.path.isdir("/dev/fd")), reason="POSIX")


@contextlib.contextmanager
def fed(tmp_path: Path, data: bytes, how: str, name: str = "fifo") -> Iterator[Path]:
    """A path that gives *data* once: a FIFO *name* in *tmp_path* (*how* ``"fifo"``) or a pipe.

    A writer whose reader never came (the code under test did not open the
    path) is let go when the test ends.
    """
    if how == "fifo":
        path = tmp_path / name
        os.mkfifo(path)
        read_end = None
    else:
        read_end, write_end = os.pipe()
        path = Path(f"/dev/fd/{read_end}")

    def write() -> None:
        with contextlib.suppress(BrokenPipeError):  # a reader that stopped early
            if how == "fifo":
                with open(path, "wb") as fifo:  # waits for a reader
                    fifo.write(data)
            else:
                with os.fdopen(write_end, "wb") as pipe:
                    pipe.write(data)

    writer = threading.Thread(target=write, daemon=True)
    writer.start()
    try:
        yield path
    finally:
        writer.join(timeout=2)
        if writer.is_alive() and how == "fifo":  # never opened: open it, so that the writer's open returns
            os.close(os.open(path, os.O_RDONLY | os.O_NONBLOCK))
        if writer.is_alive() and read_end is not None:
            os.close(read_end)
            read_end = None
        writer.join(timeout=10)
        if read_end is not None:
            os.close(read_end)
