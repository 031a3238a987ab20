"""Effective range, pixel-shift error and point-of-interest error (paper section 4.2, eq. 12, 14-15).

The paper's error analysis: a one-pixel shift of the point of interest (POI)
moves the ground-plane estimate by ``h tan(theta + 2 alpha/(n-1)) - h tan(theta)``,
0.013 m at the blind-area edge (2.4 m) but 0.196 m near 10 m for its camera
(h = 1.2 m, 416 rows, vertical FOV 53.07 deg), so it fixed the effective range at
2.4-10 m. camrange generalises this to any camera model and pose: the effective
range is where a shift of ``pixel_error_px`` rows of the POI, towards the horizon
(the larger of the two errors), changes the distance by at most ``max_error_pct``
percent; the near limit is at least the nearest ground seen (the blind area).

Both the limits and the error table are measured on the ground straight ahead
(the camera's heading), the line the paper's analysis follows. A camera that is not
rolled sees it on its principal column; a rolled one sees it turned with the
image, and the POI is moved along that image line (rows turned by the roll), so
that the roll only changes which part of the line is in view: the near limit is
where the line leaves the image, and the far limit of a rolled pinhole is the
level camera's.

:func:`paper_pixel_error_m` is eq. 14-15 as printed: note it divides the FOV by
``n`` (416) where eq. 4 divides by ``n - 1`` and counts rows from the bottom; with
the ``n - 1`` of eq. 4 (the :class:`~camrange.camera.FovLinear` convention) the
same camera gives 0.0135 m and 0.200 m (:func:`pixel_shift_error_m`).
"""

from __future__ import annotations

import functools
import math
import numbers
from collections.abc import Hashable
from typing import cast

import numpy as np
from numpy.typing import ArrayLike

from camrange.camera import Camera
from camrange.camera._ahead import IN_VIEW_SLACK_PX, ahead_in_view, ahead_pixels, ground_distance_m
from camrange.errors import is_real_number

__all__ = [
    "camera_effective_range_m",
    "effective_range_m",
    "paper_pixel_error_m",
    "pixel_shift_error_m",
    "poi_error_fraction",
]

_SAMPLES = 2048


def _scalar(value: object) -> object:
    """*value*, or the number a 0-d numpy array (``np.array(5.0)``, a reduction's result) or scalar holds."""
    if (
        isinstance(value, (np.ndarray, np.generic))
        and np.ndim(value) == 0
        and np.asarray(value).dtype.kind in "iuf"
    ):
        return np.asarray(value).item()
    return value


def _positive(name: str, value: object) -> float:
    """*value* as a float, > 0 and finite; else TypeError (not a number) or ValueError naming *name*.

    A 0-d numpy array (``np.array(5.0)``, what numpy's reductions give) is its number.
    """
    value = _scalar(value)
    if not is_real_number(value):
        raise TypeError(f"{name} must be a positive number, got {type(value).__name__} {value!r}")
    number = float(value)
    if not (math.isfinite(number) and number > 0):
        raise ValueError(f"{name} must be a positive number, got {value}")
    return number


_TANGENT_STEP_RAD = 1e-7


def _shifted_distance(
    camera: Camera, depression: np.ndarray, pixel_error_px: float
) -> tuple[np.ndarray, np.ndarray]:
    """Distance after moving the POI *pixel_error_px* px towards the horizon along the line ahead.

    The shift follows the image of the ground line straight ahead (its tangent),
    which is the image row for a camera that is not rolled. Returns the distance
    (NaN where the shifted pixel sees no ground) and the margin of
    :func:`~camrange.camera._ahead.ahead_pixels`.
    """
    uv, margin = ahead_pixels(camera, depression)
    towards, _ = ahead_pixels(camera, depression - _TANGENT_STEP_RAD)
    step = towards - uv
    with np.errstate(invalid="ignore", divide="ignore"):
        step = step / np.linalg.norm(step, axis=-1, keepdims=True)
    ground = camera.ground_point(uv + pixel_error_px * step)
    return np.hypot(ground[..., 0], ground[..., 1]), margin


