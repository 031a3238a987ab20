"""Position-based (ground-plane) distance: the paper's FOV-linear form and the exact form.

A point of interest (POI) on the bottom edge of a box is assumed to touch flat
ground. Two models map its pixel to a ground point ``(lateral_m, forward_m)``
(ground frame: x right, y forward, z up, origin below the camera):

``"paper"``
    Eq. 4-6 of the navigation-aid paper (shared/papers/nfd-monocular-distance.txt)
    with the pitch of eq. 7-10: the viewing angle is proportional to the pixel
    offset, ``a_v = (v - cy) * k_v`` below the optical axis and
    ``a_u = (u - cx) * k_u`` to its right; with ``beta = 90 deg - alpha - delta``
    eq. 4 reads ``forward = h * tan(beta + 2 alpha (n-1-v)/(n-1)) = h / tan(delta + a_v)``
    and eq. 5 ``lateral = forward * tan(a_u)``. For a :class:`~camrange.camera.FovLinear`
    camera ``k`` and the centre are its own (``2 alpha / (n - 1)`` per pixel, the
    paper's convention); for any other model the angular scale is the model's
    field of view over its size in pixels (``field_of_view_deg / width``, as
    the paper's edge-marker calibration of section 4.1 would measure it) about
    its principal point. Roll is ignored (the paper has none).

``"exact"``
    Undistort the pixel, turn its ray into the ground frame with the full pose
    (pitch, roll, yaw) and intersect it with the ground at the camera height
    (:meth:`camrange.camera.Camera.ground_point`). Exact for any camera model.

Both return NaN where the ray does not meet the ground ahead (at or above the
horizon); the caller turns that into the ``"beyond_horizon"`` status.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Literal

import numpy as np

from camrange.camera import Camera, FovLinear, Pinhole, field_of_view_deg
from camrange.camera._math import stack_last
from camrange.camera.pose import rotation_ground_from_camera

__all__ = ["POSITION_MODELS", "PositionModel", "camera_rays", "ground_points", "linear_angles"]

PositionModel = Literal["exact", "paper"]

_TINY = 1e-12


def linear_angles(camera: Camera, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray, float, float]:
    """FOV-linear viewing angles of pixels (the paper's eq. 4-5 reading of any camera).

    Parameters
    ----------
    camera : Camera
    uv : numpy.ndarray, shape (..., 2)
        Pixel-centre coordinates (camera-model convention).

    Returns
    -------
    a_u, a_v : numpy.ndarray, shape (...)
        Angles (rad) right of and below the optical axis.
    k_u, k_v : float
        Radians per pixel horizontally and vertically.
    """
    model = camera.model
    if isinstance(model, FovLinear):
        k_u, k_v = 1.0 / model.fx, 1.0 / model.fy
        cx, cy = model.cx, model.cy
    else:
        h_fov, v_fov = field_of_view_deg(model)
        k_u = math.radians(h_fov) / model.width
        k_v = math.radians(v_fov) / model.height
        cx = float(getattr(model, "cx", (model.width - 1) / 2.0))
        cy = float(getattr(model, "cy", (model.height - 1) / 2.0))
    return (uv[..., 0] - cx) * k_u, (uv[..., 1] - cy) * k_v, k_u, k_v


def camera_rays(camera: Camera, uv: np.ndarray) -> np.ndarray:
    """Camera-frame rays through pixels, (..., 3); not normalised for a distortion-free pinhole.

    The ground intersection and the elevation angles only use ratios of ray
    components, so the pinhole's ``((u - cx)/fx, (v - cy)/fy, 1)`` serves as is.
    """
    model = camera.model
    if isinstance(model, Pinhole) and not model.has_distortion:
        return stack_last((uv[..., 0] - model.cx) / model.fx, (uv[..., 1] - model.cy) / model.fy, 1.0)
    return model.unproject(uv)


def _paper(camera: Camera, uv: np.ndarray, pitch: float, height_m: float) -> np.ndarray:
    a_u, a_v, _, _ = linear_angles(camera, uv)
    depression = pitch + a_v
    with np.errstate(invalid="ignore", divide="ignore"):
        ok = (depression > _TINY) & (depression < math.pi / 2) & (np.abs(a_u) < math.pi / 2)
        forward = np.where(ok, height_m / np.tan(depression), np.nan)
        lateral = forward * np.tan(a_u)
    return np.stack([lateral, forward], axis=-1)


def _exact_from_rays(rays_cam: np.ndarray, rotation: np.ndarray, height_m: float) -> np.ndarray:
    d = rays_cam @ rotation.T
    down = -d[..., 2]
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(down > _TINY, height_m / down, np.nan)
    return np.stack([t * d[..., 0], t * d[..., 1]], axis=-1)


def ground_points(
    camera: Camera,
    uv: np.ndarray,
    model: PositionModel = "exact",
    *,
    pitch_deg: float | None = None,
    height_m: float | None = None,
    rays_cam: np.ndarray | None = None,
) -> np.ndarray:
    """Ground point of pixels under a position model.

    Parameters
    ----------
    camera : Camera
    uv : numpy.ndarray, shape (..., 2)
        Pixel-centre coordinates (the camera model's convention, not box edges).
    model : {"exact", "paper"}
    pitch_deg, height_m : float, optional
        Override the camera pose (used by error propagation and self-calibration).
    rays_cam : numpy.ndarray, shape (..., 3), optional
        Precomputed ``camera.model.unproject(uv)`` (exact model only).

    Returns
    -------
    numpy.ndarray, shape (..., 2)
        ``(lateral_m, forward_m)``, NaN where the ray meets no ground ahead.

    Examples
    --------
    >>> from camrange.camera import Pinhole, Pose
    >>> cam = Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(1.5))
    >>> ground_points(cam, np.array([319.5, 289.5])).tolist()  # 1.5 m * 500 px / 50 px
    [0.0, 15.0]
    """
    pose = camera.pose
    pitch = math.radians(pose.pitch_deg if pitch_deg is None else pitch_deg)
    h = pose.height_m if height_m is None else height_m
    if model not in POSITION_MODELS:
        raise ValueError(f"position_model must be one of {', '.join(POSITION_MODELS)}, got {model!r}")
    if model == "exact" and rays_cam is not None:
        rotation = rotation_ground_from_camera(pitch, pose.roll, pose.yaw)
        return _exact_from_rays(rays_cam, rotation, h)
    return POSITION_MODELS[model](camera, uv, pitch, h)


def _exact(camera: Camera, uv: np.ndarray, pitch: float, height_m: float) -> np.ndarray:
    rotation = rotation_ground_from_camera(pitch, camera.pose.roll, camera.pose.yaw)
    return _exact_from_rays(camera_rays(camera, uv), rotation, height_m)


#: Position models by name (the ``position_model`` argument and ``--position-model`` choices):
#: ``fn(camera, uv (..., 2) pixel centres, pitch_rad, height_m) -> (..., 2) (lateral_m, forward_m)``.
POSITION_MODELS: dict[str, Callable[[Camera, np.ndarray, float, float], np.ndarray]] = {
    "exact": _exact,
    "paper": _paper,
}
