"""Text files of annotations and tables, read with one clear error naming the file.

A missing file, a binary one (an image given for a CSV) or one in another
encoding (UTF-16 from a spreadsheet) and a CSV the ``csv`` module cannot
parse each become one :class:`~camrange.errors.CamrangeError` naming the file;
a UTF-8 byte-order mark is accepted (:func:`camrange.textfiles.read_text`).
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

from camrange.errors import CamrangeError
from camrange.textfiles import read_text

__all__ = ["read_csv_rows", "read_text"]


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
