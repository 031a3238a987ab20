"""Decode image files for the commands: library chatter silenced, refusals as ``None``.

OpenCV raises (rather than returning ``None``) for a file whose header claims
more pixels than ``CV_IO_MAX_IMAGE_PIXELS`` (2^30 by default): a damaged or
hostile PNG that says it is 100000 x 100000. Every reader of user images
goes through these two functions, so that such a file is one more
"not a decodable image" for the caller to name, and libpng's and libjpeg's
own lines stay off the CLI's stderr (:mod:`camrange.native_stderr`).
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from camrange import native_stderr

__all__ = ["imdecode", "imread"]


def imread(path: str | Path, flags: int = cv2.IMREAD_COLOR) -> np.ndarray | None:
    """``cv2.imread``, or None where OpenCV cannot or will not decode the file.

    Parameters
    ----------
    path : str or Path
    flags : int
        OpenCV's ``IMREAD_*`` flags.

    Returns
    -------
    numpy.ndarray or None
        The image as OpenCV reads it.
    """
    with native_stderr.quiet():
        try:
            return cv2.imread(str(path), flags)
        except cv2.error:  # e.g. a header claiming more than CV_IO_MAX_IMAGE_PIXELS
            return None


def imdecode(data: np.ndarray, flags: int = cv2.IMREAD_COLOR) -> np.ndarray | None:
    """``cv2.imdecode`` of a file's bytes ``(N,) uint8``, or None where OpenCV will not.

    Examples
    --------
    >>> imdecode(np.frombuffer(b"not an image", np.uint8)) is None
    True
    """
    if data.size == 0:
        return None
    with native_stderr.quiet():
        try:
            return cv2.imdecode(data, flags)
        except cv2.error:
            return None
