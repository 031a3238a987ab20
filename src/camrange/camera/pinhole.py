"""Pinhole camera with Brown-Conrady lens distortion (OpenCV's 5-coefficient model).

Frames: camera x right, y down, z forward (optical axis). Pixel centres are at
integer coordinates, the image spans ``[-0.5, width - 0.5]`` (OpenCV's
convention).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from camrange.camera._math import (
    as_points,
    check_finite,
    check_focal_lengths,
    check_image_size,
    check_principal_point,
    normalize,
    propagate_nan,
    propagate_nonfinite,
    whole_pixels,
)

__all__ = ["Pinhole", "fold_radius"]


#: Beyond this undistorted radius (``tan(theta)``; theta within 1e-8 rad of 90 deg) a fold is not sought.
_FOLD_SEARCH_RADIUS = 1e8


@functools.lru_cache(maxsize=256)
def fold_radius(k1: float, k2: float, k3: float) -> float:
    """Undistorted radius where Brown-Conrady's radial term folds back, ``inf`` if it never does.

    The distorted radius ``r_d = r (1 + k1 r^2 + k2 r^4 + k3 r^6)`` of an ideal
    normalised radius ``r = tan(theta)`` rises while ``d r_d / d r = 1 + 3 k1 r^2 +
    5 k2 r^4 + 7 k3 r^6`` is positive; beyond its first positive root the curve
    turns back and rays farther off axis land on pixels nearer ones already hold.
    That root is bracketed between the stationary points of the slope (a
    quadratic in ``r^2``, where it is monotone) and bisected to the last bit;
    folds beyond ``r = 1e8`` are not sought. Cached per coefficient triple.

    Examples
    --------
    >>> round(fold_radius(-0.3, 0.0, 0.0) ** 2, 12)  # 1 + 3 k1 r^2 = 0: r^2 = 1 / 0.9
    1.111111111111
    >>> fold_radius(0.1, 0.0, 0.0)
    inf
    """
    a, b, c = 3.0 * k1, 5.0 * k2, 7.0 * k3

    def slope(s: float) -> float:  # d r_d / d r at r^2 = s
        return 1.0 + s * (a + s * (b + s * c))

    # the slope's stationary points in s, 3 c s^2 + 2 b s + a = 0, in the form without cancellation
    # (a k3 of 1e-50 put -b + sqrt(b^2 - 3 a c) at 0 and lost the point); NaN: none, dropped below
    disc = b * b - 3.0 * a * c
    q = -(b + math.copysign(math.sqrt(disc), b)) if disc >= 0.0 else math.nan  # 2 b -> b: q halved
    with np.errstate(all="ignore"):
        stationary = [q / (3.0 * c) if c else math.nan, a / q if q else math.nan]
    top = _FOLD_SEARCH_RADIUS**2
    # and a geometric grid: brackets even where rounding moves a stationary point
    grid = np.geomspace(1e-8, top, 129)[:-1].tolist()
    ends = [*sorted(x for x in [*stationary, *grid] if 0.0 < x < top), top]
    lo = 0.0
    for hi in ends:
        if not slope(hi) > 0.0:  # the first sign change lies in (lo, hi], where the slope is monotone
            while hi - lo > 1e-16 * hi:
                mid = lo + (hi - lo) / 2.0
                if mid in (lo, hi):
                    break
                lo, hi = (mid, hi) if slope(mid) > 0.0 else (lo, mid)
            return math.sqrt(hi)
        lo = hi
    return math.inf


@dataclass(frozen=True)
class Pinhole:
    """Pinhole intrinsics with radial (k1, k2, k3) and tangential (p1, p2) distortion.

    Parameters
    ----------
    fx, fy : float
        Focal lengths (px), > 0.
    cx, cy : float
        Principal point (px); within the image or at most its width (height)
        outside it.
    width, height : int
        Image size (px), > 0.
    k1, k2, k3 : float
        Radial distortion coefficients (OpenCV order k1, k2, p1, p2, k3). Where
        they fold the radial curve back (``k1 < 0`` and others:
        :func:`fold_radius`), rays beyond the fold (:attr:`max_theta`) are not
        in view: :meth:`project` gives NaN for them.
    p1, p2 : float
        Tangential distortion coefficients (they do not move the fold).

    Examples
    --------
    >>> cam = Pinhole(fx=500.0, fy=500.0, cx=320.0, cy=240.0, width=640, height=480)
    >>> cam.project(np.array([1.0, 0.5, 10.0])).tolist()
    [370.0, 265.0]
    """

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int
    k1: float = 0.0
    k2: float = 0.0
    p1: float = 0.0
    p2: float = 0.0
    k3: float = 0.0

    def __post_init__(self) -> None:
        check_focal_lengths(self)
        check_finite(self, ("cx", "cy", "k1", "k2", "p1", "p2", "k3"))
        check_image_size(self)
        check_principal_point(self)

    # -- distortion -----------------------------------------------------------------

    @property
    def dist(self) -> tuple[float, float, float, float, float]:
        """Distortion coefficients in OpenCV's order ``(k1, k2, p1, p2, k3)``."""
        return (self.k1, self.k2, self.p1, self.p2, self.k3)

    @property
    def has_distortion(self) -> bool:
        """Whether any distortion coefficient is non-zero."""
        return bool(self.k1 or self.k2 or self.p1 or self.p2 or self.k3)  # NaN counts as non-zero

    @property
    def max_theta(self) -> float:
        """Largest off-axis angle (rad) the lens images: ``atan`` of the :func:`fold_radius`, else ``pi/2``.

        Examples
        --------
        >>> lens = Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480, k1=-0.3)
        >>> round(math.degrees(lens.max_theta), 4)  # atan(1 / sqrt(0.9))
        46.5085
        """
        return math.atan(fold_radius(self.k1, self.k2, self.k3))

    @property
    def matrix(self) -> np.ndarray:
        """The 3x3 intrinsic matrix K."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @classmethod
    def from_matrix(cls, matrix: ArrayLike, dist: ArrayLike, width: int, height: int) -> Pinhole:
        """The camera of an OpenCV matrix K and distortion vector (:attr:`matrix` and :attr:`dist` inverted).

        Parameters
        ----------
        matrix : array_like, shape (3, 3)
            ``[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]`` (px); its skew and last row are
            not read: callers check them (:func:`camrange.camera.read_opencv_yaml`).
        dist : array_like, shape (4,) or more
            ``k1, k2, p1, p2[, k3]`` (OpenCV's order); further coefficients are not read.
        width, height : int
            Image size (px).

        Raises
        ------
        ValueError
            A value the model refuses (:meth:`__post_init__`).

        Examples
        --------
        >>> Pinhole.from_matrix([[500, 0, 319.5], [0, 500, 239.5], [0, 0, 1]], [0.1, 0, 0, 0, 0], 640, 480).k1
        0.1
        """
        k = np.asarray(matrix, dtype=np.float64).reshape(3, 3)
        d = np.asarray(dist, dtype=np.float64).ravel()[:5]
        if d.size < 4:
            raise ValueError(f"dist: expected k1, k2, p1, p2[, k3] (4 or more values), got {d.size}")
        for name, value in (("width", width), ("height", height)):
            whole_pixels(name, value)
        k1, k2, p1, p2, k3 = (float(v) for v in np.pad(d, (0, 5 - d.size)))
        fx, fy, cx, cy = float(k[0, 0]), float(k[1, 1]), float(k[0, 2]), float(k[1, 2])
        return cls(fx, fy, cx, cy, int(width), int(height), k1=k1, k2=k2, p1=p1, p2=p2, k3=k3)

    def distort(self, xy: np.ndarray) -> np.ndarray:
        """Apply the distortion to normalised image coordinates.

        Parameters
        ----------
        xy : array_like, shape (..., 2)
            Ideal normalised coordinates ``(X/Z, Y/Z)``.

        Returns
        -------
        numpy.ndarray, shape (..., 2)
            Distorted normalised coordinates.
        """
        xy = as_points("xy", xy, 2)
        x, y = xy[..., 0], xy[..., 1]
        r2 = x * x + y * y
        radial = 1.0 + r2 * (self.k1 + r2 * (self.k2 + r2 * self.k3))
        xd = x * radial + 2.0 * self.p1 * x * y + self.p2 * (r2 + 2.0 * x * x)
        yd = y * radial + self.p1 * (r2 + 2.0 * y * y) + 2.0 * self.p2 * x * y
        return np.stack([xd, yd], axis=-1)

    def undistort(self, xy_distorted: np.ndarray, iterations: int = 30) -> np.ndarray:
        """Invert :meth:`distort` by vectorised Newton iterations.

        Parameters
        ----------
        xy_distorted : array_like, shape (..., 2)
            Distorted normalised coordinates.
        iterations : int
            Maximum Newton steps; convergence is typically reached in < 6.

        Returns
        -------
        numpy.ndarray, shape (..., 2)
            Ideal normalised coordinates; NaN where Newton did not converge
            (far outside the region where the distortion is invertible) and for
            a root beyond the :func:`fold_radius` (no ray of the lens lands there).
        """
        target = as_points("xy_distorted", xy_distorted, 2)
        if not self.has_distortion:
            return target.copy()
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):  # 1e300 or inf: NaN below
            return self._undistort(target, iterations)

    def _undistort(self, target: np.ndarray, iterations: int) -> np.ndarray:
        k1, k2, k3, p1, p2 = self.k1, self.k2, self.k3, self.p1, self.p2
        xy = target.copy()
        for _ in range(iterations):
            x, y = xy[..., 0], xy[..., 1]
            r2 = x * x + y * y
            radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
            dradial = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2)  # d radial / d r2
            fx_ = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x) - target[..., 0]
            fy_ = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y - target[..., 1]
            j11 = radial + 2.0 * x * x * dradial + 2.0 * p1 * y + 6.0 * p2 * x
            j12 = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y
            j21 = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y
            j22 = radial + 2.0 * y * y * dradial + 6.0 * p1 * y + 2.0 * p2 * x
            det = j11 * j22 - j12 * j21
            dx = (j22 * fx_ - j12 * fy_) / det
            dy = (j11 * fy_ - j21 * fx_) / det
            xy = xy - np.stack([dx, dy], axis=-1)
            if np.nanmax(np.abs(np.stack([dx, dy])), initial=0.0) < 1e-12:  # ~1e-9 px
                break
        ok = np.abs(self.distort(xy) - target).max(axis=-1, initial=0.0) < 1e-9
        fold = fold_radius(k1, k2, k3)
        if fold < math.inf:  # the root on the branch beyond the fold is a ray the lens does not image
            ok &= xy[..., 0] * xy[..., 0] + xy[..., 1] * xy[..., 1] <= fold * fold
        return np.where(ok[..., None], xy, np.nan)

    # -- projection -----------------------------------------------------------------

    def project(self, points: np.ndarray) -> np.ndarray:
        """Project camera-frame points to pixels (with distortion).

        Parameters
        ----------
        points : array_like, shape (..., 3)
            Points or directions in the camera frame (x right, y down, z forward).

        Returns
        -------
        numpy.ndarray, shape (..., 2)
            Pixel coordinates ``(u, v)``; NaN for points with ``z <= 0`` and for
            points more than :attr:`max_theta` off axis (beyond the fold of the
            radial distortion, which would put them back among nearer rays).

        Examples
        --------
        >>> lens = Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480, k1=-0.3)  # folds 46.5 deg off axis
        >>> # 0.5 rad (28.6 deg): 319.5 + 500 tan(0.5) (1 - 0.3 tan^2(0.5)); 1 rad (57.3 deg): beyond the fold
        >>> rays = np.array([[np.sin(0.5), 0.0, np.cos(0.5)], [np.sin(1.0), 0.0, np.cos(1.0)]])
        >>> lens.project(rays).round(3)
        array([[568.195, 239.5  ],
               [    nan,     nan]])
        """
        p = as_points("points", points, 3)
        z = p[..., 2]
        with np.errstate(invalid="ignore", divide="ignore"):
            xy = np.where((z > 0)[..., None], p[..., :2] / z[..., None], np.nan)
        if not self.has_distortion:
            xd = xy
        else:
            xd = self.distort(xy)
            fold = fold_radius(self.k1, self.k2, self.k3)
            if fold < math.inf:
                with np.errstate(over="ignore"):
                    beyond = xy[..., 0] * xy[..., 0] + xy[..., 1] * xy[..., 1] > fold * fold
                xd[beyond] = np.nan
        uv = np.stack([self.fx * xd[..., 0] + self.cx, self.fy * xd[..., 1] + self.cy], axis=-1)
        return propagate_nan(p, uv)

    def unproject(self, pixels: np.ndarray) -> np.ndarray:
        """Unit rays (camera frame) through pixels, distortion undone.

        Parameters
        ----------
        pixels : array_like, shape (..., 2)
            Pixel coordinates ``(u, v)``.

        Returns
        -------
        numpy.ndarray, shape (..., 3)
            Unit direction vectors with ``z > 0``; all NaN where undistortion
            fails and for a NaN or infinite pixel.
        """
        uv = as_points("pixels", pixels, 2)
        xy = np.stack([(uv[..., 0] - self.cx) / self.fx, (uv[..., 1] - self.cy) / self.fy], axis=-1)
        xy = self.undistort(xy)
        return propagate_nonfinite(uv, normalize(np.concatenate([xy, np.ones_like(xy[..., :1])], axis=-1)))

    def undistort_pixels(self, pixels: np.ndarray) -> np.ndarray:
        """Map distorted pixels to the pixels an ideal (distortion-free) camera would see.

        Parameters
        ----------
        pixels : array_like, shape (..., 2)

        Returns
        -------
        numpy.ndarray, shape (..., 2)
        """
        uv = as_points("pixels", pixels, 2)
        xy = np.stack([(uv[..., 0] - self.cx) / self.fx, (uv[..., 1] - self.cy) / self.fy], axis=-1)
        xy = self.undistort(xy)
        return np.stack([self.fx * xy[..., 0] + self.cx, self.fy * xy[..., 1] + self.cy], axis=-1)

    def scaled(self, width: int, height: int) -> Pinhole:
        """The same camera for an image resized to ``width x height`` (px, positive whole numbers)."""
        width, height = whole_pixels("width", width), whole_pixels("height", height)
        sx, sy = width / self.width, height / self.height
        return Pinhole(
            fx=self.fx * sx,
            fy=self.fy * sy,
            cx=(self.cx + 0.5) * sx - 0.5,
            cy=(self.cy + 0.5) * sy - 0.5,
            width=width,
            height=height,
            k1=self.k1,
            k2=self.k2,
            p1=self.p1,
            p2=self.p2,
            k3=self.k3,
        )
