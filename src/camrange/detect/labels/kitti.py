"""KITTI object ``label_2`` files, with the 3D fields the evaluation needs.

Each line (KITTI object devkit, ``readme.txt``)::

    type truncated occluded alpha x1 y1 x2 y2 h w l x y z rotation_y [score]

``truncated`` is a float in [0, 1], ``occluded`` an integer state (0 fully
visible, 1 partly, 2 largely occluded, 3 unknown), ``alpha`` and
``rotation_y`` are radians, the 2D box is in pixels, the dimensions ``h w l``
and the location ``x y z`` (bottom centre of the 3D box, rectified camera 0
frame: x right, y down, z forward) are metres. ``DontCare`` regions are
skipped unless asked for.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from camrange.detect.detections import Detections
from camrange.detect.labels._fields import parse_fields
from camrange.errors import CamrangeError
from camrange.textfiles import MAX_WHOLE, read_text, shown_cell, written_number

__all__ = [
    "KITTI_CLASSES",
    "KITTI_FIELDS",
    "KITTI_TO_COCO",
    "KittiLabels",
    "read_kitti_label",
    "read_kitti_tracking_label",
]

#: The fields of a KITTI label line (devkit names), as the error messages name them.
KITTI_FIELDS: tuple[str, ...] = (
    "type",
    "truncated",
    "occluded",
    "alpha",
    "x1",
    "y1",
    "x2",
    "y2",
    "h",
    "w",
    "l",
    "x",
    "y",
    "z",
    "rotation_y",
    "score",
)

#: The KITTI object classes; the index is the class id of the Detections.
KITTI_CLASSES: tuple[str, ...] = (
    "Car",
    "Van",
    "Truck",
    "Pedestrian",
    "Person_sitting",
    "Cyclist",
    "Tram",
    "Misc",
    "DontCare",
)

#: The nearest COCO class of each KITTI class (for comparing with a COCO detector).
KITTI_TO_COCO: dict[str, str] = {
    "Car": "car",
    "Van": "car",
    "Truck": "truck",
    "Pedestrian": "person",
    "Person_sitting": "person",
    "Cyclist": "person",
    "Tram": "train",
}


@dataclass(frozen=True, eq=False)
class KittiLabels:
    """The objects of one KITTI label file, as arrays parallel to :attr:`detections`.

    Parameters
    ----------
    detections : Detections
        2D boxes in pixels, class names :data:`KITTI_CLASSES`, confidence 1
        (or the 16th column of a results file).
    truncation : numpy.ndarray, shape (N,), float64
        Fraction of the object outside the image, 0 to 1.
    occlusion : numpy.ndarray, shape (N,), int64
        0 visible, 1 partly occluded, 2 largely occluded, 3 unknown (-1 for DontCare).
    alpha_rad : numpy.ndarray, shape (N,), float64
        Observation angle, radians.
    dimensions_hwl_m : numpy.ndarray, shape (N, 3), float64
        3D box height, width, length, metres.
    location_xyz_m : numpy.ndarray, shape (N, 3), float64
        Bottom centre of the 3D box in camera coordinates (x right, y down, z forward), metres.
    rotation_y_rad : numpy.ndarray, shape (N,), float64
        Yaw about the camera's y axis, radians.
    """

    detections: Detections
    truncation: np.ndarray
    occlusion: np.ndarray
    alpha_rad: np.ndarray
    dimensions_hwl_m: np.ndarray
    location_xyz_m: np.ndarray
    rotation_y_rad: np.ndarray

    def __len__(self) -> int:
        return len(self.detections)

    def __getitem__(self, index: np.ndarray | slice) -> KittiLabels:
        """Select objects by boolean mask or index array, keeping the arrays parallel."""
        return KittiLabels(
            self.detections[index],
            self.truncation[index],
            self.occlusion[index],
            self.alpha_rad[index],
            self.dimensions_hwl_m[index],
            self.location_xyz_m[index],
            self.rotation_y_rad[index],
        )

    @property
    def distance_m(self) -> np.ndarray:
        """Forward distance ``z`` of each object's bottom centre, metres, shape ``(N,)``."""
        return self.location_xyz_m[:, 2]


def read_kitti_label(path: str | Path, include_dontcare: bool = False) -> KittiLabels:
    r"""Read a KITTI ``label_2`` file.

    Parameters
    ----------
    path : str or Path
        The label file (15 fields a line, 16 with a score).
    include_dontcare : bool
        Keep ``DontCare`` regions (skipped by default).

    Returns
    -------
    KittiLabels
        The objects in file order.

    Raises
    ------
    CamrangeError
        Naming the file and line of a malformed row or an unknown class.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "000000.txt"
    >>> _ = p.write_text("Car 0.00 0 1.85 387.63 181.54 423.81 203.12 "
    ...                  "1.67 1.87 3.69 -16.53 2.39 58.49 1.57\n")
    >>> labels = read_kitti_label(p)
    >>> labels.detections.class_name, float(labels.distance_m[0])
    (('Car',), 58.49)
    """
    path = Path(path)
    ids: list[int] = []
    rows: list[list[float]] = []
    for number, fields in _lines(path, "KITTI label file"):
        if len(fields) not in (15, 16):
            raise CamrangeError(
                f"{path}:{number}: expected 15 fields (16 with a score) in a KITTI label, got {len(fields)}"
            )
        parsed = _object_row(path, number, fields, include_dontcare)
        if parsed is not None:
            ids.append(parsed[0])
            rows.append(parsed[1])
    return _labels(ids, rows)


