"""Decode image files for the commands: library chatter silenced, refusals as ``None``.

OpenCV raises (rather than returning ``None``) for a file whose header claims
more pixels than ``CV_IO_MAX_IMAGE_PIXELS`` (2^30 by default): a damaged or
hostile PNG that says it is 100000 x 100000. Every reader of user images
goes through these functions, so that such a file is one more
"not a decodable image" for the caller to name, and libpng's and libjpeg's
own lines stay off the CLI's stderr (:mod:`camrange.native_stderr`).

:func:`imread` decodes a regular file or a FIFO from its bytes (:func:`imdecode`), as
``camrange measure`` and ``camrange convert`` read images: ``cv2.imread``
decodes a truncated JPEG as far as it goes (libjpeg's "Premature end of JPEG
file" warning, the rest grey) and returns it, where ``cv2.imdecode`` refuses it
(OpenCV 4.11 and later, hence camrange's lower bound: 4.9 and 4.10 decode it too).
A half-downloaded photo is then one more file that is not an image, not a
measurement of a grey half.

OpenCV turns a photo upright by its EXIF Orientation tag for ``IMREAD_COLOR``
and ``IMREAD_GRAYSCALE``, not for ``IMREAD_UNCHANGED``; :func:`imdecode_upright`
keeps every channel and bit depth and turns the image as OpenCV's own decoder would.

A file that gives no image is said one way (``svf``, ``layout``, ``convert``),
``cannot read image PATH: REASON`` (``panorama``, ``mask``: what the file is
for), the reason from :func:`why_unreadable`: ``no such file``, ``a folder,
not an image``, ``an empty file (0 bytes)``, ``not a decodable image (a JPEG
file, damaged or cut short)``, ``not a decodable image (not in a format OpenCV
reads)``. :func:`read_image_file` reads a file once (a FIFO too, as
``camrange layout <(curl ...)`` gives one) and raises that line.
"""

from __future__ import annotations

import stat
import struct
from pathlib import Path

import cv2
import numpy as np

from camrange import native_stderr
from camrange.errors import CamrangeError
from camrange.paths import is_folder, is_regular_file, look

__all__ = [
    "decode_regular_file",
    "imdecode",
    "imdecode_upright",
    "imread",
    "is_folder",
    "is_regular_file",
    "read_image_file",
    "turn_upright",
    "why_unreadable",
]


def _format_of(head: bytes) -> str | None:
    """The format OpenCV decodes that a file's first 12 bytes begin, or None (text, HEIC, ...)."""
    if head.startswith(b"\xff\xd8\xff"):
        return "JPEG"
    if head.startswith(b"\x89PNG\r\n\x1a\n"):
        return "PNG"
    if head[:4] in (b"II*\0", b"MM\0*"):
        return "TIFF"
    if head.startswith(b"RIFF") and head[8:12] == b"WEBP":
        return "WebP"
    if head.startswith(b"BM") and head[6:10] == b"\0\0\0\0":  # BITMAPFILEHEADER's reserved words
        return "BMP"
    if head[:1] == b"P" and head[1:2] in b"123456" and head[2:3].isspace():
        return "PNM"
    return None


def why_unreadable(path: str | Path, data: np.ndarray | None = None, error: OSError | None = None) -> str:
    r"""Why the file *path* gives no image: the REASON of ``cannot read image PATH: REASON``.

    Parameters
    ----------
    path : str or Path
        The file (looked at only where *data* and *error* are None).
    data : numpy.ndarray, shape (N,), uint8, optional
        Its bytes, where they were read and OpenCV did not decode them.
    error : OSError, optional
        What reading it raised, where it did.

    Returns
    -------
    str
        One of ``no such file``, ``a folder, not an image``, ``not a regular
        file (a FIFO or a device?)``, the system's reason (``Permission
        denied``), ``an empty file (0 bytes)``, ``not a decodable image (a JPEG
        file, damaged or cut short)`` (a file that starts as an image of a
        format OpenCV reads), ``not a decodable image (not in a format OpenCV
        reads)`` (text, HEIC, ...).

    Examples
    --------
    >>> why_unreadable("missing.jpg"), why_unreadable("x.jpg", np.zeros(0, np.uint8))
    ('no such file', 'an empty file (0 bytes)')
    >>> why_unreadable("cut.jpg", np.frombuffer(b"\xff\xd8\xff\xe0 and no more", np.uint8))
    'not a decodable image (a JPEG file, damaged or cut short)'
    >>> why_unreadable("notes.jpg", np.frombuffer(b"hello", np.uint8))
    'not a decodable image (not in a format OpenCV reads)'
    """
    if error is not None:
        if isinstance(error, FileNotFoundError):
            return "no such file"
        if isinstance(error, IsADirectoryError):
            return "a folder, not an image"
        return error.strerror or str(error)
    if data is None:
        mode, refusal = look(path)
        if refusal is not None:  # a folder on the way without search permission
            return refusal.strerror or str(refusal)
        if mode is None:  # a dangling link too
            return "no such file"
        if stat.S_ISDIR(mode):
            return "a folder, not an image"
        return "not a decodable image" if stat.S_ISREG(mode) else "not a regular file (a FIFO or a device?)"
    if data.size == 0:
        return "an empty file (0 bytes)"
    kind = _format_of(data[:12].tobytes())
    if kind is None:
        return "not a decodable image (not in a format OpenCV reads)"
    return f"not a decodable image (a {kind} file, damaged or cut short)"


