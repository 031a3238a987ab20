"""Field of view from ground markers: the navigation-aid paper's calibration (section 4.1).

Implements the calibration of shared/papers/nfd-monocular-distance.txt,
section 4.1, with eq. 1-3 (and eq. 7-8 for a pitched camera):

* **Vertical FOV** (Table 2). A level camera at height ``h`` sees the ground
  from the blind-area edge ``b`` onwards, measured along the centre line from
  the foot of the tripod. ``tan(beta) = b / h`` (eq. 1) and
  ``alpha + beta + delta = 90 deg`` (eq. 2; eq. 8 with pitch ``delta``), so the
  vertical FOV is ``2 * alpha``. The paper's camera is level (``delta = 0``).
* **Horizontal FOV** (Table 3). Two markers on the ground at the left and right
  image edges, ``w`` apart (the full span), on a line at ground distance ``d``
  from the foot of the tripod, camera at height ``h`` pitched to look at that
  line. The markers lie at slant distance ``d' = sqrt(d^2 + h^2)`` along the
  optical axis, so ``gamma = atan((w / 2) / d')`` and the FOV is ``2 * gamma``.
  The paper's text calls ``w`` a half width, but its Table 3 numbers come out
  only with ``w`` the full span (shared/docs/method.md, part A).

Both are read as readings of the paper's :class:`~camrange.camera.FovLinear`
camera: the first and last pixel rows/columns are the FOV edges, so a
``FovLinear`` camera with the calibrated FOVs reproduces the measured blind
area (``Camera.blind_area_m``) and marker positions exactly. The per-reading
FOVs are averaged, as in the paper.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from camrange.camera.base import Camera
from camrange.camera.fov_linear import FovLinear
from camrange.camera.pose import Pose
from camrange.errors import CamrangeError, parallel_arrays
from camrange.tables import Columns, read_columns

__all__ = [
    "HORIZONTAL_COLUMNS",
    "VERTICAL_COLUMNS",
    "HorizontalReadings",
    "MarkerCalibration",
    "calibrate_markers",
    "horizontal_fov_from_markers_deg",
    "horizontal_readings",
    "vertical_fov_from_blind_area_deg",
    "vertical_readings",
]

#: CSV columns of the vertical readings (Table 2).
VERTICAL_COLUMNS = ("camera_height_m", "blind_area_m")
#: CSV columns of the horizontal readings (Table 3).
HORIZONTAL_COLUMNS = ("camera_height_m", "ground_distance_m", "marker_span_m")


def _positive(name: str, value: np.ndarray, allow_zero: bool = False) -> None:
    bad = ~np.isfinite(value) | ((value < 0) if allow_zero else (value <= 0))
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        need = "non-negative" if allow_zero else "positive"
        raise ValueError(f"{name} must be {need} and finite, got {value.flat[i]} at index {i}")


def vertical_fov_from_blind_area_deg(
    camera_height_m: np.ndarray | float, blind_area_m: np.ndarray | float, pitch_deg: float = 0.0
) -> np.ndarray:
    """Vertical FOV (deg) from camera height and blind area, eq. 1-2 (eq. 7-8 when pitched).

    Parameters
    ----------
    camera_height_m : array_like, shape (...)
        Height ``h`` of the camera centre above the ground (m), > 0.
    blind_area_m : array_like, shape (...)
        Ground distance ``b`` (m) from the foot of the camera to the nearest
        ground point the bottom image row sees, on the centre line; > 0.
    pitch_deg : float
        Downward pitch ``delta`` of the optical axis (deg), finite and within
        +-90; the paper uses 0.

    Returns
    -------
    numpy.ndarray, shape (...)
        ``2 * alpha = 2 * (90 deg - beta - delta)`` with ``beta = atan(b / h)``.
        Values outside (0, 180) mean the readings contradict the pitch.

    Raises
    ------
    ValueError
        A non-positive or non-finite height or blind area, or a pitch that is
        not a finite angle within +-90 degrees.

    Examples
    --------
    Table 2, reading (a) of the paper (53.95 deg):

    >>> round(float(vertical_fov_from_blind_area_deg(0.794, 1.56)), 2)
    53.95
    """
    h = np.asarray(camera_height_m, dtype=np.float64)
    b = np.asarray(blind_area_m, dtype=np.float64)
    _positive("camera_height_m", h)
    _positive("blind_area_m", b)
    _check_pitch_deg("pitch_deg", pitch_deg)
    beta = np.degrees(np.arctan2(b, h))
    return 2.0 * (90.0 - beta - pitch_deg)


def _check_pitch_deg(name: str, pitch_deg: float) -> None:
    """Raise ``ValueError`` naming *name* unless *pitch_deg* is finite and within +-90 degrees.

    Examples
    --------
    >>> _check_pitch_deg("pitch_deg", 5.0)
    >>> _check_pitch_deg("pitch_deg", float("nan"))
    Traceback (most recent call last):
    ...
    ValueError: pitch_deg must be a finite angle within +-90 degrees, got nan
    """
    if not (np.isfinite(pitch_deg) and abs(pitch_deg) <= 90.0):
        raise ValueError(f"{name} must be a finite angle within +-90 degrees, got {pitch_deg:g}")


def horizontal_fov_from_markers_deg(
    camera_height_m: np.ndarray | float,
    ground_distance_m: np.ndarray | float,
    marker_span_m: np.ndarray | float,
) -> np.ndarray:
    """Horizontal FOV (deg) from two edge markers, eq. 3 as Table 3 applies it.

    Parameters
    ----------
    camera_height_m : array_like, shape (...)
        Camera height ``h`` (m), > 0.
    ground_distance_m : array_like, shape (...)
        Ground distance ``d`` (m) from the foot of the camera to the line of the
        two markers, >= 0; the camera is pitched to look at that line.
    marker_span_m : array_like, shape (...)
        Full distance ``w`` (m) between the left-edge and right-edge markers, > 0.

    Returns
    -------
    numpy.ndarray, shape (...)
        ``2 * gamma`` with ``gamma = atan((w / 2) / sqrt(d^2 + h^2))``.

    Examples
    --------
    Table 3, reading (f) of the paper (47.16 deg):

    >>> round(float(horizontal_fov_from_markers_deg(1.183, 1.040, 1.375)), 2)
    47.16
    """
    h = np.asarray(camera_height_m, dtype=np.float64)
    d = np.asarray(ground_distance_m, dtype=np.float64)
    w = np.asarray(marker_span_m, dtype=np.float64)
    _positive("camera_height_m", h)
    _positive("ground_distance_m", d, allow_zero=True)
    _positive("marker_span_m", w)
    return 2.0 * np.degrees(np.arctan2(w / 2.0, np.hypot(d, h)))


@dataclass(frozen=True, eq=False)
class VerticalReadings:
    """Per-reading results of the vertical (blind-area) calibration, all shape ``(N,)``.

    Parameters
    ----------
    camera_height_m, blind_area_m : numpy.ndarray
        The measurements ``h`` and ``b`` (m).
    beta_deg, alpha_deg, vertical_fov_deg : numpy.ndarray
        Angle of the blind-area edge from the vertical, half and full vertical FOV (deg).
    pitch_deg : float
        Pitch the readings were taken at (deg, + down).
    lines : numpy.ndarray or None
        CSV line of each reading, when read from a file.
    """

    camera_height_m: np.ndarray
    blind_area_m: np.ndarray
    beta_deg: np.ndarray
    alpha_deg: np.ndarray
    vertical_fov_deg: np.ndarray
    pitch_deg: float = 0.0
    lines: np.ndarray | None = None

    def rows(self) -> list[dict[str, Any]]:
        """One dict per reading, keyed like the fields (the JSON ``readings``)."""
        keys = ("camera_height_m", "blind_area_m", "beta_deg", "alpha_deg", "vertical_fov_deg")
        return _rows(self, keys)


@dataclass(frozen=True, eq=False)
class HorizontalReadings:
    """Per-reading results of the horizontal (edge-marker) calibration, all shape ``(N,)``.

    Parameters
    ----------
    camera_height_m, ground_distance_m, marker_span_m : numpy.ndarray
        The measurements ``h``, ``d`` and ``w`` (m).
    gamma_deg, horizontal_fov_deg : numpy.ndarray
        Half and full horizontal FOV (deg).
    lines : numpy.ndarray or None
        CSV line of each reading, when read from a file.
    """

    camera_height_m: np.ndarray
    ground_distance_m: np.ndarray
    marker_span_m: np.ndarray
    gamma_deg: np.ndarray
    horizontal_fov_deg: np.ndarray
    lines: np.ndarray | None = None

    def rows(self) -> list[dict[str, Any]]:
        """One dict per reading, keyed like the fields (the JSON ``readings``)."""
        keys = ("camera_height_m", "ground_distance_m", "marker_span_m", "gamma_deg", "horizontal_fov_deg")
        return _rows(self, keys)


def _rows(readings: Any, keys: tuple[str, ...]) -> list[dict[str, Any]]:
    n = getattr(readings, keys[0]).size
    out = []
    for i in range(n):
        row: dict[str, Any] = {} if readings.lines is None else {"line": int(readings.lines[i])}
        row.update({k: float(getattr(readings, k)[i]) for k in keys})
        out.append(row)
    return out


def vertical_readings(
    camera_height_m: np.ndarray,
    blind_area_m: np.ndarray,
    pitch_deg: float = 0.0,
    lines: np.ndarray | None = None,
) -> VerticalReadings:
    """Evaluate eq. 1-2 per reading; see :func:`vertical_fov_from_blind_area_deg`.

    Parameters
    ----------
    camera_height_m, blind_area_m : array_like, shape (N,)
        Measurements (m).
    pitch_deg : float
        Pitch of the camera during the readings (deg, + down).
    lines : array_like of int, shape (N,), optional
        Source CSV lines, carried into the results.

    Returns
    -------
    VerticalReadings
    """
    h, b = parallel_arrays(camera_height_m=camera_height_m, blind_area_m=blind_area_m)
    fov = vertical_fov_from_blind_area_deg(h, b, pitch_deg)
    beta = np.degrees(np.arctan2(b, h))
    return VerticalReadings(h, b, beta, fov / 2.0, fov, float(pitch_deg), lines)


def horizontal_readings(
    camera_height_m: np.ndarray,
    ground_distance_m: np.ndarray,
    marker_span_m: np.ndarray,
    lines: np.ndarray | None = None,
) -> HorizontalReadings:
    """Evaluate the edge-marker formula per reading; see :func:`horizontal_fov_from_markers_deg`.

    Parameters
    ----------
    camera_height_m, ground_distance_m, marker_span_m : array_like, shape (N,)
        Measurements (m).
    lines : array_like of int, shape (N,), optional
        Source CSV lines, carried into the results.

    Returns
    -------
    HorizontalReadings
    """
    h, d, w = parallel_arrays(
        camera_height_m=camera_height_m, ground_distance_m=ground_distance_m, marker_span_m=marker_span_m
    )
    fov = horizontal_fov_from_markers_deg(h, d, w)
    return HorizontalReadings(h, d, w, fov / 2.0, fov, lines)


@dataclass(frozen=True, eq=False)
class MarkerCalibration:
    """Result of the ground-marker calibration: per-reading values and their means.

    Parameters
    ----------
    vertical : VerticalReadings or None
        Blind-area readings (Table 2), if given.
    horizontal : HorizontalReadings or None
        Edge-marker readings (Table 3), if given.
    """

    vertical: VerticalReadings | None = None
    horizontal: HorizontalReadings | None = None

    @property
    def vertical_fov_deg(self) -> float:
        """Mean vertical FOV over the readings (deg); NaN without vertical readings."""
        return float(np.mean(self.vertical.vertical_fov_deg)) if self.vertical is not None else float("nan")

    @property
    def horizontal_fov_deg(self) -> float:
        """Mean horizontal FOV over the readings (deg); NaN without horizontal readings."""
        if self.horizontal is None:
            return float("nan")
        return float(np.mean(self.horizontal.horizontal_fov_deg))

    def to_dict(self) -> dict[str, Any]:
        """The JSON document: means, their spread, and ``readings`` per row.

        Keys: ``vertical_fov_deg``, ``horizontal_fov_deg`` (means; ``None``
        when not measured), ``beta_deg``, ``alpha_deg``, ``gamma_deg`` (mean
        angles, as in the paper's "Average" rows), ``vertical_fov_sd_deg``,
        ``horizontal_fov_sd_deg`` (sample standard deviation, ``None`` for one
        reading), ``readings_pitch_deg`` (pitch of the vertical readings)
        and ``readings`` ``{"vertical": [...], "horizontal": [...]}``.
        """
        v, h = self.vertical, self.horizontal

        def sd(x: np.ndarray | None) -> float | None:
            return float(np.std(x, ddof=1)) if x is not None and x.size > 1 else None

        return {
            "vertical_fov_deg": None if v is None else self.vertical_fov_deg,
            "horizontal_fov_deg": None if h is None else self.horizontal_fov_deg,
            "beta_deg": None if v is None else float(np.mean(v.beta_deg)),
            "alpha_deg": None if v is None else float(np.mean(v.alpha_deg)),
            "gamma_deg": None if h is None else float(np.mean(h.gamma_deg)),
            "vertical_fov_sd_deg": sd(None if v is None else v.vertical_fov_deg),
            "horizontal_fov_sd_deg": sd(None if h is None else h.horizontal_fov_deg),
            "readings_pitch_deg": None if v is None else v.pitch_deg,
            "readings": {
                "vertical": [] if v is None else v.rows(),
                "horizontal": [] if h is None else h.rows(),
            },
        }

    def model(self, width: int, height: int) -> FovLinear:
        """The paper's camera with the calibrated FOVs for ``width x height`` images.

        Raises
        ------
        CamrangeError
            If the vertical or the horizontal readings are missing.
        """
        if self.vertical is None or self.horizontal is None:
            raise CamrangeError("a camera needs both the vertical and the horizontal readings")
        try:
            return FovLinear(self.horizontal_fov_deg, self.vertical_fov_deg, width, height)
        except ValueError as exc:
            raise CamrangeError(f"calibrated camera is invalid: {exc}") from exc

    def camera(self, width: int, height: int, pose: Pose) -> Camera:
        """A :class:`Camera` (FovLinear model) at *pose*; see :meth:`model`."""
        return Camera(self.model(width, height), pose)


def _checked(table: Columns, fn: Any, *args: Any) -> Any:
    """Run *fn*, turning its ValueError into a CamrangeError naming the CSV line."""
    try:
        return fn(*args)
    except ValueError as exc:
        message = str(exc)
        if " at index " in message:
            head, _, idx = message.rpartition(" at index ")
            raise CamrangeError(f"{table.where(int(idx))}: {head}") from exc
        raise CamrangeError(f"{table.path}: {message}") from exc


def calibrate_markers(
    vertical: str | Path | None = None,
    horizontal: str | Path | None = None,
    readings_pitch_deg: float = 0.0,
) -> MarkerCalibration:
    """Run the ground-marker calibration on CSV files of readings.

    Parameters
    ----------
    vertical : str or Path, optional
        CSV with columns ``camera_height_m,blind_area_m`` (Table 2).
    horizontal : str or Path, optional
        CSV with columns ``camera_height_m,ground_distance_m,marker_span_m`` (Table 3).
    readings_pitch_deg : float
        Pitch of the camera during the vertical readings (deg, + down; paper: 0).

    Returns
    -------
    MarkerCalibration

    Raises
    ------
    CamrangeError
        Neither file given, a malformed file (see :func:`camrange.tables.read_columns`),
        or an impossible value (named by file, line and column).
    """
    if vertical is None and horizontal is None:
        raise CamrangeError("give the vertical readings, the horizontal readings, or both")
    try:
        _check_pitch_deg("readings_pitch_deg", readings_pitch_deg)
    except ValueError as exc:
        raise CamrangeError(str(exc)) from exc
    v = h = None
    if vertical is not None:
        t = read_columns(vertical, VERTICAL_COLUMNS)
        v = _checked(
            t, vertical_readings, t["camera_height_m"], t["blind_area_m"], readings_pitch_deg, t.lines
        )
        bad = np.flatnonzero(~((v.vertical_fov_deg > 0) & (v.vertical_fov_deg < 180)))
        if bad.size:
            i = int(bad[0])
            raise CamrangeError(
                f"{t.where(i)}: blind area and pitch give no vertical FOV in (0, 180) degrees "
                f"(got {v.vertical_fov_deg[i]:.2f})"
            )
    if horizontal is not None:
        t = read_columns(horizontal, HORIZONTAL_COLUMNS)
        h = _checked(
            t, horizontal_readings, t["camera_height_m"], t["ground_distance_m"], t["marker_span_m"], t.lines
        )
    return MarkerCalibration(v, h)
