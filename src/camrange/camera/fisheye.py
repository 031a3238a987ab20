"""Fisheye cameras: equidistant, equisolid, stereographic, orthographic, Kannala-Brandt.

A ray at off-axis angle ``theta`` and image-plane azimuth ``phi`` lands at radius
``r = f * g(theta)`` from the principal point, with ``g`` from
:data:`FISHEYE_PROJECTIONS` (``theta``, ``theta`` polynomial for Kannala-Brandt
as in OpenCV's ``cv2.fisheye``, ``2 sin(theta/2)``, ``2 tan(theta/2)``,
``sin(theta)``). Points beyond half the field of view ``fov_deg`` project to
NaN, and pixels beyond it unproject to NaN.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal, cast, get_args

import numpy as np

from camrange.camera._math import (
    as_points,
    check_finite,
    check_focal_lengths,
    check_image_size,
    check_number,
    check_principal_point,
    propagate_nan,
    propagate_nonfinite,
    rays_from_angles,
    whole_pixels,
)

__all__ = ["FISHEYE_PROJECTIONS", "Fisheye", "FisheyeProjection", "angle_of_radius", "radius_of_angle"]

FisheyeProjection = Literal["equidistant", "equisolid", "stereographic", "orthographic", "kannala_brandt"]
_PROJECTIONS: tuple[str, ...] = get_args(FisheyeProjection)

#: Maximum off-axis angle (rad) each projection can represent.
_MAX_THETA = {
    "equidistant": math.pi,
    "equisolid": math.pi,
    "stereographic": math.pi * 0.999,
    "orthographic": math.pi / 2,
    "kannala_brandt": math.pi,
}


def _kb(theta: np.ndarray, k: tuple[float, float, float, float]) -> np.ndarray:
    t2 = theta * theta
    return theta * (1.0 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))))


def _kb_inverse(r: np.ndarray, k: tuple[float, float, float, float]) -> np.ndarray:
    theta = np.array(r, dtype=np.float64, copy=True)
    for _ in range(30):
        t2 = theta * theta
        f = _kb(theta, k) - r
        df = 1.0 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])))
        with np.errstate(invalid="ignore", divide="ignore"):
            step = f / df
        theta = theta - step
        if np.nanmax(np.abs(step), initial=0.0) < 1e-14:
            break
    t2 = theta * theta
    slope = 1.0 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])))
    # a root on the rising branch only: the polynomial folds back at large angles
    ok = (np.abs(_kb(theta, k) - r) < 1e-9) & (theta >= 0.0) & (slope > 0.0)
    return np.where(ok, theta, np.nan)


def _kb_fold_deg(k: tuple[float, float, float, float], half_fov_deg: float) -> float | None:
    """The first off-axis angle (deg) within *half_fov_deg* where ``r(theta)`` stops rising, or None.

    ``dr/dtheta = 1 + 3 k1 t^2 + 5 k2 t^4 + 7 k3 t^6 + 9 k4 t^8``, sampled every 0.05 deg.
    """
    theta = np.radians(np.linspace(0.0, half_fov_deg, max(2, int(half_fov_deg * 20) + 1)))
    t2 = theta * theta
    slope = 1.0 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])))
    bad = np.flatnonzero(slope <= 0.0)
    return float(np.degrees(theta[bad[0]])) if bad.size else None


_Map = Callable[[np.ndarray], np.ndarray]
FISHEYE_PROJECTIONS: dict[str, tuple[_Map, _Map]] = {
    "equidistant": (lambda t: t, lambda r: r),
    "equisolid": (lambda t: 2.0 * np.sin(t / 2.0), lambda r: 2.0 * np.arcsin(np.clip(r / 2.0, -1.0, 1.0))),
    "stereographic": (lambda t: 2.0 * np.tan(t / 2.0), lambda r: 2.0 * np.arctan(r / 2.0)),
    "orthographic": (np.sin, lambda r: np.arcsin(np.where(r <= 1.0, r, np.nan))),
}
"""Unit-focal mappings ``theta -> r`` and ``r -> theta`` of each closed-form projection.