def _file_bytes(path: Path) -> tuple[np.ndarray | None, OSError | None]:
    """The bytes ``(N,) uint8`` of a regular file or a FIFO, read once; or None and what reading raised.

    A FIFO (``<(cat photo.jpg)``, a pipe on ``/dev/stdin``) is read to its
    end, waiting for a writer as ``cat`` would; it cannot be read twice. A
    folder or a device is None with no error (:func:`why_unreadable` says which).
    """
    try:
        mode = path.stat().st_mode
        if not (stat.S_ISREG(mode) or stat.S_ISFIFO(mode)):
            return None, None
        with path.open("rb") as file:
            return np.frombuffer(file.read(), np.uint8), None
    except OSError as exc:  # missing, no permission, or gone since
        return None, exc


def decode_regular_file(path: Path, flags: int = cv2.IMREAD_COLOR) -> tuple[np.ndarray | None, str]:
    """The image in the regular file *path*, or None and why not (:func:`why_unreadable`, without the path).

    For batches (``measure``'s folders, ``calibrate chessboard``): a FIFO or a
    device found among the images is named, never opened (it could block or
    never end), unlike :func:`read_image_file`, which reads a FIFO given on the
    command line as ``cat`` would. EXIF orientation as :func:`imdecode` applies it.
    """
    if not is_regular_file(path):  # missing, a folder, a FIFO, or a folder on the way refuses the look
        return None, why_unreadable(path)
    try:
        data = np.fromfile(str(path), dtype=np.uint8)
    except OSError as exc:  # no permission, or gone since the folder was listed
        return None, why_unreadable(path, error=exc)
    image = imdecode(data, flags)  # None for an empty file too
    if image is None or image.size == 0:
        return None, why_unreadable(path, data)
    return image, ""


def read_image_file(
    path: str | Path, what: str = "image", flags: int = cv2.IMREAD_UNCHANGED, upright: bool = True
) -> tuple[np.ndarray, int]:
    """The image in file *path*, read once and decoded, or the one line that says why not.

    Parameters
    ----------
    path : str or Path
        A regular file or a FIFO (read once, to its end).
    what : str
        What the file is, for the message (``image``, ``panorama``, ``mask``).
    flags : int
        OpenCV's ``IMREAD_*`` flags.
    upright : bool
        Turn the image by its EXIF orientation (:func:`imdecode_upright`); else
        it is as :func:`imdecode` gives it.

    Returns
    -------
    image : numpy.ndarray
    orientation : int
        The file's EXIF orientation (1-8; 1 = none): the one turned with
        *upright*; without it only read (a JPEG's or PNG's, as
        :func:`stored_orientation`), the image left as stored.

    Raises
    ------
    CamrangeError
        ``cannot read {what} {path}: {reason}`` (:func:`why_unreadable`).
    """
    data, error = _file_bytes(Path(path))
    decoded: tuple[np.ndarray, int] | None = None
    if data is not None:
        if upright:
            decoded = imdecode_upright(data, flags)
        else:
            img = imdecode(data, flags)
            decoded = (img, stored_orientation(data)) if img is not None and img.size else None
    if decoded is None:
        raise CamrangeError(f"cannot read {what} {path}: {why_unreadable(path, data, error)}")
    return decoded


