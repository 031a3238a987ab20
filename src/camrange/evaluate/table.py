"""Reading a results table: one row per object, a true and an estimated distance.

A comma-, semicolon- or tab-separated file with a header row, read by
:func:`camrange.tables.read_columns`. A cell of :data:`~camrange.tables.MISSING_CELLS`
(empty, ``nan``, ``na``, ``n/a``, ``#n/a``, ``n``, ``none``, ``null``, ``-``; the nfd
paper writes "N", spreadsheets ``#N/A``; any case, spaces around ignored) is a
missing value: a missing estimate is a missed object, a missing truth an
estimate with no object (a false positive). ``nan`` there is every spelling of a NaN
(:func:`camrange.tables.is_nan_cell`): numpy's ``nan``, R's ``NaN`` (R writes a
missing value ``NA``), C's ``-nan``, MSVC's ``-nan(ind)``. In the truth column
a NaN is refused in each spelling, as ``inf``, ``0`` and ``-4.5`` are: it is
the text numeric code writes for a truth that failed to compute, and read as
missing it turned an object into a false positive without a word. A row with
no object is marked there with an empty cell (or ``na``, ``-``, ...).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from camrange.errors import CamrangeError
from camrange.tables import MISSING_CELLS, read_columns

__all__ = ["MISSING_CELLS", "TRUTH_MISSING_CELLS", "read_distance_columns"]

#: The cells that mark a row without a true distance (an estimate with no object):
#: :data:`~camrange.tables.MISSING_CELLS` but ``nan`` (in any spelling), a number that is not a distance.
TRUTH_MISSING_CELLS: frozenset[str] = MISSING_CELLS - {"nan"}


def read_distance_columns(path: str | Path, truth: str, estimate: str) -> tuple[np.ndarray, np.ndarray]:
    r"""Read the true and estimated distance columns of a results table.

    Parameters
    ----------
    path : str or Path
        CSV (``,``), semicolon- or tab-separated file with a header row.
    truth, estimate : str
        Header names of the true and the estimated distance (metres).

    Returns
    -------
    truth_m, estimate_m : numpy.ndarray, shape (N,), float64, metres
        One value per data row, NaN for a missing cell (of
        :data:`MISSING_CELLS` for an estimate, :data:`TRUTH_MISSING_CELLS`
        for the truth: a NaN there, ``nan``, ``-nan`` or ``NaN``, is refused).

    Raises
    ------
    CamrangeError
        The file cannot be read, has no header or no data row, lacks a column
        (the message lists the columns it has), has a row of another length
        than the header, or a cell is not a positive number (a truth of
        ``nan`` included); the message names the file, line and column.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "r.csv"
    >>> _ = p.write_text("gt,est\n4.53,4.50\n10.05,\n")
    >>> read_distance_columns(p, "gt", "est")[1].tolist()
    [4.5, nan]
    >>> _ = p.write_text("gt,est\n4.53,4.50\nnan,5.2\n")
    >>> read_distance_columns(p, "gt", "est")
    Traceback (most recent call last):
    ...
    camrange.errors.CamrangeError: ...r.csv:3: column 'gt': 'nan' is not a finite number
    """
    names = list(dict.fromkeys((truth, estimate)))
    missing = {estimate: MISSING_CELLS, truth: TRUTH_MISSING_CELLS}  # one column for both: the truth's
    table = read_columns(path, names, missing=missing, ragged=False)
    for name in names:
        values = table[name]
        bad = np.flatnonzero(~(values > 0) & ~np.isnan(values))
        if bad.size:
            raise CamrangeError(
                f"{table.where(int(bad[0]))}: column {name!r}: a distance must be a positive "
                f"number of metres, got {values[bad[0]]:g}"
            )
    return table[truth], table[estimate]
