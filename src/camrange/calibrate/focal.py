"""Focal length from photos of an object of known height: eq. 13 of the navigation-aid paper.

shared/papers/nfd-monocular-distance.txt, section 4.1, Tables 4-5: an object
of real height ``H`` (m) photographed at known distances ``D`` (m) appears
``h`` pixels tall; per photo ``f = h * D / H`` (eq. 13, pixels; the paper's
"Pixel/m" unit is pixels), and the calibration is the mean over the photos
(424.52 px for the two fences, ``H = 0.86`` m). It is the focal length the
size-based distance ``D = f * H / h`` (eq. 11) needs, and equals a pinhole
``fy`` when the object is upright and near the image centre.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from camrange.camera.base import Camera
from camrange.camera.pinhole import Pinhole
from camrange.camera.pose import Pose
from camrange.errors import CamrangeError, parallel_arrays
from camrange.tables import read_columns

__all__ = ["FOCAL_COLUMNS", "FocalCalibration", "calibrate_focal", "focal_calibration", "focal_length_px"]

#: CSV columns of the focal-length readings (Tables 4-5).
FOCAL_COLUMNS = ("distance_m", "object_height_px")


def focal_length_px(
    object_height_px: np.ndarray | float, distance_m: np.ndarray | float, object_height_m: float
) -> np.ndarray:
    """Focal length (px) from an object's image height at a known distance, eq. 13.

    Parameters
    ----------
    object_height_px : array_like, shape (...)
        Height of the object in the image (px), > 0.
    distance_m : array_like, shape (...)
        Distance from the camera to the object (m), > 0.
    object_height_m : float
        Real height of the object (m), > 0.

    Returns
    -------
    numpy.ndarray, shape (...)
        ``object_height_px * distance_m / object_height_m``.

    Raises
    ------
    ValueError
        A non-positive or non-finite input, naming it (and the index), or a
        focal length too large for a float.

    Examples
    --------
    Table 4, reading (a): a 0.86 m fence 120 px tall at 3.0 m (418.60 px):

    >>> round(float(focal_length_px(120, 3.0, 0.86)), 2)
    418.6
    """
    h_px = np.asarray(object_height_px, dtype=np.float64)
    d = np.asarray(distance_m, dtype=np.float64)
    if not np.isfinite(object_height_m) or object_height_m <= 0:
        raise ValueError(f"object_height_m must be a positive height in metres, got {object_height_m}")
    for name, value in (("object_height_px", h_px), ("distance_m", d)):
        bad = ~np.isfinite(value) | (value <= 0)
        if np.any(bad):
            i = int(np.flatnonzero(bad)[0])
            raise ValueError(f"{name} must be positive and finite, got {value.flat[i]} at index {i}")
    focal = h_px * d / object_height_m
    if not np.isfinite(focal).all():
        i = int(np.flatnonzero(~np.isfinite(focal))[0])
        raise ValueError(
            f"the focal length overflows (object_height_m {object_height_m:g} is too small) at index {i}"
        )
    return focal


@dataclass(frozen=True, eq=False)
class FocalCalibration:
    """Focal length per photo and their mean.

    Parameters
    ----------
    distance_m, object_height_px : numpy.ndarray, shape (N,)
        The readings.
    object_height_m : float
        Real height of the object (m).
    readings_focal_length_px : numpy.ndarray, shape (N,)
        Eq. 13 per reading (px).
    lines : numpy.ndarray or None
        CSV line of each reading, when read from a file.
    """

    distance_m: np.ndarray
    object_height_px: np.ndarray
    object_height_m: float
    readings_focal_length_px: np.ndarray
    lines: np.ndarray | None = None

    @property
    def focal_length_px(self) -> float:
        """Mean focal length over the readings (px)."""
        return float(np.mean(self.readings_focal_length_px))

    @property
    def focal_length_sd_px(self) -> float:
        """Sample standard deviation of the readings (px); NaN for one reading."""
        n = self.readings_focal_length_px.size
        return float(np.std(self.readings_focal_length_px, ddof=1)) if n > 1 else float("nan")

    def to_dict(self) -> dict[str, Any]:
        """The JSON document: ``focal_length_px`` (mean), its spread, ``readings`` per row."""
        rows = []
        for i in range(self.distance_m.size):
            row: dict[str, Any] = {} if self.lines is None else {"line": int(self.lines[i])}
            row.update(
                distance_m=float(self.distance_m[i]),
                object_height_px=float(self.object_height_px[i]),
                focal_length_px=float(self.readings_focal_length_px[i]),
            )
            rows.append(row)
        return {
            "focal_length_px": self.focal_length_px,
            "focal_length_sd_px": self.focal_length_sd_px,
            "object_height_m": self.object_height_m,
            "readings": rows,
        }

    def model(self, width: int, height: int) -> Pinhole:
        """A centred, square-pixel, distortion-free pinhole with ``fx = fy =`` the mean."""
        f = self.focal_length_px
        try:
            return Pinhole(f, f, (width - 1) / 2.0, (height - 1) / 2.0, width, height)
        except ValueError as exc:
            raise CamrangeError(f"calibrated camera is invalid: {exc}") from exc

    def camera(self, width: int, height: int, pose: Pose) -> Camera:
        """A :class:`Camera` at *pose*; see :meth:`model`."""
        return Camera(self.model(width, height), pose)


def focal_calibration(
    distance_m: np.ndarray,
    object_height_px: np.ndarray,
    object_height_m: float,
    lines: np.ndarray | None = None,
) -> FocalCalibration:
    """Eq. 13 for every reading; see :func:`focal_length_px`.

    Parameters
    ----------
    distance_m, object_height_px : array_like, shape (N,)
        Readings, N >= 1.
    object_height_m : float
        Real height of the object (m).
    lines : array_like of int, shape (N,), optional
        Source CSV lines, carried into the result.

    Returns
    -------
    FocalCalibration
    """
    d, h = parallel_arrays(distance_m=distance_m, object_height_px=object_height_px)
    return FocalCalibration(d, h, float(object_height_m), focal_length_px(h, d, object_height_m), lines)


def calibrate_focal(path: str | Path, object_height_m: float) -> FocalCalibration:
    """Run the focal-length calibration on a CSV with columns ``distance_m,object_height_px``.

    Parameters
    ----------
    path : str or Path
        The readings (extra columns are ignored).
    object_height_m : float
        Real height of the photographed object (m).

    Returns
    -------
    FocalCalibration

    Raises
    ------
    CamrangeError
        Malformed file, or an impossible value (named by file, line and column).
    """
    if not np.isfinite(object_height_m) or object_height_m <= 0:
        raise CamrangeError(f"object_height_m must be a positive height in metres, got {object_height_m}")
    t = read_columns(path, FOCAL_COLUMNS)
    try:
        return focal_calibration(t["distance_m"], t["object_height_px"], object_height_m, t.lines)
    except ValueError as exc:
        head, _, idx = str(exc).rpartition(" at index ")
        if head:
            raise CamrangeError(f"{t.where(int(idx))}: {head}") from exc
        raise CamrangeError(f"{t.path}: {exc}") from exc
