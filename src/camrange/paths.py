"""Looking at a path without raising: what it is, nothing there, or the system's refusal.

``Path.exists()``, ``is_dir()`` and ``is_file()`` raise ``PermissionError`` for
a path under a folder without search permission (Python 3.11 to 3.13: they
swallow "no such file" only), so every reader that asked them let a bare
``F: Permission denied`` through. :func:`look` tells the three cases apart once,
for the readers and the output checks to say each in their own words.
"""

from __future__ import annotations

import os
import stat

__all__ = ["exists", "is_folder", "is_regular_file", "look"]


def look(path: str | os.PathLike[str], follow_links: bool = True) -> tuple[int | None, OSError | None]:
    """The ``st_mode`` of *path* (a link: of its target, or its own), or None and why there is none.

    Parameters
    ----------
    path : str or PathLike
    follow_links : bool
        Look at what a link points to (``os.stat``), or at the link itself
        (``os.lstat``: what a rename over *path* replaces).

    Returns
    -------
    mode : int or None
        None when nothing can be looked at there.
    refusal : OSError or None
        None when *path* does not exist (no such file, a dangling link, a
        file on its way, an impossible name); the system's error when it
        refuses the look (a folder on the way without search permission).

    Examples
    --------
    >>> look("/no/such/place")
    (None, None)
    >>> stat.S_ISDIR(look(".")[0])
    True
    """
    try:
        return (os.stat(path) if follow_links else os.lstat(path)).st_mode, None
    except (FileNotFoundError, NotADirectoryError, ValueError):  # ValueError: a NUL in the name
        return None, None
    except OSError as exc:
        return None, exc


def exists(path: str | os.PathLike[str]) -> bool:
    """Whether *path* (a link: its target) can be looked at; False where the system refuses the look."""
    return look(path)[0] is not None


def is_folder(path: str | os.PathLike[str]) -> bool:
    """Whether *path* is a folder (or a link to one); False where it cannot be looked at.

    Such a path is no folder here, and its reader then says why it cannot be
    read (:func:`camrange.imagefiles.why_unreadable`, :func:`camrange.textfiles.read_text`).
    """
    mode = look(path)[0]
    return mode is not None and stat.S_ISDIR(mode)


def is_regular_file(path: str | os.PathLike[str]) -> bool:
    """Whether *path* is a regular file (or a link to one); False where it cannot be looked at."""
    mode = look(path)[0]
    return mode is not None and stat.S_ISREG(mode)