def pixel_shift_error_m(camera: Camera, distance_m: ArrayLike, pixel_error_px: float = 1.0) -> np.ndarray:
    """Change of the ground-plane distance when the POI moves *pixel_error_px* px towards the horizon.

    The generalised eq. 14-15: the ground point straight ahead (along the
    camera's heading) at ``distance_m`` is projected into the image, moved
    towards the horizon along the image of that ground line (up its rows for a
    camera that is not rolled; across them for a rolled one, where the line is
    turned with the image), and the exact ground intersection
    (:meth:`~camrange.camera.Camera.ground_point`) recomputed.

    Parameters
    ----------
    camera : Camera
    distance_m : array_like, shape (...)
        Ground distances straight ahead (m).
    pixel_error_px : float
        Shift (px), > 0.

    Returns
    -------
    numpy.ndarray, shape (...)
        Distance change (m), ``inf`` if the shifted pixel sees no ground, NaN if the
        ground point at that distance is outside the image (columns -0.5 to
        width - 0.5, widened to the principal column; rows -0.5 to the last row's
        centre, height - 1, where the blind area is measured).

    Raises
    ------
    ValueError, TypeError
        If *pixel_error_px* is not a positive finite number.

    Examples
    --------
    >>> from camrange.camera import FovLinear, Pose
    >>> cam = Camera(FovLinear(49.61, 53.07, 416, 416), Pose(1.2))
    >>> round(float(pixel_shift_error_m(cam, cam.blind_area_m())), 4)  # eq. 14 with n - 1
    0.0135
    """
    pixel_error_px = _positive("pixel_error_px", pixel_error_px)
    d = np.asarray(distance_m, dtype=np.float64)
    with np.errstate(invalid="ignore"):
        dep = np.where(d >= 0, np.arctan2(camera.pose.height_m, d), np.nan)
    shifted, margin = _shifted_distance(camera, dep, pixel_error_px)
    seen = np.isfinite(dep) & (margin >= -IN_VIEW_SLACK_PX)
    return np.where(seen, np.where(np.isnan(shifted), np.inf, shifted - d), np.nan)


