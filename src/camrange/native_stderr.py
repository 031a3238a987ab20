"""Keep C libraries' own messages (libpng's, libjpeg's) off the CLI's stderr.

OpenCV's image decoders leave a damaged file's diagnosis to the library that
reads it, and libpng and libjpeg print it themselves, straight to file
descriptor 2 (``libpng error: Read Error``, ``Premature end of JPEG file``),
where Python's ``sys.stderr`` cannot catch it. The CLI names the problem in its
own one line, so it switches :func:`quiet` on (:func:`enable`) and wraps each
decode in it. Library users keep their stderr untouched: off by default.

Threads may decode at once (the read-ahead thread beside the main one): the
first to enter points descriptor 2 at ``/dev/null``, the last to leave points it
back, so nothing is lost for good. Python's own writes in that window (a
progress bar's refresh) are lost, a millisecond at a time.
"""

from __future__ import annotations

import contextlib
import os
import sys
import threading
from collections.abc import Iterator

__all__ = ["enable", "quiet"]

_lock = threading.Lock()
_enabled = False
_depth = 0
_saved_fd: int | None = None


def enable(on: bool = True) -> None:
    """Let :func:`quiet` redirect descriptor 2 (the CLI calls this once)."""
    global _enabled
    _enabled = on


@contextlib.contextmanager
def quiet() -> Iterator[None]:
    """Descriptor 2 goes to ``/dev/null`` inside the block, when :func:`enable` was called.

    Examples
    --------
    >>> import cv2, numpy as np
    >>> with quiet():
    ...     image = cv2.imdecode(np.frombuffer(b"not an image", np.uint8), cv2.IMREAD_COLOR)
    >>> image is None
    True
    """
    global _depth, _saved_fd
    if not _enabled:
        yield
        return
    with _lock:
        if _depth == 0:
            try:
                sys.stderr.flush()
                devnull = os.open(os.devnull, os.O_WRONLY)
                try:
                    _saved_fd = os.dup(2)
                    os.dup2(devnull, 2)
                finally:
                    os.close(devnull)
            except (OSError, ValueError):  # no descriptor 2 (a daemon), or a closed sys.stderr
                _saved_fd = None
        _depth += 1
    try:
        yield
    finally:
        with _lock:
            _depth -= 1
            if _depth == 0 and _saved_fd is not None:
                os.dup2(_saved_fd, 2)
                os.close(_saved_fd)
                _saved_fd = None
