"""Decode image files for the commands: library chatter silenced, refusals as ``None``.

OpenCV raises (rather than returning ``None``) for a file whose header claims
more pixels than ``CV_IO_MAX_IMAGE_PIXELS`` (2^30 by default): a damaged or
hostile PNG that says it is 100000 x 100000. Every reader of user images
goes through these functions, so that such a file is one more
"not a decodable image" for the caller to name, and libpng's and libjpeg's
own lines stay off the CLI's stderr (:mod:`camrange.native_stderr`).

:func:`imread` decodes a regular file from its bytes (:func:`imdecode`), as
``camrange measure`` and ``camrange convert`` read images: ``cv2.imread``
decodes a truncated JPEG as far as it goes (libjpeg's "Premature end of JPEG
file" warning, the rest grey) and returns it, where ``cv2.imdecode`` refuses it.
A half-downloaded photo is then one more file that is not an image, not a
measurement of a grey half.

OpenCV turns a photo upright by its EXIF Orientation tag for ``IMREAD_COLOR``
and ``IMREAD_GRAYSCALE``, not for ``IMREAD_UNCHANGED``; :func:`imdecode_upright`
keeps every channel and bit depth and turns the image as OpenCV's own decoder would.
"""

from __future__ import annotations

import struct
from pathlib import Path

import cv2
import numpy as np

from camrange import native_stderr

__all__ = ["imdecode", "imdecode_upright", "imread", "turn_upright"]


def imread(path: str | Path, flags: int = cv2.IMREAD_COLOR) -> np.ndarray | None:
    """The image in file *path* as ``cv2.imread`` gives it, or None where OpenCV will not decode it whole.

    A regular file is read and decoded from memory (:func:`imdecode`), so that
    a truncated JPEG is None rather than its first rows over grey (the
    module doc). EXIF orientation is applied as ``cv2.imread`` applies it (for
    ``IMREAD_COLOR`` and ``IMREAD_GRAYSCALE``). A FIFO or a device is left to
    ``cv2.imread``, which waits for a writer as ``cat`` would and then cannot
    seek it (None); a missing file or a folder is None.

    Parameters
    ----------
    path : str or Path
    flags : int
        OpenCV's ``IMREAD_*`` flags.

    Returns
    -------
    numpy.ndarray or None
        The image as OpenCV reads it.

    Examples
    --------
    >>> import tempfile
    >>> jpeg = cv2.imencode(".jpg", np.full((64, 64, 3), 200, np.uint8))[1].tobytes()
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     _ = (Path(folder) / "cut.jpg").write_bytes(jpeg[: len(jpeg) // 2])
    ...     _ = (Path(folder) / "whole.jpg").write_bytes(jpeg)
    ...     imread(Path(folder) / "cut.jpg") is None, imread(Path(folder) / "whole.jpg").shape
    (True, (64, 64, 3))
    """
    path = Path(path)
    if path.is_file():
        try:
            data = np.frombuffer(path.read_bytes(), np.uint8)
        except OSError:  # no permission, or gone since
            return None
        return imdecode(data, flags)
    if not path.exists() or path.is_dir():
        return None
    with native_stderr.quiet():
        try:
            return cv2.imread(str(path), flags)
        except cv2.error:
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


#: EXIF Orientation 2-8 as OpenCV applies it: (transpose first, then the axes flipped).
_EXIF_TURNS: dict[int, tuple[bool, tuple[int, ...]]] = {
    2: (False, (1,)),
    3: (False, (0, 1)),
    4: (False, (0,)),
    5: (True, ()),
    6: (True, (1,)),
    7: (True, (0, 1)),
    8: (True, (0,)),
}


def _exif_orientation(exif: bytes) -> int:
    """The Orientation tag (0x0112) of an EXIF block in TIFF form; 1 (upright) if absent or unreadable."""
    tiff = exif[6:] if exif.startswith(b"Exif\0\0") else exif
    order = {b"II": "<", b"MM": ">"}.get(tiff[:2])
    if order is None or len(tiff) < 8:
        return 1
    (ifd,) = struct.unpack_from(order + "I", tiff, 4)
    if ifd + 2 > len(tiff):
        return 1
    (n,) = struct.unpack_from(order + "H", tiff, ifd)
    for at in range(ifd + 2, min(ifd + 2 + 12 * n, len(tiff) - 11), 12):
        tag, kind = struct.unpack_from(order + "HH", tiff, at)
        if tag == 0x0112 and kind == 3:  # SHORT
            (value,) = struct.unpack_from(order + "H", tiff, at + 8)
            return value if value in _EXIF_TURNS else 1
    return 1


def imdecode_upright(data: np.ndarray, flags: int = cv2.IMREAD_UNCHANGED) -> tuple[np.ndarray, int] | None:
    """A decode of a file's bytes (``IMREAD_UNCHANGED`` by default) turned upright by its EXIF orientation.

    Alpha, one channel and 16 bits are kept (unlike ``IMREAD_COLOR``), and the
    image is the way up ``IMREAD_COLOR`` reads it (unlike ``IMREAD_UNCHANGED``).
    OpenCV before 4.12 (no ``cv2.imdecodeWithMetadata``) gives no EXIF: the
    image is then as stored, orientation 1.

    Parameters
    ----------
    data : numpy.ndarray, shape (N,), uint8
        The file's bytes.
    flags : int
        OpenCV's ``IMREAD_*`` flags; the image is the one ``imdecode`` gives with
        them (``IMREAD_COLOR``: as OpenCV's own colour read turns it), and the
        orientation comes with it, from one decode.

    Returns
    -------
    (image, orientation) or None
        The upright image and the EXIF orientation turned (1-8, 1 = none), or
        None where OpenCV will not decode the bytes.
    """
    if data.size == 0:
        return None
    img: np.ndarray | None
    with native_stderr.quiet():
        try:
            # the turn is made here, once, for every flag (IMREAD_UNCHANGED, -1, never turns)
            stored = flags if flags == cv2.IMREAD_UNCHANGED else flags | cv2.IMREAD_IGNORE_ORIENTATION
            if hasattr(cv2, "imdecodeWithMetadata"):
                img, kinds, blocks = cv2.imdecodeWithMetadata(data, stored)
            else:  # pragma: no cover - OpenCV < 4.12: no EXIF, so OpenCV's own turn is kept
                img, kinds, blocks = cv2.imdecode(data, flags), (), ()
        except cv2.error:
            return None
    if img is None or img.size == 0:
        return None
    exif_kind = getattr(cv2, "IMAGE_METADATA_EXIF", 0)
    exif = [np.asarray(b, np.uint8).tobytes() for k, b in zip(kinds, blocks, strict=False) if k == exif_kind]
    orientation = _exif_orientation(exif[0]) if exif else 1
    return turn_upright(img, orientation), orientation


def turn_upright(image: np.ndarray, orientation: int) -> np.ndarray:
    """Stored pixels turned the way EXIF *orientation* (1-8; 1 or unknown: as is) shows them.

    As :func:`imdecode_upright` turns a photo, for pixels that lie in its
    stored frame without a tag of their own (a mask made from a photo as stored).

    Examples
    --------
    >>> turn_upright(np.array([[1, 2], [3, 4]]), 6).tolist()  # 6: turned 90 deg clockwise to view
    [[3, 1], [4, 2]]
    """
    transpose, flipped = _EXIF_TURNS.get(orientation, (False, ()))
    if transpose:
        image = np.swapaxes(image, 0, 1)
    if flipped:
        image = np.flip(image, flipped)
    return np.ascontiguousarray(image)
