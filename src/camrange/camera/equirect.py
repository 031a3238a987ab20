"""Equirectangular (longitude/latitude) 360-degree camera.

Column ``u`` maps linearly to longitude in ``[-pi, pi)`` (0 straight ahead, +
to the right), row ``v`` to latitude in ``[pi/2, -pi/2]`` (+ up). Pixel
centres are at integer coordinates: the image spans ``[-0.5, width - 0.5]``.
Camera frame: x right, y down, z forward.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from camrange.camera._math import (
    as_points,
    check_image_size,
    propagate_nan,
    propagate_nonfinite,
    whole_pixels,
)

__all__ = ["MAX_COLUMN_PX", "Equirectangular"]

#: Columns farther than this from 0 (px) have no longitude: a float64 beyond 2^47 is not
#: known to 1/32 px (the step of the resampling maps), so ``u = 1e300`` wrapped round to an
#: arbitrary direction; :meth:`Equirectangular.unproject` gives NaN there.
MAX_COLUMN_PX = 2.0**47


@dataclass(frozen=True)
class Equirectangular:
    """A full-sphere equirectangular camera.

    Parameters
    ----------
    width, height : int
        Image size (px); ``width == 2 * height`` for a full panorama.

    Examples
    --------
    >>> cam = Equirectangular(2048, 1024)
    >>> cam.project(np.array([0.0, 0.0, 1.0])).tolist()  # straight ahead: image centre
    [1023.5, 511.5]
    """

    width: int
    height: int

    def __post_init__(self) -> None:
        check_image_size(self)
        if self.width != 2 * self.height:
            raise ValueError(f"an equirectangular image must be 2:1, got {self.width}x{self.height}")

    @property
    def fx(self) -> float:
        """Pixels per radian of longitude."""
        return self.width / (2.0 * math.pi)

    @property
    def fy(self) -> float:
        """Pixels per radian of latitude."""
        return self.height / math.pi

    def lonlat(self, pixels: np.ndarray) -> np.ndarray:
        """Longitude and latitude (rad) of pixels, shape (..., 2)."""
        uv = as_points("pixels", pixels, 2)
        lon = ((uv[..., 0] + 0.5) / self.width - 0.5) * 2.0 * math.pi
        lat = (0.5 - (uv[..., 1] + 0.5) / self.height) * math.pi
        return np.stack([lon, lat], axis=-1)

    def pixels_of_lonlat(self, lonlat: np.ndarray) -> np.ndarray:
        """Pixels of longitude/latitude pairs (rad), shape (..., 2)."""
        ll = as_points("lonlat", lonlat, 2)
        u = (ll[..., 0] / (2.0 * math.pi) + 0.5) * self.width - 0.5
        v = (0.5 - ll[..., 1] / math.pi) * self.height - 0.5
        return np.stack([u, v], axis=-1)

    def project(self, points: np.ndarray) -> np.ndarray:
        """Project camera-frame directions to pixels (every direction is in view).

        Parameters
        ----------
        points : array_like, shape (..., 3)

        Returns
        -------
        numpy.ndarray, shape (..., 2)
            NaN only for the zero vector.
        """
        p = as_points("points", points, 3)
        lon = np.arctan2(p[..., 0], p[..., 2])
        lat = np.arctan2(-p[..., 1], np.hypot(p[..., 0], p[..., 2]))
        zero = ~np.any(p != 0, axis=-1)
        ll = np.stack([np.where(zero, np.nan, lon), np.where(zero, np.nan, lat)], axis=-1)
        return propagate_nan(p, self.pixels_of_lonlat(ll))

    def unproject(self, pixels: np.ndarray) -> np.ndarray:
        """Unit rays through pixels.

        Parameters
        ----------
        pixels : array_like, shape (..., 2)

        Returns
        -------
        numpy.ndarray, shape (..., 3)
            All NaN for a NaN or infinite pixel, for a row outside the image
            (``v`` beyond ``[-0.5, height - 0.5]``: past a pole, no latitude) and
            for a column beyond :data:`MAX_COLUMN_PX` (no longitude to the pixel);
            other columns outside it wrap round in longitude (the panorama is periodic).

        Examples
        --------
        >>> rays = Equirectangular(1024, 512).unproject(np.array([[767.5, 255.5], [10.0, -100.0]]))
        >>> (rays.round(12) + 0.0).tolist()  # 90 deg right on the horizon; a row above the top: past the pole
        [[1.0, 0.0, 0.0], [nan, nan, nan]]
        >>> Equirectangular(1024, 512).unproject(np.array([1e300, 255.5])).tolist()  # no longitude
        [nan, nan, nan]
        """
        uv = as_points("pixels", pixels, 2)
        ll = self.lonlat(uv)
        lon, lat = ll[..., 0], ll[..., 1]
        with np.errstate(invalid="ignore"):  # sin(inf): NaN, set whole below
            c = np.cos(lat)
            rays = np.stack([c * np.sin(lon), -np.sin(lat), c * np.cos(lon)], axis=-1)
            outside = ~((uv[..., 1] >= -0.5) & (uv[..., 1] <= self.height - 0.5))  # NaN too
            outside |= ~(np.abs(uv[..., 0]) <= MAX_COLUMN_PX)
        rays[outside] = np.nan
        return propagate_nonfinite(uv, rays)

    def scaled(self, width: int, height: int) -> Equirectangular:
        """The same panorama at another size (px, positive whole numbers, 2:1)."""
        return Equirectangular(whole_pixels("width", width), whole_pixels("height", height))