def effective_range_m(
    camera: Camera, max_error_pct: float = 5.0, pixel_error_px: float = 1.0
) -> tuple[float, float]:
    """Near and far limits (m) of the range where a pixel error stays within a tolerance.

    Measured on the ground straight ahead of the camera (along its heading), as
    :func:`pixel_shift_error_m` is: a rolled camera sees that line turned in the
    image, and its point of interest is shifted along it, so the roll changes
    which part of the line is in view, not the error along it.

    Parameters
    ----------
    camera : Camera
    max_error_pct : float
        Tolerated relative error of the ground-plane distance (%), > 0.
    pixel_error_px : float
        Localisation error of the box's bottom edge (px), > 0.

    Returns
    -------
    near_m, far_m : float
        ``near_m`` is the nearest ground straight ahead in view (the blind area
        of a camera that is not rolled) or, if larger, the nearest distance
        meeting the tolerance (steep cameras); ``far_m`` the farthest distance
        meeting it, capped at the farthest ground in view; ``near_m <= far_m``.
        ``(nan, nan)`` if the camera sees no ground straight ahead or no distance
        meets the tolerance (no effective range).

    Raises
    ------
    ValueError
        If *max_error_pct* or *pixel_error_px* is not positive and finite.
    TypeError
        If one of them is not a number (a str, a bool).

    Examples
    --------
    >>> from camrange.camera import FovLinear, Pose
    >>> cam = Camera(FovLinear(49.61, 53.07, 416, 416), Pose(1.2))
    >>> near, far = effective_range_m(cam, max_error_pct=5.0, pixel_error_px=2.5)
    >>> round(near, 2), round(far, 1)  # the paper's 2.4 m blind area; paper: 2.4-10 m
    (2.4, 10.1)
    """
    max_error_pct = _positive("max_error_pct", max_error_pct)
    pixel_error_px = _positive("pixel_error_px", pixel_error_px)
    tol = max_error_pct / 100.0
    view = ahead_in_view(camera)
    if view is None:
        return math.nan, math.nan

    def rel(dep: float | np.ndarray) -> np.ndarray:
        dep = np.asarray(dep, dtype=np.float64)
        d0 = ground_distance_m(camera, dep)
        d1, margin = _shifted_distance(camera, dep, pixel_error_px)
        with np.errstate(invalid="ignore", divide="ignore"):
            r = np.abs(d1 - d0) / d0
        return np.where(np.isfinite(r) & (margin >= -IN_VIEW_SLACK_PX), r, np.inf) - tol

    deps = np.linspace(view[0], view[1], _SAMPLES)  # from the farthest ground in view to the nearest
    good = rel(deps) <= 0
    if not good.any():
        return math.nan, math.nan
    first = int(np.argmax(good))
    last = len(deps) - 1 - int(np.argmax(good[::-1]))

    def refine(i_good: int, i_bad: int) -> float:
        a, b = deps[i_good], deps[i_bad]
        try:
            from scipy.optimize import brentq  # lazy: scipy.optimize costs 0.3 s of CLI start-up

            # rel once per step (it is two projections and a ground intersection); inf as a bad 1.0
            return float(brentq(lambda v: min(float(rel(v)), 1.0), a, b, xtol=1e-15))
        except ValueError:
            return float(a)

    far_dep = deps[first] if first == 0 else refine(first, first - 1)
    near_dep = deps[last] if last == len(deps) - 1 else refine(last, last + 1)
    return float(ground_distance_m(camera, near_dep)), float(ground_distance_m(camera, far_dep))


def camera_effective_range_m(camera: Camera, max_error_pct: float = 5.0) -> tuple[float, float]:
    """The effective range at the camera's own box-edge error: what ``in_range`` tests.

    :func:`effective_range_m` with ``pixel_error_px = camera.uncertainty.box_px``,
    cached per (model, pose, tolerance, error) since every frame of a run asks for
    it. A camera whose box edges are exact (``box_px = 0``) has no pixel error to
    limit it: the range is then from the nearest ground straight ahead in view
    (the blind area of a camera that is not rolled; 0 if none) to the horizon.

    Returns
    -------
    (float, float)
        Near and far limits (m).

    Raises
    ------
    ValueError, TypeError
        As :func:`effective_range_m` for *max_error_pct*.
    """
    max_error_pct = _positive("max_error_pct", max_error_pct)
    box_px = float(camera.uncertainty.box_px)
    try:
        return _camera_range(cast(Hashable, camera.model), camera.pose, max_error_pct, box_px)
    except TypeError:  # an unhashable user-defined model
        return _camera_range.__wrapped__(camera.model, camera.pose, max_error_pct, box_px)


@functools.lru_cache(maxsize=64)
def _camera_range(model: Hashable, pose: object, max_error_pct: float, box_px: float) -> tuple[float, float]:
    camera = Camera(model, pose)  # type: ignore[arg-type]
    if box_px == 0:
        view = ahead_in_view(camera)
        return (0.0 if view is None else float(ground_distance_m(camera, view[1]))), math.inf
    return effective_range_m(camera, max_error_pct, box_px)


