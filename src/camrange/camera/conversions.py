"""Field of view <-> focal length, and lens/sensor specifications.

``fov_from_sensor_deg`` is eq. 5 of the 360-degree paper
(shared/papers/vsvf-360-distance.txt): ``theta = 2 * atan(d / (2 f))``.

The three converters are vectorised and give NaN for an element outside their
domain (a field of view outside (0, 180) deg, a size or focal length that is
not positive and finite), as for a NaN element; :func:`pinhole_from_fov` builds
one camera and raises ``ValueError`` naming the argument instead.
"""

from __future__ import annotations

from typing import cast

import numpy as np

from camrange.camera._math import FOCAL_RANGE_PX, check_number, whole_pixels

__all__ = ["focal_px_from_fov", "fov_deg_from_focal_px", "fov_from_sensor_deg", "pinhole_from_fov"]


def _positive(values: np.ndarray) -> np.ndarray:
    """Where *values* are positive and finite (not NaN, not inf)."""
    return (values > 0.0) & (values < np.inf)


def focal_px_from_fov(fov_deg: np.ndarray | float, size_px: np.ndarray | float) -> np.ndarray:
    """Pinhole focal length (px) giving field of view *fov_deg* across *size_px* pixels.

    ``size_px / (2 tan(fov / 2))``, element-wise; NaN where *fov_deg* is not in
    (0, 180) or *size_px* is not positive and finite (a 180 deg pinhole has no
    focal length: it gave 2e-14 px; 0 deg gave inf, -10 deg a negative one).

    Examples
    --------
    >>> round(float(focal_px_from_fov(90.0, 640)), 9)
    320.0
    >>> focal_px_from_fov([180.0, 0.0, -10.0], 640).tolist()
    [nan, nan, nan]
    """
    fov = np.asarray(fov_deg, dtype=np.float64)
    size = np.asarray(size_px, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        focal = size / (2.0 * np.tan(np.radians(fov) / 2.0))
    return np.where((fov > 0.0) & (fov < 180.0) & _positive(size), focal, np.nan)[()]


def fov_deg_from_focal_px(focal_px: np.ndarray | float, size_px: np.ndarray | float) -> np.ndarray:
    """Pinhole field of view (deg) across *size_px* pixels for focal length *focal_px*.

    ``2 atan(size_px / (2 focal_px))``, element-wise; NaN where either is not
    positive and finite (a focal length of -1 px gave -179.6 deg).

    Examples
    --------
    >>> float(fov_deg_from_focal_px(320.0, 640))
    90.0
    >>> fov_deg_from_focal_px([-1.0, 0.0, np.inf], 640).tolist()
    [nan, nan, nan]
    """
    f = np.asarray(focal_px, dtype=np.float64)
    size = np.asarray(size_px, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        fov = np.degrees(2.0 * np.arctan(size / (2.0 * f)))
    return np.where(_positive(f) & _positive(size), fov, np.nan)[()]


def fov_from_sensor_deg(sensor_mm: np.ndarray | float, focal_mm: np.ndarray | float) -> np.ndarray:
    """Field of view (deg) across a sensor dimension (mm) for a focal length (mm), eq. 5.

    NaN where either is not positive and finite (:func:`fov_deg_from_focal_px`).

    Examples
    --------
    >>> round(float(fov_from_sensor_deg(36.0, 18.0)), 6)  # full-frame width, 18 mm lens
    90.0
    >>> float(fov_from_sensor_deg(-4.0, 0.0))
    nan
    """
    return fov_deg_from_focal_px(focal_mm, sensor_mm)


def pinhole_from_fov(horizontal_fov_deg: float, vertical_fov_deg: float | None, width: int, height: int):
    """A centred, distortion-free :class:`~camrange.camera.Pinhole` with the given FOVs.

    With ``vertical_fov_deg=None`` the pixels are square.

    Raises
    ------
    ValueError
        A field of view outside (0, 180) deg, or one that gives a focal length
        outside :data:`~camrange.camera._math.FOCAL_RANGE_PX`, naming it; an
        image side that is no positive whole number of pixels.
    TypeError
        A field of view that is not a number (``None`` for the horizontal one).

    Examples
    --------
    >>> round(pinhole_from_fov(90.0, None, 640, 480).fx, 9)  # 640 / (2 tan 45 deg)
    320.0
    >>> pinhole_from_fov(180.0, None, 640, 480)
    Traceback (most recent call last):
    ...
    ValueError: horizontal_fov_deg must be in (0, 180) degrees, got 180.0
    """
    from camrange.camera.pinhole import Pinhole

    sides = {"width": whole_pixels("width", width), "height": whole_pixels("height", height)}
    focal = {}
    for name, fov, side in (
        ("horizontal_fov_deg", horizontal_fov_deg, "width"),
        ("vertical_fov_deg", vertical_fov_deg, "height"),
    ):
        if fov is None and name == "vertical_fov_deg":
            continue
        check_number(name, fov, "deg")
        fov = cast(float, fov)
        if not 0.0 < fov < 180.0:  # also NaN
            raise ValueError(f"{name} must be in (0, 180) degrees, got {fov}")
        focal[name] = float(focal_px_from_fov(fov, sides[side]))
        lo, hi = FOCAL_RANGE_PX
        if not lo <= focal[name] <= hi:
            raise ValueError(
                f"{name} {fov} across the {side} of {sides[side]} px gives a focal length of "
                f"{focal[name]:.3g} px, outside {lo:g} to {hi:g}"
            )
    fx = focal["horizontal_fov_deg"]
    fy = focal.get("vertical_fov_deg", fx)
    w, h = sides["width"], sides["height"]
    return Pinhole(fx, fy, (w - 1) / 2.0, (h - 1) / 2.0, w, h)
