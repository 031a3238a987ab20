"""The monocular paper's camera: viewing angle proportional to pixel offset.

Implements the camera implied by eq. 4-5 of the navigation-aid paper
(shared/papers/nfd-monocular-distance.txt): with ``alpha`` half the vertical
and ``gamma`` half the horizontal field of view of an ``m x n`` image, pixel
``(u, v)`` looks ``gamma * (2u - m + 1) / (m - 1)`` to the right of the axis and
``alpha * (2v - n + 1) / (n - 1)`` below it. Following the paper, the centres
of the first and last pixel columns/rows lie exactly on the FOV edges. The two
angles are separable: the ray is ``(tan(a_u), tan(a_v), 1)`` normalised, so
that a level camera reproduces eq. 4-5 for the ground point exactly.

This is exact for no real lens; it is close to an equidistant fisheye along
the centre lines and approximate for a pinhole camera (angle ``atan((v-cy)/fy)``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from camrange.camera._math import (
    as_points,
    check_image_size,
    check_number,
    normalize,
    propagate_nan,
    propagate_nonfinite,
    whole_pixels,
)

__all__ = ["FovLinear"]


@dataclass(frozen=True)
class FovLinear:
    """Angle-linear camera of the navigation-aid paper (eq. 4-5).

    Parameters
    ----------
    horizontal_fov_deg, vertical_fov_deg : float
        Full fields of view (deg), in (0, 180).
    width, height : int
        Image size ``m x n`` (px).

    Examples
    --------
    >>> cam = FovLinear(horizontal_fov_deg=49.61, vertical_fov_deg=53.07, width=416, height=416)
    >>> round(float(cam.unproject(np.array([207.5, 415.0]))[1]), 4)  # bottom row: sin(53.07 deg / 2)
    0.4467
    """

    horizontal_fov_deg: float
    vertical_fov_deg: float
    width: int
    height: int

    def __post_init__(self) -> None:
        for name in ("horizontal_fov_deg", "vertical_fov_deg"):
            value = getattr(self, name)
            check_number(name, value)
            if not np.isfinite(value) or not 0.0 < value < 180.0:
                raise ValueError(f"{name} must be in (0, 180) degrees, got {value}")
        check_image_size(self, minimum=2)

    @property
    def gamma(self) -> float:
        """Half the horizontal field of view (rad)."""
        return math.radians(self.horizontal_fov_deg) / 2.0

    @property
    def alpha(self) -> float:
        """Half the vertical field of view (rad)."""
        return math.radians(self.vertical_fov_deg) / 2.0

    @property
    def fx(self) -> float:
        """Pixels per radian horizontally (the focal length near the axis, px)."""
        return (self.width - 1) / (2.0 * self.gamma)

    @property
    def fy(self) -> float:
        """Pixels per radian vertically (the focal length near the axis, px)."""
        return (self.height - 1) / (2.0 * self.alpha)

    @property
    def cx(self) -> float:
        """Column of the optical axis (px)."""
        return (self.width - 1) / 2.0

    @property
    def cy(self) -> float:
        """Row of the optical axis (px)."""
        return (self.height - 1) / 2.0

    def angles(self, pixels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Horizontal (+ right) and vertical (+ down) viewing angles (rad) of pixels, eq. 4-5."""
        uv = as_points("pixels", pixels, 2)
        return (uv[..., 0] - self.cx) / self.fx, (uv[..., 1] - self.cy) / self.fy

    def project(self, points: np.ndarray) -> np.ndarray:
        """Project camera-frame points to pixels.

        Parameters
        ----------
        points : array_like, shape (..., 3)
            Camera frame, x right, y down, z forward.

        Returns
        -------
        numpy.ndarray, shape (..., 2)
            Pixels; NaN for ``z <= 0``.
        """
        p = as_points("points", points, 3)
        z = p[..., 2]
        with np.errstate(invalid="ignore", divide="ignore"):
            z = np.where(z > 0, z, np.nan)
            a_u = np.arctan(p[..., 0] / z)
            a_v = np.arctan(p[..., 1] / z)
        return propagate_nan(p, np.stack([self.cx + self.fx * a_u, self.cy + self.fy * a_v], axis=-1))

    def unproject(self, pixels: np.ndarray) -> np.ndarray:
        """Unit rays through pixels; NaN where an angle reaches 90 deg.

        Parameters
        ----------
        pixels : array_like, shape (..., 2)

        Returns
        -------
        numpy.ndarray, shape (..., 3)
            All NaN also for a NaN or infinite pixel.
        """
        uv = as_points("pixels", pixels, 2)
        a_u, a_v = self.angles(uv)
        ok = (np.abs(a_u) < np.pi / 2) & (np.abs(a_v) < np.pi / 2)
        with np.errstate(invalid="ignore"):  # tan(inf): NaN, refused by ok
            ray = np.stack([np.tan(a_u), np.tan(a_v), np.ones_like(a_u)], axis=-1)
        return propagate_nonfinite(uv, np.where(ok[..., None], normalize(ray), np.nan))

    def scaled(self, width: int, height: int) -> FovLinear:
        """The same camera for an image resized to ``width x height`` (px, whole numbers >= 2)."""
        width, height = whole_pixels("width", width, 2), whole_pixels("height", height, 2)
        return FovLinear(self.horizontal_fov_deg, self.vertical_fov_deg, width, height)
