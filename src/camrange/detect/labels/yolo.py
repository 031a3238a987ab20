"""YOLO txt labels: one ``class_id cx cy w h [confidence]`` line per object.

Coordinates are normalised by the image width and height (Ultralytics/Darknet
convention), so the reader needs the image size. A sixth column, when present,
is the confidence (the format of ``yolo predict --save-txt --save-conf``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from camrange.detect.detections import Detections, _class_names
from camrange.detect.labels._fields import parse_fields
from camrange.errors import CamrangeError, is_real_number
from camrange.textfiles import read_text

__all__ = ["YOLO_FIELDS", "read_class_names", "read_yolo_txt"]

#: The fields of a YOLO txt line, as the error messages name them.
YOLO_FIELDS = ("class", "cx", "cy", "w", "h", "confidence")


def read_class_names(path: str | Path) -> tuple[str, ...]:
    """Read a ``.names`` / ``classes.txt`` file: one class name per line, blank lines skipped.

    A UTF-8 byte-order mark (Windows editors write one) is dropped.

    Raises
    ------
    CamrangeError
        If the file cannot be read or is not UTF-8 text, or names a class twice
        (``classes.txt:2: 'car' is given twice (lines 1 and 2)``: its boxes would be
        read under one id only).
    """
    text = read_text(Path(path), "class names file")
    names: dict[str, int] = {}
    for number, line in enumerate(text.splitlines(), 1):
        name = line.strip()
        if not name:
            continue
        if name in names:
            first = names[name]
            raise CamrangeError(f"{path}:{number}: {name!r} is given twice (lines {first} and {number})")
        names[name] = number
    return tuple(names)


def read_yolo_txt(
    path: str | Path,
    image_size_wh: tuple[int, int],
    class_names: Sequence[str] | None = None,
) -> Detections:
    r"""Read a YOLO txt label file as pixel boxes.

    Parameters
    ----------
    path : str or Path
        The label file (UTF-8, a byte-order mark accepted). A missing file is an
        error; an empty file is zero boxes.
    image_size_wh : (int, int)
        Image width and height in pixels (positive, finite), to undo the normalisation.
    class_names : sequence of str, optional
        Names of the class ids; by default ``"0", "1", ...`` up to the largest id.
        Not a single str.

    Returns
    -------
    Detections
        ``xyxy`` in pixels; ``confidence`` from the sixth column or 1.

    Raises
    ------
    CamrangeError
        Naming the file and line of a malformed row (and the field: ``cx
        'abc' is not a number``), a negative width or height, a confidence
        outside ``[0, 1]`` (the column is a probability), or a class id
        outside *class_names*.
    ValueError
        If *image_size_wh* is not two positive finite numbers.
    TypeError
        If *class_names* is a single str.

    Examples
    --------
    A box centred in a 200x100 image, half as wide and high as the image:

    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "a.txt"
    >>> _ = p.write_text("0 0.5 0.5 0.5 0.5\n")
    >>> read_yolo_txt(p, (200, 100)).xyxy.tolist()
    [[50.0, 25.0, 150.0, 75.0]]
    """
    path = Path(path)
    width, height = _image_size(image_size_wh)
    names_given = None if class_names is None else _class_names(class_names)
    lines = read_text(path, "YOLO label file").splitlines()
    rows: list[list[float]] = []
    for number, line in enumerate(lines, start=1):
        fields = line.split()
        if not fields:
            continue
        if len(fields) not in (5, 6):
            raise CamrangeError(
                f"{path}:{number}: expected 'class cx cy w h [confidence]', got {len(fields)} fields"
            )
        values = parse_fields(path, number, fields, YOLO_FIELDS)
        if not values[0].is_integer() or values[0] < 0:
            raise CamrangeError(f"{path}:{number}: class id must be an integer >= 0, got {fields[0]}")
        if values[3] < 0 or values[4] < 0:
            raise CamrangeError(f"{path}:{number}: w and h must be >= 0, got {fields[3]} {fields[4]}")
        if len(values) == 5:
            values.append(1.0)
        elif not 0.0 <= values[5] <= 1.0:
            raise CamrangeError(f"{path}:{number}: confidence must be in [0, 1], got {fields[5]}")
        rows.append(values)
    table = np.array(rows, dtype=np.float64).reshape(-1, 6)
    class_id = table[:, 0].astype(np.int64)
    if names_given is None:
        names = tuple(str(i) for i in range(int(class_id.max()) + 1 if len(class_id) else 0))
    else:
        names = names_given
        bad = np.flatnonzero(class_id >= len(names))
        if bad.size:
            raise CamrangeError(
                f"{path}:{_line_of(lines, int(bad[0]))}: class id {class_id[bad[0]]} "
                f"outside the {len(names)} class names"
            )
    centre = table[:, 1:3] * (width, height)
    half = table[:, 3:5] * (width, height) / 2.0
    xyxy = np.concatenate([centre - half, centre + half], axis=1)
    return Detections(xyxy, table[:, 5], class_id, names)


def _image_size(image_size_wh: object) -> tuple[float, float]:
    """``(width, height)`` of *image_size_wh*, two positive finite numbers, else ValueError."""
    values = tuple(image_size_wh) if isinstance(image_size_wh, Iterable) else ()
    if len(values) != 2:
        raise ValueError(f"image_size_wh: expected (width, height), got {image_size_wh!r}")
    sizes = []
    for value in values:
        if not is_real_number(value) or not 0 < float(value) < math.inf:
            raise ValueError(f"image_size_wh: expected two positive numbers, got {image_size_wh!r}")
        sizes.append(float(value))
    return sizes[0], sizes[1]


def _line_of(lines: list[str], row: int) -> int:
    """Line number (1-based) of the *row*-th non-blank line."""
    seen = -1
    for number, line in enumerate(lines, start=1):
        if line.split():
            seen += 1
            if seen == row:
                return number
    return len(lines)
