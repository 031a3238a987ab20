"""Read numeric columns of a CSV file by name, with one-line errors for the user.

The one reader of the commands that take tables (the calibration readings of
:mod:`camrange.calibrate`, the results tables of ``camrange eval``): columns
are looked up by header name, extra columns are ignored, blank lines and
lines starting with ``#`` are skipped (not one whose first cell is a
spreadsheet's error value such as ``#N/A``: that is a row), and the separator
is a comma, a semicolon or a tab (whichever the header has most of). Every problem is a
:class:`~camrange.errors.CamrangeError` naming the file, and where it applies
the line and column:

* the file cannot be read, or holds no header / no data rows;
* a requested column is missing (the message lists the columns found);
* a line the ``csv`` module refuses (a cell of more than 131072 characters), or
  one whose quote opens a cell that does not end on it (each row is one line);
* a row has another number of cells than the header (unless ``ragged=True``):
  a stray cell is more likely a shifted row or an unquoted decimal comma
  (``1,5`` in a comma file) than a note to ignore, so every command refuses it
  (``path:line: expected 2 cells like the header (a, b), got 3``);
* a cell is empty, not a number, or not finite (``path:line: column 'x' ...``);
  with ``missing=`` the listed tokens (e.g. :data:`MISSING_CELLS`) read as NaN.
  A listed ``nan`` stands for every spelling of a NaN that numeric code writes
  (:func:`is_nan_cell`: ``NaN``, ``-nan`` of C's printf, ``-nan(ind)`` of
  MSVC's, ``1.#QNAN`` and ``-1.#IND`` of its older runtime, ``1.#QNAN0`` and
  ``-1.#IND00`` as its ``%f`` writes them); where ``nan`` is not listed, each
  of them is refused as not finite, as are ``inf`` and the older MSVC
  runtime's ``1.#INF`` and ``-1.#INF`` (``1.#INF00``, ``-1.#INF00`` with ``%f``).
"""

from __future__ import annotations

import csv
import re
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from camrange.errors import CamrangeError
from camrange.textfiles import NotTextError, decode_text, os_reason, shown_cell, underflows

__all__ = ["MISSING_CELLS", "Columns", "is_nan_cell", "read_columns", "read_number"]

#: Cells that mean "no value" in a results table (compared stripped and lower-case);
#: the nfd paper's tables write "N" for an object the detector missed, and spreadsheets
#: (Excel, LibreOffice, Google Sheets) "#N/A" for a value not available (``NA()``, a lookup
#: that found nothing).
MISSING_CELLS: frozenset[str] = frozenset({"", "nan", "na", "n/a", "#n/a", "n", "none", "null", "-"})

# A spreadsheet's error value as a line's first cell ("#N/A,3.2"): data, not a "#" comment
_SPREADSHEET_ERROR = re.compile(
    r"\s*#(?:n/a|div/0!|value!|ref!|name\?|num!|null!|spill!|calc!)\s*(?:[,;\t]|$)", re.IGNORECASE
)

# The older MSVC runtime (before 2015) wrote a NaN "1.#QNAN", "1.#SNAN" or "-1.#IND" and an
# infinity "1.#INF", "-1.#INF" with printf's %g, and padded each with zeros to %f's six
# decimals: "1.#QNAN0", "-1.#IND00", "1.#INF00". No Python float reads them.
_MSVC_NAN = r"1\.#(?:qnan|snan|ind)0*"
_MSVC_INF = r"1\.#inf0*"
# nan with a sign (glibc's printf writes "-nan") and C99's payload ("nan(ind)", MSVC's
# "-nan(ind)"), or the older MSVC runtime's NaN
_NAN_SPELLING = re.compile(rf"[+-]?(?:nan(?:\([0-9a-z_]*\))?|{_MSVC_NAN})")
# the older MSVC runtime's infinities: refused as not finite, like "inf"
_MSVC_INF_SPELLING = re.compile(rf"[+-]?{_MSVC_INF}")
#: A number as a CSV or label file writes one: ASCII digits, a point, an exponent, or an infinity
#: or NaN (refused later as not finite). Python's float() also takes "1_0" (10) and other scripts'
#: digits ("١٢", 12), which no table writer means as numbers.
_PLAIN_NUMBER = re.compile(
    r"[+-]?(?:(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|inf|infinity|nan)",
    re.ASCII | re.IGNORECASE,
)


def is_plain_number(text: str) -> bool:
    """Whether *text* (stripped) is a number in ASCII, as tables and label files write them (``inf`` too).

    Examples
    --------
    >>> [is_plain_number(t) for t in ("1.5", "-2e-3", ".5", "inf", "1_0", "١٢", "0x10", "")]
    [True, True, True, True, False, False, False, False]
    """
    return _PLAIN_NUMBER.fullmatch(text.strip()) is not None


