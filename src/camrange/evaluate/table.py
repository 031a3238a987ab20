"""Reading a results table: one row per object, a true and an estimated distance.

A comma-, semicolon- or tab-separated file with a header row, read by
:func:`camrange.tables.read_columns`. A cell of :data:`~camrange.tables.MISSING_CELLS`
(empty, ``nan``, ``na``, ``n/a``, ``n``, ``none``, ``null``, ``-``; the nfd paper
writes "N") is a missing value: a missing estimate is a missed object, a
missing truth an estimate with no object (a false positive).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from camrange.errors import CamrangeError
from camrange.tables import MISSING_CELLS, read_columns

__all__ = ["MISSING_CELLS", "read_distance_columns"]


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
        One value per data row, NaN for a missing cell.

    Raises
    ------
    CamrangeError
        The file cannot be read, has no header or no data row, lacks a column
        (the message lists the columns it has), has a row of another length
        than the header, or a cell is not a positive number; the message names
        the file and line.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "r.csv"
    >>> _ = p.write_text("gt,est\n4.53,4.50\n10.05,\n")
    >>> read_distance_columns(p, "gt", "est")[1].tolist()
    [4.5, nan]
    """
    names = list(dict.fromkeys((truth, estimate)))
    table = read_columns(path, names, missing=MISSING_CELLS, ragged=False)
    for name in names:
        values = table[name]
        bad = np.flatnonzero(~(values > 0) & ~np.isnan(values))
        if bad.size:
            raise CamrangeError(
                f"{table.where(int(bad[0]))}: column {name!r}: a distance must be a positive "
                f"number of metres, got {values[bad[0]]:g}"
            )
    return table[truth], table[estimate]