def imread(path: str | Path, flags: int = cv2.IMREAD_COLOR) -> np.ndarray | None:
    """The image in file *path* as ``cv2.imread`` gives it, or None where OpenCV will not decode it whole.

    The file is read once and decoded from memory (:func:`imdecode`), so that
    a truncated JPEG is None rather than its first rows over grey (the
    module doc), and a FIFO (``<(cat photo.jpg)``) is read to its end, as
    ``cat`` would, where ``cv2.imread`` could not seek it. EXIF orientation is
    applied as ``cv2.imread`` applies it (for ``IMREAD_COLOR`` and
    ``IMREAD_GRAYSCALE``). A missing file, a folder or a device is None
    (:func:`read_image_file` says which).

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
    data, _ = _file_bytes(Path(path))
    return None if data is None else imdecode(data, flags)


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


def stored_orientation(data: np.ndarray) -> int:
    """The EXIF orientation (1-8; 1 = none or unreadable) a JPEG's or PNG's bytes declare, nothing decoded.

    For reads that keep the stored pixels (``camrange svf``), to say that a
    viewer shows them turned.

    Examples
    --------
    >>> stored_orientation(np.frombuffer(b"not an image", np.uint8))
    1
    """
    return _exif_orientation(_exif_block(np.asarray(data, np.uint8).tobytes()))


def _exif_block(data: bytes) -> bytes:
    """The EXIF block of a JPEG (APP1 ``Exif``) or a PNG (``eXIf`` chunk) file's bytes; b"" if none.

    The two formats whose EXIF orientation OpenCV's own read applies before
    4.12 (TIFF's decoder turns the image itself, WebP's is not applied), for
    OpenCV without ``cv2.imdecodeWithMetadata`` (4.11).
    """
    if data.startswith(b"\xff\xd8"):
        at = 2
        while at + 4 <= len(data) and data[at] == 0xFF:
            marker = data[at + 1]
            if marker in (0xD8, 0x01) or 0xD0 <= marker <= 0xD7 or marker == 0xFF:  # no length
                at += 1 if marker == 0xFF else 2
                continue
            if marker in (0xDA, 0xD9):  # the scan, or the end: no APP1 after them
                return b""
            (length,) = struct.unpack_from(">H", data, at + 2)
            segment = data[at + 4 : at + 2 + length]
            if marker == 0xE1 and segment.startswith(b"Exif\0\0"):
                return segment
            at += 2 + length
    elif data.startswith(b"\x89PNG\r\n\x1a\n"):
        at = 8
        while at + 8 <= len(data):
            length, kind = struct.unpack_from(">I4s", data, at)
            if kind == b"eXIf":
                return data[at + 8 : at + 8 + length]
            if kind == b"IEND":
                return b""
            at += 12 + length
    return b""


def imdecode_upright(data: np.ndarray, flags: int = cv2.IMREAD_UNCHANGED) -> tuple[np.ndarray, int] | None:
    """A decode of a file's bytes (``IMREAD_UNCHANGED`` by default) turned upright by its EXIF orientation.

    Alpha, one channel and 16 bits are kept (unlike ``IMREAD_COLOR``), and the
    image is the way up ``IMREAD_COLOR`` reads it (unlike ``IMREAD_UNCHANGED``).
    The EXIF block is OpenCV's (``cv2.imdecodeWithMetadata``, OpenCV 4.12 and
    later: JPEG, PNG, AVIF and, from 4.13, WebP) or, before 4.12, read here from
    a JPEG's APP1 segment or a PNG's ``eXIf`` chunk: the files OpenCV 4.11's
    own colour read turns (a TIFF's decoder turns it itself, at every version).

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
    exif_kind = getattr(cv2, "IMAGE_METADATA_EXIF", 0)
    with native_stderr.quiet():
        try:
            # the turn is made here, once, for every flag (IMREAD_UNCHANGED, -1, never turns)
            stored = flags if flags == cv2.IMREAD_UNCHANGED else flags | cv2.IMREAD_IGNORE_ORIENTATION
            if hasattr(cv2, "imdecodeWithMetadata"):  # flags by name: 4.x's second argument is metadata
                img, kinds, blocks = cv2.imdecodeWithMetadata(data, flags=stored)
            else:  # OpenCV < 4.12
                block = np.frombuffer(_exif_block(data.tobytes()), np.uint8)
                img, kinds, blocks = cv2.imdecode(data, stored), (exif_kind,), (block,)
        except cv2.error:
            return None
    if img is None or img.size == 0:
        return None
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
