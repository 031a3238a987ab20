"""Numbers of one label line, each named by its field, for the readers' one-line errors."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

from camrange.errors import CamrangeError
from camrange.tables import read_number, shown_cell
from camrange.textfiles import underflows

__all__ = ["parse_fields"]


def parse_fields(path: Path, number: int, fields: Sequence[str], names: Sequence[str]) -> list[float]:
    """The fields of line *number* of *path* as finite floats.

    Parameters
    ----------
    path : Path
        The label file (for messages).
    number : int
        The 1-based line number (for messages).
    fields : sequence of str
        The line's fields, as many as *names* or fewer.
    names : sequence of str
        The name of each field, in order (``class``, ``cx``, ...).

    Returns
    -------
    list of float

    Raises
    ------
    CamrangeError
        ``path:line: cx 'abc' is not a number`` (or ``... is not a finite number``).

    Examples
    --------
    >>> parse_fields(Path("a.txt"), 3, ["0", "0.5"], ["class", "cx"])
    [0.0, 0.5]
    >>> parse_fields(Path("a.txt"), 3, ["0", "abc"], ["class", "cx"])
    Traceback (most recent call last):
    ...
    camrange.errors.CamrangeError: a.txt:3: cx 'abc' is not a number
    """
    values = []
    for text, name in zip(fields, names, strict=False):
        value = read_number(text)  # float() would read "1_0" as 10, "١٢" as 12, and no "1.#INF"
        if value is None:
            raise CamrangeError(f"{path}:{number}: {name} {shown_cell(text)} is not a number")
        if not math.isfinite(value):
            raise CamrangeError(f"{path}:{number}: {name} {shown_cell(text)} is not a finite number")
        if value == 0 and underflows(text):  # 1e-400 was 0.0 in silence
            raise CamrangeError(f"{path}:{number}: {name} {shown_cell(text)} is too small to be told from 0")
        values.append(value)
    return values
