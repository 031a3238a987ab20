"""Size-based distance: an object of known real height ``H`` seen ``h_px`` pixels tall.

``"paper"``
    Eq. 11 of the navigation-aid paper: ``D = f * H / h_px`` with ``f`` the
    vertical focal length (px). Exact only for a level, distortion-free pinhole
    camera and an object on the optical axis (and then ``D`` is the depth along
    the axis).

``"exact"`` (camrange's extension)
    The object is a vertical segment of height ``H`` at horizontal distance
    ``D``. Its bottom pixel (box centre column) and the pixel of the box's top
    row that lies in the same vertical plane (a vertical object leans in the
    image of a pitched or distorted camera) are unprojected, the rays turned
    into the ground frame with the camera pose, and their elevation angles
    ``e_top`` and ``e_bottom`` measured from the horizontal:
    ``H = D * (tan(e_top) - tan(e_bottom))``, so ``D = H / (tan e_top - tan e_bottom)``.
    This needs no ground contact and no camera height, handles a pitched,
    rolled or distorted (fisheye) camera, and gives the horizontal range, not
    the depth, off the image centre. For a level pinhole camera on the
    principal column it reduces to eq. 11 exactly.

The relative error of both is ``sqrt((sd_H / H)^2 + 2 (box_px / h_px)^2)``
(class spread; two box edges each with ``box_px`` error), see
:mod:`camrange.distance.fused`.
"""

from __future__ import annotations

import numpy as np

from camrange.camera import Camera
from camrange.camera._math import stack_last
from camrange.camera.pose import rotation_ground_from_camera
from camrange.distance.position import camera_rays

__all__ = ["size_distances"]


def size_distances(
    camera: Camera,
    top_uv: np.ndarray,
    bottom_uv: np.ndarray,
    height_m: np.ndarray,
    model: str = "exact",
    *,
    rotation: np.ndarray | None = None,
) -> np.ndarray:
    """Horizontal distance (m) of objects of real height *height_m* from their top and bottom pixels.

    Parameters
    ----------
    camera : Camera
    top_uv, bottom_uv : numpy.ndarray, shape (N, 2)
        Pixel-centre coordinates of the top and bottom of the object (same column).
    height_m : numpy.ndarray, shape (N,)
        Real height of each object (m); NaN for an unknown class gives NaN.
    model : {"exact", "paper"}
    rotation : numpy.ndarray, shape (3, 3), optional
        Camera-to-ground rotation to use instead of the camera pose's.

    Returns
    -------
    numpy.ndarray, shape (N,)
        Distance (m); NaN where the top is not above the bottom or a ray is undefined.

    Examples
    --------
    >>> from camrange.camera import Pinhole, Pose
    >>> cam = Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(1.5))
    >>> size_distances(cam, np.array([[319.5, 200.0]]), np.array([[319.5, 300.0]]),
    ...                np.array([1.7])).round(6).tolist()  # 500 * 1.7 / 100
    [8.5]
    """
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        if model == "paper":
            h_px = bottom_uv[..., 1] - top_uv[..., 1]
            out = np.where(h_px > 0, camera.model.fy * height_m / h_px, np.nan)
            return np.asarray(out, dtype=np.float64)
        rot = camera.pose.rotation if rotation is None else rotation
        g_top, g_bottom = _axis_rays(camera, top_uv, bottom_uv, rot)
        span = _tan_elevation(g_top) - _tan_elevation(g_bottom)
        out = np.where(span > 0, height_m / span, np.nan)
    return np.asarray(out, dtype=np.float64)