def read_number(text: str) -> float | None:
    """The number *text* (stripped) writes, as tables and label files write them; None if it is none.

    A plain number (:func:`is_plain_number`) is read as Python reads it; a NaN
    in any spelling of numeric code (:func:`is_nan_cell`) is NaN, and the older
    MSVC runtime's infinities (``1.#INF``, ``-1.#INF00``) are +-inf: the one
    reading of a cell's text for the tables and the label files, which refuse
    a NaN or an infinity as not finite, whichever program wrote it.

    Examples
    --------
    >>> [read_number(t) for t in ("1.5", " -2e-3 ", "inf", "-1.#INF00", "1.#INF", "1_0", "")]
    [1.5, -0.002, inf, -inf, inf, None, None]
    >>> [str(read_number(t)) for t in ("-nan", "-nan(ind)", "1.#QNAN", "1.#QNAN0", "-1.#IND00")]
    ['nan', 'nan', 'nan', 'nan', 'nan']
    """
    cell = text.strip()
    if is_plain_number(cell):
        return float(cell)
    if is_nan_cell(cell):
        return float("nan")
    if _MSVC_INF_SPELLING.fullmatch(cell.lower()):
        return float("-inf") if cell.startswith("-") else float("inf")
    return None


def is_nan_cell(cell: str) -> bool:
    """Whether *cell* (stripped, any case) is a NaN as numeric code writes it.

    ``nan`` in any case and with a sign (numpy and Python write ``nan``, R and
    Java ``NaN``, glibc's printf ``-nan``), with a C99 payload (MSVC's
    ``-nan(ind)``), or the older MSVC runtime's ``1.#QNAN`` and ``-1.#IND``
    (``1.#QNAN0`` and ``-1.#IND00`` as its printf's ``%f`` writes them).

    Examples
    --------
    >>> [is_nan_cell(c) for c in ("nan", " -NaN ", "+nan", "-nan(ind)", "1.#QNAN", "na", "nano", "inf")]
    [True, True, True, True, True, False, False, False]
    >>> [is_nan_cell(c) for c in ("1.#QNAN0", "-1.#IND00", "1.#INF00", "1.#QNAN5")]
    [True, True, False, False]
    """
    return _NAN_SPELLING.fullmatch(cell.strip().lower()) is not None


@dataclass(frozen=True, eq=False)
class Columns:
    """Numeric columns read from a CSV file, indexable by column name.

    Parameters
    ----------
    path : Path
        The file they came from (for messages).
    columns : mapping of str to numpy.ndarray
        Each requested column, shape ``(N,)``, float64, finite (NaN only for the
        cells read as missing).
    lines : numpy.ndarray, shape (N,)
        The file line (1-based, the header is line 1) of each row.
    """

    path: Path
    columns: Mapping[str, np.ndarray]
    lines: np.ndarray

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    @property
    def rows(self) -> int:
        """Number of data rows ``N``."""
        return int(self.lines.size)

    def where(self, row: int) -> str:
        """``"path:line"`` of data row *row* (0-based), for messages."""
        return f"{self.path}:{int(self.lines[row])}"


def _parse(
    text: str | None, where: str, column: str, missing: Collection[str], decimal_comma: bool = False
) -> float:
    cell = (text or "").strip()
    if cell.lower() in missing or ("nan" in missing and is_nan_cell(cell)):
        return float("nan")
    if not cell:
        raise CamrangeError(f"{where}: column {column!r} is empty")
    if decimal_comma and cell.count(",") == 1 and "." not in cell:
        cell = cell.replace(",", ".")  # "1,5" in a semicolon file: European spreadsheets
    value = read_number(cell)  # float() would read "1_0" as 10, and no "1.#INF"
    if value is None:
        raise CamrangeError(f"{where}: column {column!r}: {shown_cell(cell)} is not a number")
    if not np.isfinite(value):
        raise CamrangeError(f"{where}: column {column!r}: {shown_cell(cell)} is not a finite number")
    if value == 0 and underflows(cell):  # 1e-400 was 0.0 in silence (a 0 read_number gave is plain)
        raise CamrangeError(f"{where}: column {column!r}: {shown_cell(cell)} is too small to be told from 0")
    return value


def _rows(path: Path, numbered: Sequence[tuple[int, str]], delimiter: str) -> list[list[str]]:
    """The cells of each numbered line: one row per line, a ``csv`` module error named ``path:line``.

    A quote opened and not closed on its line would take the next lines into
    its cell (the ``csv`` module's quoted line breaks): refused here, as the
    rows are read one per line.
    """
    reader = csv.reader((line for _, line in numbered), delimiter=delimiter)
    rows: list[list[str]] = []
    try:
        for row in reader:
            if reader.line_num != len(rows) + 1:  # the row took more than one line
                raise CamrangeError(
                    f'{path}:{numbered[len(rows)][0]}: a quote (") opens a cell that does not end on its line'
                )
            rows.append(row)
    except csv.Error as exc:  # a cell over csv.field_size_limit(): 131072 characters
        raise CamrangeError(
            f"{path}:{numbered[reader.line_num - 1][0]}: not a valid CSV line ({exc})"
        ) from None
    return rows


