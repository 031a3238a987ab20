"""Where pictures go: picture paths checked before any work, and written with one clear error.

A command that computes something and also draws it checks the picture's
path first (:func:`check_picture_path` for OpenCV's writers,
:func:`check_figure_path` for matplotlib's), so that a typo in an extension
or a folder given for a file is one line before the computation, not a
traceback after it. :func:`write_picture` creates the folder and turns
OpenCV's refusals into a :class:`~camrange.errors.CamrangeError`.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from camrange.errors import CamrangeError, require
from camrange.outputs import check_out_file

__all__ = ["check_figure_path", "check_picture_path", "write_picture"]


def check_picture_path(option: str, path: str | Path) -> None:
    """Raise :class:`CamrangeError` unless OpenCV can write an image to *path*.

    Parameters
    ----------
    option : str
        The CLI flag (or argument name) that gave *path*, for the message.
    path : str or Path
        The picture's file; its extension picks the format (``.png``, ``.jpg``,
        ``.tif``, ...). An existing folder is refused.

    Examples
    --------
    >>> check_picture_path("--picture", "out.png")
    >>> check_picture_path("--picture", "out.txt")
    Traceback (most recent call last):
    ...
    camrange.errors.CamrangeError: --picture out.txt: unknown image type '.txt' (.png, .jpg, .tif, ...)
    """
    path = Path(path)
    check_out_file(option, path, "picture", "picture.png")
    if not cv2.haveImageWriter(str(path)):
        kind = repr(path.suffix) if path.suffix else "(no extension)"
        raise CamrangeError(f"{option} {path}: unknown image type {kind} (.png, .jpg, .tif, ...)")


def check_figure_path(option: str, path: str | Path, feature: str) -> None:
    """Raise :class:`CamrangeError` unless matplotlib can save a figure to *path*.

    Imports matplotlib (so call it only when a figure is wanted): without it,
    :class:`~camrange.errors.OptionalDependencyError` names the extra to install.

    Parameters
    ----------
    option : str
        The CLI flag that gave *path*, for the message.
    path : str or Path
        The figure's file; its extension (``.png``, ``.svg``, ``.pdf``, ...) picks
        the format and must be one matplotlib writes. An existing folder is refused.
    feature : str
        What needs matplotlib, for the missing-extra message.
    """
    path = Path(path)
    check_out_file(option, path, "picture", "picture.png")
    figure = require("matplotlib.figure", "plot", feature)
    formats = figure.Figure().canvas.get_supported_filetypes()
    if path.suffix[1:].lower() not in formats:
        kind = repr(path.suffix) if path.suffix else "(no extension)"
        known = ", ".join(f".{k}" for k in sorted(formats))
        raise CamrangeError(f"{option} {path}: unknown figure type {kind} ({known})")


def write_picture(option: str, path: str | Path, picture: np.ndarray) -> Path:
    """Write *picture* with OpenCV, creating its folder; a :class:`CamrangeError` if it cannot.

    Parameters
    ----------
    option : str
        The CLI flag that gave *path*, for the message.
    path : str or Path
        Checked beforehand with :func:`check_picture_path`.
    picture : numpy.ndarray, shape (H, W) or (H, W, 3), uint8
        BGR (or grey) pixels.

    Returns
    -------
    Path
        *path*.
    """
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        ok = cv2.imwrite(str(path), picture)
    except cv2.error:
        ok = False
    if not ok:
        raise CamrangeError(f"{option} {path}: cannot write the picture (unwritable, or a full disk)")
    return path