def read_kitti_tracking_label(path: str | Path, include_dontcare: bool = False) -> dict[int, KittiLabels]:
    """Read a KITTI tracking label file (``frame track_id type truncated ...``).

    Parameters
    ----------
    path : str or Path
        ``label_2/SSSS.txt``: 17 fields a line (18 with a score).
    include_dontcare : bool
        Keep ``DontCare`` regions.

    Returns
    -------
    dict of int to KittiLabels
        Objects per frame number, in file order; frames with no object are absent.

    Raises
    ------
    CamrangeError
        Naming the file and line of a malformed row or an unknown class, or
        of a frame that is no frame number: not in ASCII digits alone (``1e3``,
        ``0x10``, a sign: ``+1``, ``-0``), negative (``frame must be 0 or more, got -1``), or beyond
        a 64-bit integer (``frame must be at most 9223372036854775807, got
        ...``, :data:`~camrange.textfiles.MAX_WHOLE`, as the whole-number
        flags; said as :func:`~camrange.textfiles.written_number` says a number).
    """
    path = Path(path)
    frames: dict[int, tuple[list[int], list[list[float]]]] = {}
    for number, fields in _lines(path, "KITTI tracking label file"):
        if len(fields) not in (17, 18):
            raise CamrangeError(
                f"{path}:{number}: expected 17 fields (18 with a score) in a KITTI tracking label, "
                f"got {len(fields)}"
            )
        frame = _frame(path, number, fields[0])
        parsed = _object_row(path, number, fields[2:], include_dontcare)
        if parsed is not None:
            ids, rows = frames.setdefault(frame, ([], []))
            ids.append(parsed[0])
            rows.append(parsed[1])
    return {frame: _labels(ids, rows) for frame, (ids, rows) in frames.items()}


def _frame(path: Path, number: int, text: str) -> int:
    """The frame number *text* of line *number*: ASCII digits alone, from 0 to :data:`MAX_WHOLE`.

    A sign is no part of a frame number (KITTI's files write them with
    ``%d``): ``+1`` and ``-0`` are refused alike, as not in digits; ``-1``
    as negative, which it is.
    """
    digits = text.removeprefix("-")
    negative = digits != text and digits.isascii() and digits.isdigit() and digits.strip("0") != ""
    if negative:  # -1, not "not a whole number in digits": it is one, below 0
        raise CamrangeError(f"{path}:{number}: frame must be 0 or more, got {written_number(text)}")
    if not (text.isascii() and text.isdigit()):  # int() takes '1_0', '+1' and '١'
        # not "'1e3' is not a whole number": it is one, not written in digits (as the flags say)
        raise CamrangeError(
            f"{path}:{number}: frame must be a whole number in digits, got {shown_cell(text)}"
        )
    digits = text.lstrip("0")
    if len(digits) > len(str(MAX_WHOLE)) or int(digits or "0") > MAX_WHOLE:  # never int() of 4000 digits
        raise CamrangeError(f"{path}:{number}: frame must be at most {MAX_WHOLE}, got {written_number(text)}")
    return int(digits or "0")


def _lines(path: Path, what: str) -> list[tuple[int, list[str]]]:
    """The non-empty lines of *path* (UTF-8, a byte-order mark dropped), split, with their 1-based numbers."""
    lines = read_text(path, what).splitlines()
    return [(n, line.split()) for n, line in enumerate(lines, start=1) if line.split()]


_CLASS_INDEX = {name: i for i, name in enumerate(KITTI_CLASSES)}


def _object_row(
    path: Path, number: int, fields: list[str], include_dontcare: bool
) -> tuple[int, list[float]] | None:
    """Class id and the 15 numbers of one object (``type truncated ... [score]``); None to skip."""
    name = fields[0]
    if name not in _CLASS_INDEX:
        raise CamrangeError(
            f"{path}:{number}: unknown KITTI class {name!r} (expected one of {', '.join(KITTI_CLASSES)})"
        )
    values = parse_fields(path, number, fields[1:], KITTI_FIELDS[1:])
    if name == "DontCare" and not include_dontcare:
        return None
    if len(values) == 14:
        values.append(1.0)
    return _CLASS_INDEX[name], values


def _labels(ids: list[int], rows: list[list[float]]) -> KittiLabels:
    table = np.array(rows, dtype=np.float64).reshape(-1, 15)
    return KittiLabels(
        detections=Detections(table[:, 3:7], table[:, 14], np.array(ids, np.int64), KITTI_CLASSES),
        truncation=table[:, 0].copy(),
        occlusion=table[:, 1].astype(np.int64),
        alpha_rad=table[:, 2].copy(),
        dimensions_hwl_m=table[:, 7:10].copy(),
        location_xyz_m=table[:, 10:13].copy(),
        rotation_y_rad=table[:, 13].copy(),
    )