def read_columns(
    path: str | Path,
    names: Sequence[str],
    *,
    missing: Collection[str] | Mapping[str, Collection[str]] = (),
    ragged: bool = False,
) -> Columns:
    r"""Read the numeric columns *names* of a CSV file with a header row.

    Parameters
    ----------
    path : str or Path
        A comma-, semicolon- or tab-separated file whose first non-blank,
        non-comment line is the header. Header names are compared after
        stripping spaces; a UTF-8 byte-order mark is accepted. In a
        semicolon-separated file a decimal comma (``1,5``, as European
        spreadsheets export) reads as a decimal point.
    names : sequence of str
        Columns to read; others are ignored.
    missing : collection of str, or mapping of str to collection of str
        Cell texts (lower-case) that read as NaN instead of an error, e.g.
        :data:`MISSING_CELLS`; a mapping gives each column its own (a column
        it leaves out has none). A listed ``nan`` takes every spelling of a
        NaN (:func:`is_nan_cell`: ``-nan``, ``NaN``, ``nan(ind)``). With *ragged*, a cell beyond the end of a
        short row counts as ``""``. None by default: every requested cell must
        hold a number.
    ragged : bool
        Accept rows with more or fewer cells than the header; by default
        (False) such a row is an error naming ``file:line``.

    Returns
    -------
    Columns
        ``columns[name]`` is a float64 array of shape ``(N,)``, ``N >= 1``.

    Raises
    ------
    CamrangeError
        Unreadable or empty file, a missing column (named, with the columns
        found), a line the ``csv`` module refuses (a cell over its 131072
        characters) or whose quote runs past its end, a row of the wrong
        length (unless *ragged*), or a cell that is empty, non-numeric or not
        finite (named by ``file:line`` and column).

    Examples
    --------
    >>> import tempfile, os
    >>> with tempfile.NamedTemporaryFile("w", suffix=".csv", delete=False) as f:
    ...     _ = f.write("reading,camera_height_m,blind_area_m\na,0.794,1.56\nb,0.959,1.88\n")
    >>> table = read_columns(f.name, ["camera_height_m", "blind_area_m"])
    >>> table["blind_area_m"].tolist(), table.lines.tolist()
    ([1.56, 1.88], [2, 3])
    >>> os.unlink(f.name)
    """
    path = Path(path)
    try:
        text = decode_text(path.read_bytes())  # UTF-8, or UTF-16 after its byte-order mark
    except OSError as exc:  # in the words of camrange.textfiles.read_text (no such file, a folder)
        raise CamrangeError(f"cannot read {path}: {os_reason(exc)}") from exc
    except UnicodeDecodeError as exc:  # NotTextError: UTF-16 without its mark, or a NUL, said as such
        hint = exc.reason if isinstance(exc, NotTextError) else "if text, save it as UTF-8"
        raise CamrangeError(f"{path}: not a text (UTF-8) CSV file ({hint})") from None
    numbered = [
        (i, line)
        for i, line in enumerate(text.splitlines(), start=1)
        if line.strip() and (not line.lstrip().startswith("#") or _SPREADSHEET_ERROR.match(line))
    ]
    wanted = ", ".join(names)
    if not numbered:
        raise CamrangeError(f"{path}: empty file (expected a header with columns {wanted})")
    delimiter = max(",;\t", key=numbered[0][1].count)
    rows = _rows(path, numbered, delimiter)
    header = [h.strip() for h in rows[0]]
    for name in names:
        if name not in header:
            found = ", ".join(h for h in header if h) or "none"
            raise CamrangeError(f"{path}: missing column {name!r} (columns found: {found})")
    if len(rows) < 2:
        raise CamrangeError(f"{path}: no data rows below the header (expected columns {wanted})")
    index = {name: header.index(name) for name in names}
    values: dict[str, list[float]] = {name: [] for name in names}
    per_column = missing if isinstance(missing, Mapping) else dict.fromkeys(names, missing)
    tokens = {name: frozenset(m.strip().lower() for m in per_column.get(name, ())) for name in names}
    for (lineno, _), row in zip(numbered[1:], rows[1:], strict=True):
        where = f"{path}:{lineno}"
        if not ragged and len(row) != len(header):
            raise CamrangeError(
                f"{where}: expected {len(header)} cells like the header ({', '.join(header)}), got {len(row)}"
            )
        for name, col in index.items():
            cell = row[col] if col < len(row) else None
            values[name].append(_parse(cell, where, name, tokens[name], decimal_comma=delimiter == ";"))
    return Columns(
        path=path,
        columns={name: np.asarray(v, dtype=np.float64) for name, v in values.items()},
        lines=np.asarray([n for n, _ in numbered[1:]], dtype=np.int64),
    )
