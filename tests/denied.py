"""Files the user may not read, for the CLI tests of "Permission denied" on an input.

Not a root user: the files are made mode 000, as ``chmod 000`` makes them.
Root reads them anyway, so there the refusal is simulated where the system
would give it: ``os.access(F, R_OK)`` is False (the check Typer's ``Path``
parameters make before the command runs) and opening F (``open``,
``pathlib.Path.open``, ``numpy.fromfile``) raises ``PermissionError`` with the
system's reason, ``Permission denied`` (errno EACCES).
"""

from __future__ import annotations

import builtins
import errno
import io
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest

__all__ = ["deny_reading"]


def deny_reading(monkeypatch: pytest.MonkeyPatch, *paths: Path) -> None:
    """Make *paths* unreadable to the code under test, for the rest of the test."""
    if os.geteuid() != 0:  # the system refuses them (files of mode 000 in tmp_path are still removed)
        for path in paths:
            path.chmod(0)
        return
    denied = {os.path.abspath(p) for p in paths}

    def refused(file: Any) -> bool:
        return isinstance(file, (str, bytes, os.PathLike)) and os.path.abspath(os.fsdecode(file)) in denied

    def no_entry(file: Any) -> PermissionError:
        return PermissionError(errno.EACCES, os.strerror(errno.EACCES), os.fsdecode(file))

    real_access, real_open, real_fromfile = os.access, io.open, np.fromfile

    def access(path: Any, mode: int, *args: Any, **kwargs: Any) -> bool:
        if mode & os.R_OK and refused(path):
            return False
        return real_access(path, mode, *args, **kwargs)

    def open_(file: Any, *args: Any, **kwargs: Any) -> Any:
        if refused(file):
            raise no_entry(file)
        return real_open(file, *args, **kwargs)

    def fromfile(file: Any, *args: Any, **kwargs: Any) -> Any:
        if refused(file):
            raise no_entry(file)
        return real_fromfile(file, *args, **kwargs)

    monkeypatch.setattr(os, "access", access)
    monkeypatch.setattr(io, "open", open_)
    monkeypatch.setattr(builtins, "open", open_)
    monkeypatch.setattr(np, "fromfile", fromfile)