def _axis_rays_pinhole(
    model, top_uv: np.ndarray, bottom_uv: np.ndarray, rot: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Closed form of :func:`_axis_rays` for a distortion-free pinhole camera.

    Vertical lines are straight and meet at the vanishing point of the vertical,
    ``(vx, vy, vz) = R^T e_z`` in normalised homogeneous coordinates. The line from
    the bottom ``(x_b, y_b)`` towards it reaches the top row ``y_t`` at
    ``x_t = x_b (1 - k vz) + k vx`` with ``k = (y_t - y_b) / (vy - vz y_b)``; with
    ``x_b + x_t = 2 x_mid``: ``x_b = (2 x_mid - k vx) / (2 - k vz)``.
    """
    vx, vy, vz = rot[2]  # R^T e_z: the vertical in the camera frame
    x_mid = (top_uv[..., 0] - model.cx) / model.fx
    y_t = (top_uv[..., 1] - model.cy) / model.fy
    y_b = (bottom_uv[..., 1] - model.cy) / model.fy
    with np.errstate(invalid="ignore", divide="ignore"):
        k = (y_t - y_b) / (vy - vz * y_b)
        x_b = (2.0 * x_mid - k * vx) / (2.0 - k * vz)
    x_t = 2.0 * x_mid - x_b
    g_t = stack_last(x_t, y_t, 1.0) @ rot.T
    g_b = stack_last(x_b, y_b, 1.0) @ rot.T
    return g_t, g_b  # unnormalised: only ratios of components are used


def _tan_elevation(g: np.ndarray) -> np.ndarray:
    return g[..., 2] / np.hypot(g[..., 0], g[..., 1])


def _columns_are_vertical(camera: Camera, rot: np.ndarray) -> bool:
    """Whether image columns are vertical lines (level camera without distortion)."""
    from camrange.camera import FovLinear, Pinhole

    level = bool(np.abs(rot - rotation_ground_from_camera(0.0, 0.0)).max() <= 1e-15)
    model = camera.model
    straight = isinstance(model, FovLinear) or (isinstance(model, Pinhole) and not model.has_distortion)
    return level and straight


def _axis_rays(
    camera: Camera, top_uv: np.ndarray, bottom_uv: np.ndarray, rot: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Ground-frame rays of the top and bottom of a vertical object centred on the box column.

    A vertical object leans in the image of a pitched, rolled or distorted camera,
    so its top is not straight above its bottom. The columns ``u_t`` (top row) and
    ``u_b`` (bottom row) are solved so that both rays lie in one vertical plane and
    ``(u_t + u_b) / 2`` is the box's centre column (:func:`_axis_rays_newton`). A level
    camera without distortion (vertical lines are columns) needs nothing, a
    distortion-free pinhole has a closed form (:func:`_axis_rays_pinhole`).
    """
    from camrange.camera import Pinhole

    model = camera.model
    if _columns_are_vertical(camera, rot):
        return camera_rays(camera, top_uv) @ rot.T, camera_rays(camera, bottom_uv) @ rot.T
    if isinstance(model, Pinhole) and not model.has_distortion:
        return _axis_rays_pinhole(model, top_uv, bottom_uv, rot)
    return _axis_rays_newton(model, top_uv, bottom_uv, rot)


def _direction(azimuth: np.ndarray, elevation: np.ndarray) -> np.ndarray:
    """Ground-frame unit vectors (x right, y forward, z up) from azimuth (+ right) and elevation."""
    c = np.cos(elevation)
    return np.stack([c * np.sin(azimuth), c * np.cos(azimuth), np.sin(elevation)], axis=-1)


def _axis_rays_newton(
    model, top_uv: np.ndarray, bottom_uv: np.ndarray, rot: np.ndarray, iterations: int = 3
) -> tuple[np.ndarray, np.ndarray]:
    """Any camera model: Newton on (azimuth, top elevation, bottom elevation) with projections only.

    Unknowns: the azimuth ``phi`` of the vertical plane and the elevations of the top
    and bottom rays in it; equations: the top ray projects onto row ``v_t``, the
    bottom ray onto ``v_b``, and their columns average ``u_mid``. The start is the
    unprojection of the two box-centre pixels; the Jacobian is a forward difference
    of :meth:`project` (cheap for every model, unlike a distorted unprojection).
    """
    u_mid = top_uv[..., 0]
    v_t, v_b = top_uv[..., 1], bottom_uv[..., 1]
    g_t = model.unproject(top_uv) @ rot.T
    g_b = model.unproject(bottom_uv) @ rot.T
    phi = np.arctan2(g_b[..., 0], g_b[..., 1])
    e_t = np.arctan2(g_t[..., 2], np.hypot(g_t[..., 0], g_t[..., 1]))
    e_b = np.arctan2(g_b[..., 2], np.hypot(g_b[..., 0], g_b[..., 1]))
    eps = 1e-6

    def pix(az: np.ndarray, el: np.ndarray) -> np.ndarray:
        return model.project(_direction(az, el) @ rot)  # ground -> camera frame: R^T d

    for _ in range(iterations):
        p_t, p_b = pix(phi, e_t), pix(phi, e_b)
        f = np.stack([p_t[..., 1] - v_t, p_b[..., 1] - v_b, (p_t[..., 0] + p_b[..., 0]) / 2.0 - u_mid], -1)
        dt_phi, dt_e = (pix(phi + eps, e_t) - p_t) / eps, (pix(phi, e_t + eps) - p_t) / eps
        db_phi, db_e = (pix(phi + eps, e_b) - p_b) / eps, (pix(phi, e_b + eps) - p_b) / eps
        # J = [[a1, b1, 0], [a2, 0, c2], [a3, b3, c3]] (rows: v_t, v_b, u_mid; columns: phi, e_t, e_b),
        # solved by elimination: e_t and e_b from the first two rows, phi from the third
        a1, b1 = dt_phi[..., 1], dt_e[..., 1]
        a2, c2 = db_phi[..., 1], db_e[..., 1]
        a3 = (dt_phi[..., 0] + db_phi[..., 0]) / 2.0
        b3, c3 = dt_e[..., 0] / 2.0, db_e[..., 0] / 2.0
        d_phi = (f[..., 2] - b3 * f[..., 0] / b1 - c3 * f[..., 1] / c2) / (a3 - b3 * a1 / b1 - c3 * a2 / c2)
        step = np.stack([d_phi, (f[..., 0] - a1 * d_phi) / b1, (f[..., 1] - a2 * d_phi) / c2], axis=-1)
        step = np.where(np.isfinite(step), step, 0.0)
        phi, e_t, e_b = phi - step[..., 0], e_t - step[..., 1], e_b - step[..., 2]
    return _direction(phi, e_t), _direction(phi, e_b)
