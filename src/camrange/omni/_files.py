"""Text files of annotations and tables, read with one clear error naming the file.

A missing file, a binary one (an image given for a CSV) or one in another
encoding (UTF-16 from a spreadsheet) and a CSV the ``csv`` module cannot
parse each become one :class:`~camrange.errors.CamrangeError` naming the file;
a UTF-8 byte-order mark is accepted.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

from camrange.errors import CamrangeError

__all__ = ["read_csv_rows", "read_text"]


def read_text(path: Path) -> str:
    """The UTF-8 text of *path* (a byte-order mark dropped), or a :class:`CamrangeError` naming it.

    Examples
    --------
    >>> import tempfile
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
        raise CamrangeError(
            f"{path}: not a UTF-8 text file (binary, or another encoding such as UTF-16)"
        ) from None
    except OSError as exc:
        raise CamrangeError(f"cannot read {path}: {exc.strerror or exc}") from exc


def read_csv_rows(path: Path) -> list[dict[str, str]]:
    """The rows of a CSV file with a header line, as dicts (:class:`csv.DictReader`).

    Raises
    ------
    CamrangeError
        Unreadable or non-UTF-8 file (:func:`read_text`), or a line the ``csv``
        module refuses (named ``path:line``).
    """
    reader = csv.DictReader(io.StringIO(read_text(path), newline=""))
    try:
        return list(reader)
    except csv.Error as exc:
        raise CamrangeError(f"{path}:{reader.reader.line_num}: not a valid CSV line ({exc})") from None