def paper_pixel_error_m(
    height_m: float,
    vertical_fov_deg: float,
    rows: int,
    row_from_bottom: ArrayLike,
    pixel_error_px: float = 1.0,
    pitch_deg: float = 0.0,
) -> np.ndarray:
    """Eq. 14-15 as printed: ``h tan(beta + 2 alpha (k + e)/n) - h tan(beta + 2 alpha k / n)``.

    Parameters
    ----------
    height_m : float
        Camera height ``h`` (m).
    vertical_fov_deg : float
        Full vertical FOV ``2 alpha`` (deg).
    rows : int
        Image rows ``n`` (the printed formula divides by ``n``, not ``n - 1``).
    row_from_bottom : array_like
        Row ``k`` counted from the bottom of the image (the paper's "y = 155").
    pixel_error_px : float
        Shift ``e`` (px).
    pitch_deg : float
        Pitch ``delta`` (deg, + down); ``beta = 90 deg - alpha - delta`` (eq. 7).

    Returns
    -------
    numpy.ndarray
        Distance change (m).

    Raises
    ------
    ValueError, TypeError
        If *height_m* or *pixel_error_px* is not a positive number, *vertical_fov_deg*
        not in ``(0, 180)``, *rows* not a positive integer or *pitch_deg* not finite.

    Examples
    --------
    >>> paper_pixel_error_m(1.2, 53.07, 416, [0, 155]).round(3).tolist()  # eq. 14, eq. 15
    [0.013, 0.196]
    """
    height_m = _positive("height_m", height_m)
    pixel_error_px = _positive("pixel_error_px", pixel_error_px)
    if not _positive("vertical_fov_deg", vertical_fov_deg) < 180.0:
        raise ValueError(f"vertical_fov_deg must be in (0, 180), got {vertical_fov_deg}")
    given = _scalar(rows)
    if isinstance(given, float) and given.is_integer():  # 416.0, the paper's n as a float
        given = int(given)
    if not is_real_number(given):
        raise TypeError(f"rows must be a positive whole number, got {type(rows).__name__} {rows!r}")
    if not isinstance(given, numbers.Integral) or given < 1:
        raise ValueError(f"rows must be a positive whole number, got {rows!r}")
    rows = int(given)
    pitch_deg = _scalar(pitch_deg)
    if not is_real_number(pitch_deg):
        raise TypeError(f"pitch_deg must be a number, got {type(pitch_deg).__name__} {pitch_deg!r}")
    if not math.isfinite(pitch_deg):
        raise ValueError(f"pitch_deg must be finite, got {pitch_deg}")
    alpha = math.radians(vertical_fov_deg) / 2.0
    beta = math.pi / 2.0 - alpha - math.radians(pitch_deg)
    k = np.asarray(row_from_bottom, dtype=np.float64)
    step = 2.0 * alpha / rows
    return height_m * (np.tan(beta + step * (k + pixel_error_px)) - np.tan(beta + step * k))


def poi_error_fraction(width_m: ArrayLike, distance_m: ArrayLike) -> np.ndarray:
    """Largest relative error of the bottom-centre POI, eq. 12: ``(sqrt((w/2)^2 + d^2) - d) / d``.

    Parameters
    ----------
    width_m : array_like
        Object width ``w`` (m).
    distance_m : array_like
        Distance ``d`` to the object (m), > 0.

    Returns
    -------
    numpy.ndarray
        The fraction (0.04 is 4 %); NaN where an input is NaN.

    Raises
    ------
    ValueError
        If a width is negative or infinite, or a distance zero, negative or infinite.

    Examples
    --------
    >>> round(float(poi_error_fraction(1.42, 2.5)), 4)  # the paper's long fence: 4 %
    0.0395
    """
    w = np.asarray(width_m, dtype=np.float64)
    d = np.asarray(distance_m, dtype=np.float64)
    with np.errstate(invalid="ignore"):
        bad_w = np.isinf(w) | (w < 0)
        if bad_w.any():
            raise ValueError(f"width_m must be >= 0 and finite (NaN: unknown), got {w[bad_w].flat[0]}")
        bad_d = np.isinf(d) | (d <= 0)
        if bad_d.any():
            raise ValueError(f"distance_m must be > 0 and finite (NaN: unknown), got {d[bad_d].flat[0]}")
    with np.errstate(invalid="ignore", divide="ignore"):
        return (np.sqrt((w / 2.0) ** 2 + d**2) - d) / d
