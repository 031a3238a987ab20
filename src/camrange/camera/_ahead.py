"""The ground straight ahead of a camera (along its heading): where the image sees it.

The paper's analysis (blind area, effective range) follows the ground line
straight ahead of the camera. A camera that is not rolled sees it on its
principal column; a rolled one sees it turned with the image. These helpers
find that line's pixels and the part of it in view; :meth:`Camera.blind_area_m
<camrange.camera.Camera.blind_area_m>` and :mod:`camrange.distance.effective_range`
both measure on it, so the blind area is the effective range's nearest ground.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from camrange.camera.base import Camera

__all__ = ["IN_VIEW_SLACK_PX", "ahead_in_view", "ahead_pixels", "ground_distance_m"]

#: Depression angles (rad) scanned for the part of the ground line straight ahead in view:
#: 32 towards the horizon (1e-8 rad is 150,000 km at 1.5 m) and 1024 down to the nadir.
_VIEW_DEPRESSIONS = np.concatenate(
    [np.geomspace(1e-8, 1e-2, 32, endpoint=False), np.linspace(1e-2, math.pi / 2.0, 1024)]
)
#: A pixel this far outside the window (px) still counts as in view (rounding).
IN_VIEW_SLACK_PX = 1e-6


def ahead_pixels(camera: Camera, depression: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pixels of the ground straight ahead seen *depression* rad below the horizon, and how far in view.

    "Straight ahead" is the camera's heading on the ground (``yaw_deg``; the
    principal column of a camera that is not rolled).

    Parameters
    ----------
    camera : Camera
    depression : numpy.ndarray, shape (...)
        Angles below the horizon (rad), in ``(0, pi/2]``.

    Returns
    -------
    uv : numpy.ndarray, shape (..., 2)
        Pixels (px).
    margin : numpy.ndarray, shape (...)
        How far (px) inside the window ``u`` in ``[-0.5, width - 0.5]``, ``v`` in
        ``[-0.5, height - 1]`` (the last row's centre, where the blind area is
        measured): negative outside, ``-1`` where the model cannot project the
        ray. The columns are widened to the principal column if it lies outside
        the image (a crop): a camera that is not rolled is measured on it, as the
        paper does.
    """
    yaw = camera.pose.yaw
    c = np.cos(depression)
    rays = np.stack([c * math.sin(yaw), c * math.cos(yaw), -np.sin(depression)], axis=-1)
    uv = camera.model.project(rays @ camera.pose.rotation)  # ground -> camera frame: R^T p
    u, v = uv[..., 0], uv[..., 1]
    cx = float(getattr(camera.model, "cx", (camera.width - 1) / 2.0))
    left, right = min(-0.5, cx), max(camera.width - 0.5, cx)
    margin = np.minimum(np.minimum(u - left, right - u), np.minimum(v + 0.5, camera.height - 1.0 - v))
    return uv, np.where(np.isfinite(margin), margin, -1.0)


def ground_distance_m(camera: Camera, depression: np.ndarray | float) -> np.ndarray:
    """Ground distance (m) of the point seen *depression* rad below the horizon (0 at the nadir)."""
    dep = np.asarray(depression, dtype=np.float64)
    with np.errstate(divide="ignore"):
        return np.where(dep >= math.pi / 2.0, 0.0, camera.pose.height_m / np.tan(dep))


def ahead_in_view(camera: Camera, far: bool = True) -> tuple[float, float] | None:
    """Depressions (rad) of the farthest and the nearest ground straight ahead in view, or None.

    Parameters
    ----------
    camera : Camera
    far : bool
        Refine the farthest edge too; ``False`` returns the coarse sample there
        (for callers that need only the nearest ground, the blind area).

    Returns
    -------
    (far_rad, near_rad) or None
        ``near_rad`` is ``pi/2`` when the camera sees the ground straight below
        it; None when no ground straight ahead is in view.
    """
    # and the depressions the principal column sees: a telephoto lens's few tenths of a degree
    # can fall between two of the fixed ones (the optical axis is on the line ahead)
    cx = float(getattr(camera.model, "cx", (camera.width - 1) / 2.0))
    rows = np.linspace(-0.5, camera.height - 1.0, 65)
    seen = -camera.rays_ground(np.stack([np.full_like(rows, cx), rows], axis=-1))[..., 2]
    with np.errstate(invalid="ignore"):
        seen = np.arcsin(seen[(seen > 0) & (seen <= 1.0)])
    deps = np.unique(np.concatenate([_VIEW_DEPRESSIONS, seen]))
    inside = ahead_pixels(camera, deps)[1] >= -IN_VIEW_SLACK_PX
    if not inside.any():
        return None
    first = int(np.argmax(inside))
    last = len(deps) - 1 - int(np.argmax(inside[::-1]))

    def edge(i_in: int, i_out: int) -> float:
        from scipy.optimize import brentq  # lazy: scipy.optimize costs 0.3 s of CLI start-up

        # the root of margin + 1e-9 px: the margin is 0 all along a line on the window's edge
        # (a principal point on the image border), and brentq would stop anywhere on it
        def inside_by(d: float) -> float:
            return float(ahead_pixels(camera, np.array(d))[1]) + 1e-9

        lo, hi = sorted((deps[i_in], deps[i_out]))
        try:
            return float(brentq(inside_by, lo, hi, xtol=1e-15))
        except ValueError:  # the sample inside is within the slack of the edge: it is the edge
            return float(deps[i_in])

    far_rad = deps[first] if first == 0 or not far else edge(first, first - 1)
    near_rad = deps[last] if last == len(deps) - 1 else edge(last, last + 1)
    return float(far_rad), float(near_rad)