Four of :data:`FisheyeProjection`'s five names: ``kannala_brandt`` has coefficients
``k1..k4`` and so no parameter-free pair; :func:`radius_of_angle` and
:func:`angle_of_radius` take every name (and NaN outside the mappings' domain).
"""


def check_projection(projection: object) -> None:
    """Raise ``ValueError`` unless *projection* is one of :data:`FisheyeProjection`'s names.

    Examples
    --------
    >>> check_projection("fish")
    Traceback (most recent call last):
    ...
    ValueError: projection must be one of equidistant, equisolid, ..., kannala_brandt, got 'fish'
    """
    if not isinstance(projection, str) or projection not in _PROJECTIONS:
        raise ValueError(f"projection must be one of {', '.join(_PROJECTIONS)}, got {projection!r}")


def check_fov_deg(projection: str, fov_deg: object) -> None:
    """Raise ``ValueError`` unless *fov_deg* is a full field of view (deg) *projection* can hold."""
    check_number("fov_deg", fov_deg)
    fov = cast(float, fov_deg)
    limit = min(360.0, 2.0 * math.degrees(_MAX_THETA[projection]))
    if not np.isfinite(fov) or not 0.0 < fov <= limit:
        raise ValueError(f"fov_deg must be in (0, {limit:.4g}] for {projection}, got {fov_deg}")


def radius_of_angle(
    projection: str, theta: np.ndarray, k: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
) -> np.ndarray:
    """Image radius at unit focal length for off-axis angle *theta* (rad).

    NaN for a negative or NaN *theta*: an off-axis angle is ``>= 0`` (the mappings
    are odd, so a negative angle gave a negative radius no ray has).

    Raises
    ------
    ValueError
        For a *projection* not in :data:`FisheyeProjection`, naming those.

    Examples
    --------
    >>> radius_of_angle("equisolid", np.radians([-30.0, 0.0, 90.0])).round(4).tolist()
    [nan, 0.0, 1.4142]
    """
    check_projection(projection)
    theta = np.asarray(theta, dtype=np.float64)
    return np.where(theta >= 0.0, _radius(projection, theta, k), np.nan)[()]  # a number in, a number out


def _radius(projection: str, theta: np.ndarray, k: tuple[float, float, float, float]) -> np.ndarray:
    """:func:`radius_of_angle` of angles known ``>= 0`` (a camera's own rays), unchecked."""
    return _kb(theta, k) if projection == "kannala_brandt" else FISHEYE_PROJECTIONS[projection][0](theta)


def angle_of_radius(
    projection: str, r: np.ndarray, k: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
) -> np.ndarray:
    """Off-axis angle (rad) of an image radius *r* at unit focal length (inverse of the above).

    NaN for a negative or NaN *r* (a radius is ``>= 0``) and beyond the projection's
    reach (orthographic ``r > 1``).

    Raises
    ------
    ValueError
        For a *projection* not in :data:`FisheyeProjection`, naming those.

    Examples
    --------
    >>> angle_of_radius("orthographic", np.array([-0.5, 0.5, 1.5])).round(4).tolist()
    [nan, 0.5236, nan]
    """
    check_projection(projection)
    r = np.asarray(r, dtype=np.float64)
    return np.where(r >= 0.0, _angle(projection, r, k), np.nan)[()]  # a number in, a number out


def _angle(projection: str, r: np.ndarray, k: tuple[float, float, float, float]) -> np.ndarray:
    """:func:`angle_of_radius` of radii known ``>= 0`` (a camera's own pixels), unchecked."""
    if projection == "kannala_brandt":
        return _kb_inverse(r, k)
    with np.errstate(invalid="ignore"):
        return FISHEYE_PROJECTIONS[projection][1](r)


@dataclass(frozen=True)
class Fisheye:
    """A fisheye camera with one of :data:`FisheyeProjection`'s mappings.

    Parameters
    ----------
    projection : {"equidistant", "equisolid", "stereographic", "orthographic", "kannala_brandt"}
    fx, fy : float
        Focal lengths (px), ``r = f * g(theta)``.
    cx, cy : float
        Principal point (px), finite; within the image or at most its width
        (height) outside it.
    width, height : int
        Image size (px).
    fov_deg : float
        Full field of view (deg), up to 360 (up to 180 for orthographic).
    k1, k2, k3, k4 : float
        Kannala-Brandt coefficients (OpenCV ``cv2.fisheye`` convention), finite;
        must be 0 for the other projections.

    Examples
    --------
    >>> cam = Fisheye.from_fov("equidistant", 180.0, 1000, 1000)
    >>> cam.project(np.array([1.0, 0.0, 0.0])).round(3).tolist()  # 90 deg off axis: circle edge
    [999.5, 499.5]
    """

    projection: FisheyeProjection
    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int
    fov_deg: float = 180.0
    k1: float = 0.0
    k2: float = 0.0
    k3: float = 0.0
    k4: float = 0.0

    def __post_init__(self) -> None:
        check_projection(self.projection)
        # before the focal lengths: from_fov derives them from k, a NaN k1 made "fx must be positive"
        check_finite(self, ("cx", "cy", "k1", "k2", "k3", "k4"))
        check_fov_deg(self.projection, self.fov_deg)
        check_focal_lengths(self)  # after fov_deg: from_fov derives them from it
        check_image_size(self)
        check_principal_point(self)
        if self.projection != "kannala_brandt" and any(self.k):
            raise ValueError("k1..k4 apply only to projection 'kannala_brandt'")
        if self.projection == "kannala_brandt" and any(self.k):
            fold = _kb_fold_deg(self.k, self.fov_deg / 2.0)
            if fold is not None:
                raise ValueError(
                    f"k1..k4 {self.k} fold the Kannala-Brandt curve back {fold:.3g} deg off axis, inside "
                    f"fov_deg {self.fov_deg:g}: rays beyond it would share pixels with nearer ones "
                    f"(give fov_deg at most {2 * fold:.3g}, or check the coefficients)"
                )

    @classmethod
    def from_fov(
        cls,
        projection: FisheyeProjection,
        fov_deg: float,
        width: int,
        height: int,
        k: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0),
    ) -> Fisheye:
        """A centred fisheye whose image circle (at ``fov_deg``) fills the shorter side.

        Raises
        ------
        ValueError
            When *k* puts the edge of the field of view at a radius <= 0 (no
            positive focal length fits the circle), naming k1..k4, or as the
            constructor does (an unknown *projection*, a NaN *k*, a *fov_deg*
            beyond the projection's, a *width* that is no whole number of pixels).
        """
        check_projection(projection)
        check_fov_deg(projection, fov_deg)
        radius = min(whole_pixels("width", width), whole_pixels("height", height)) / 2.0
        g = float(radius_of_angle(projection, np.radians(fov_deg) / 2.0, k))
        if math.isfinite(g) and g <= 0:  # a NaN or inf k is named by the constructor
            raise ValueError(
                f"k1..k4 {tuple(float(c) for c in k)} give the edge of fov_deg {fov_deg:g} the radius "
                f"{g:.3g} at unit focal length: no positive focal length fits the image circle"
            )
        f = radius / g
        return cls(projection, f, f, (width - 1) / 2.0, (height - 1) / 2.0, width, height, fov_deg, *k)

    @property
    def k(self) -> tuple[float, float, float, float]:
        """Kannala-Brandt coefficients ``(k1, k2, k3, k4)``."""
        return (self.k1, self.k2, self.k3, self.k4)

    @property
    def max_theta(self) -> float:
        """Largest off-axis angle in view (rad)."""
        return min(math.radians(self.fov_deg) / 2.0, _MAX_THETA[self.projection])

    def project(self, points: np.ndarray) -> np.ndarray:
        """Project camera-frame points (x right, y down, z forward) to pixels.

        Parameters
        ----------
        points : array_like, shape (..., 3)

        Returns
        -------
        numpy.ndarray, shape (..., 2)
            Pixels; NaN beyond ``fov_deg / 2`` off axis (and for the zero vector).
        """
        p = as_points("points", points, 3)
        rho = np.hypot(p[..., 0], p[..., 1])
        theta = np.arctan2(rho, p[..., 2])
        phi = np.arctan2(p[..., 1], p[..., 0])
        r = _radius(self.projection, theta, self.k)  # theta = arctan2(rho, z) >= 0
        bad = (theta > self.max_theta + 1e-12) | ((rho == 0) & (p[..., 2] <= 0))
        u = np.where(bad, np.nan, self.cx + self.fx * r * np.cos(phi))
        v = np.where(bad, np.nan, self.cy + self.fy * r * np.sin(phi))
        return propagate_nan(p, np.stack([u, v], axis=-1))

    def unproject(self, pixels: np.ndarray) -> np.ndarray:
        """Unit rays through pixels; NaN outside the field of view.

        Parameters
        ----------
        pixels : array_like, shape (..., 2)

        Returns
        -------
        numpy.ndarray, shape (..., 3)
        """
        uv = as_points("pixels", pixels, 2)
        x = (uv[..., 0] - self.cx) / self.fx
        y = (uv[..., 1] - self.cy) / self.fy
        r = np.hypot(x, y)
        theta = _angle(self.projection, r, self.k)  # r = hypot(...) >= 0
        theta = np.where((theta >= 0.0) & (theta <= self.max_theta + 1e-12), theta, np.nan)
        return propagate_nonfinite(uv, rays_from_angles(theta, np.arctan2(y, x)))

    def scaled(self, width: int, height: int) -> Fisheye:
        """The same lens for an image resized to ``width x height`` (px, positive whole numbers)."""
        width, height = whole_pixels("width", width), whole_pixels("height", height)
        sx, sy = width / self.width, height / self.height
        return Fisheye(
            self.projection,
            self.fx * sx,
            self.fy * sy,
            (self.cx + 0.5) * sx - 0.5,
            (self.cy + 0.5) * sy - 0.5,
            width,
            height,
            self.fov_deg,
            *self.k,
        )
