"""Text files given by a user, read with one clear error naming the file.

Camera files, KITTI calibrations, label files, layout annotations and tables
are all small UTF-8 text files. A missing or unreadable file, a binary one (an
image given for a camera file) or one in another encoding (UTF-16 from a
spreadsheet) each become one :class:`~camrange.errors.CamrangeError` naming
the file. A UTF-8 byte-order mark, which Windows editors and spreadsheets
write, is accepted everywhere.
"""

from __future__ import annotations

from pathlib import Path

from camrange.errors import CamrangeError

__all__ = ["read_text"]


def read_text(path: Path, what: str | None = None) -> str:
    """The UTF-8 text of *path* (a byte-order mark dropped), or a :class:`CamrangeError` naming it.

    Parameters
    ----------
    path : Path
        The file.
    what : str, optional
        What the file should be (``"camera file"``), for the message; without it
        the message names the encoding problem only.

    Raises
    ------
    CamrangeError
        ``cannot read camera file F: No such file or directory``, or
        ``F: not a camera file (not UTF-8 text; an image or a binary file?)``.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = Path(d) / "t.csv"; _ = p.write_bytes(bytes([0xEF, 0xBB, 0xBF]) + b"a,b")
    ...     read_text(p)
    'a,b'
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = Path(d) / "t.csv"; _ = p.write_bytes(bytes([0xFF, 0xFE, 0]))
    ...     read_text(p)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    camrange.errors.CamrangeError: .../t.csv: not a UTF-8 text file (binary, or another encoding ...)
    """
    try:
        return path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        if what is None:
            message = f"{path}: not a UTF-8 text file (binary, or another encoding such as UTF-16)"
        else:
            message = f"{path}: not a {what} (not UTF-8 text; an image or a binary file?)"
        raise CamrangeError(message) from None
    except OSError as exc:
        where = f"{what} {path}" if what is not None else f"{path}"
        raise CamrangeError(f"cannot read {where}: {exc.strerror or exc}") from exc
