"""Pitch (and height) self-calibration from boxes of known classes (camrange's extension).

The paper leaves the pitch to an IMU or a measured blind area (section 3.1.2).
Objects of known height give a second, pose-independent distance (the size
model's angular extent barely depends on the pitch), so the pitch (and, with
enough boxes at different distances, the camera height) can be chosen to make
the two agree. For box ``i`` the residual is the log-ratio

    r_i = log(D_position_i(pitch, h) / D_size_i(pitch)) / s_i,

with ``s_i = sqrt((sd_H / H)^2 + 2 (box_px / h_px)^2)`` the relative spread
of the size estimate (which dominates that of the ratio), minimised by
``scipy.optimize.least_squares`` with the robust ``soft_l1`` loss, so that a
few wrong classes or unusual objects do not pull the fit. Boxes that touch
the image border or have no prior are left out. A POI at or above the horizon
for a trial pitch counts as a very far position estimate (depression clipped
at 1e-4 rad), which the robust loss then discounts.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from camrange.camera import Camera
from camrange.camera.pose import rotation_ground_from_camera
from camrange.distance.estimate import BORDER_TOL_PX
from camrange.distance.position import camera_rays
from camrange.distance.priors import lookup_priors
from camrange.distance.size import size_distances
from camrange.errors import CamrangeError

__all__ = ["SELFCAL_CHOICES", "SelfCal", "SelfCalResult", "estimate_pitch"]

SelfCal = Literal["none", "pitch", "pitch_height"]
#: Self-calibration choices (``--selfcal`` of ``camrange eval`` and ``camrange measure``).
SELFCAL_CHOICES: tuple[str, ...] = ("none", "pitch", "pitch_height")

_MIN_DEPRESSION = 1e-4


@dataclass(frozen=True)
class SelfCalResult:
    """The fitted pose.

    Parameters
    ----------
    pitch_deg : float
        Fitted pitch (deg, + down).
    height_m : float
        Fitted camera height (m); the input height unless ``fit_height``.
    residual_rms : float
        Root mean square of the unweighted log-ratios ``log(D_position / D_size)``
        at the solution (0.05 is about 5 % disagreement).
    n_used : int
        Boxes used in the fit.
    camera : Camera
        The input camera with the fitted pose.
    """

    pitch_deg: float
    height_m: float
    residual_rms: float
    n_used: int
    camera: Camera


def estimate_pitch(
    camera: Camera,
    xyxy: ArrayLike,
    class_names: Sequence[str],
    *,
    fit_height: bool = False,
) -> SelfCalResult:
    """Fit the camera pitch (and optionally height) to boxes of known classes.

    Parameters
    ----------
    camera : Camera
        Starting camera; its roll and yaw are kept.
    xyxy : array_like, shape (N, 4), pixels
        Boxes (Detections convention), from one frame or many frames concatenated
        (the pose must be the same).
    class_names : sequence of str, length N
        Their classes; boxes of classes without a height prior are ignored.
    fit_height : bool
        Also fit the camera height (needs boxes at several distances).

    Returns
    -------
    SelfCalResult

    Raises
    ------
    CamrangeError
        If fewer than one usable box (two with ``fit_height``) remain.

    Examples
    --------
    >>> from camrange.camera import Pinhole, Pose
    >>> cam = Camera(Pinhole(700.0, 700.0, 639.5, 359.5, 1280, 720), Pose(1.6))
    >>> # a 1.68 m person (the prior) at 10 m seen by this camera pitched 2 deg down
    >>> truth = cam.with_pose(Pose(1.6, pitch_deg=2.0))
    >>> feet, head = np.array([0.0, 10.0, -1.6]), np.array([0.0, 10.0, 0.08])
    >>> (u, v1), (_, v0) = truth.model.project(np.stack([feet, head]) @ truth.pose.rotation)
    >>> fit = estimate_pitch(cam, [[u - 20, v0 + 0.5, u + 21, v1 + 0.5]], ["person"])
    >>> round(fit.pitch_deg, 2)
    2.0
    """
    boxes = np.asarray(xyxy, dtype=np.float64).reshape(-1, 4)
    names = list(class_names)
    if len(names) != len(boxes):
        raise ValueError(f"class_names: expected {len(boxes)} names (one per box), got {len(names)}")
    mean, sd = lookup_priors(names, camera.class_heights_m)
    w, h_img = camera.width, camera.height
    x1, y1, x2, y2 = boxes.T
    with np.errstate(invalid="ignore"):
        use = (
            np.isfinite(boxes).all(axis=1)
            & np.isfinite(mean)
            & (x2 > x1)
            & (y2 > y1)
            & (x1 > BORDER_TOL_PX)
            & (y1 > BORDER_TOL_PX)
            & (x2 < w - BORDER_TOL_PX)
            & (y2 < h_img - BORDER_TOL_PX)
        )
    need = 2 if fit_height else 1
    if int(use.sum()) < need:
        raise CamrangeError(
            f"self-calibration needs at least {need} whole box(es) of classes with a height prior, "
            f"got {int(use.sum())}"
        )
    x1, y1, x2, y2 = boxes[use].T
    mean, sd = mean[use], sd[use]
    u = (x1 + x2) / 2.0 - 0.5
    top = np.stack([u, y1 - 0.5], -1)
    bottom = np.stack([u, y2 - 0.5], -1)
    rays_bottom = camera_rays(camera, bottom)  # the POI (bottom centre), unprojected once
    box_px = max(camera.uncertainty.box_px, 1e-3)
    h_px = y2 - y1
    spread = np.sqrt((sd / mean) ** 2 + 2.0 * (box_px / h_px) ** 2)
    pose = camera.pose

    def log_ratio(params: np.ndarray) -> np.ndarray:
        pitch = params[0]
        height = math.exp(params[1]) if fit_height else pose.height_m
        rot = rotation_ground_from_camera(pitch, pose.roll, pose.yaw)
        # the engine's own size model (angular extent with the leaning-axis correction)
        d_size = size_distances(camera, top, bottom, mean, "exact", rotation=rot)
        g = rays_bottom @ rot.T
        tan_depression = np.maximum(-g[..., 2] / np.hypot(g[..., 0], g[..., 1]), _MIN_DEPRESSION)
        d_pos = height / tan_depression
        with np.errstate(invalid="ignore"):
            r = np.log(d_pos / d_size)
        return np.where(np.isfinite(r), r, 0.0)

    def residuals(params: np.ndarray) -> np.ndarray:
        return log_ratio(params) / spread

    x0 = [pose.pitch] + ([math.log(pose.height_m)] if fit_height else [])
    lim = math.radians(89.0)
    lower = [-lim] + ([math.log(0.05)] if fit_height else [])
    upper = [lim] + ([math.log(100.0)] if fit_height else [])
    from scipy.optimize import least_squares  # lazy, as in effective_range

    fit = least_squares(residuals, x0, bounds=(lower, upper), loss="soft_l1", f_scale=1.0, x_scale="jac")
    pitch_deg = math.degrees(float(fit.x[0]))
    height = math.exp(float(fit.x[1])) if fit_height else pose.height_m
    rms = float(np.sqrt(np.mean(log_ratio(fit.x) ** 2)))
    fitted = camera.with_pose(pose.replace(pitch_deg=pitch_deg, height_m=height))
    return SelfCalResult(pitch_deg, height, rms, int(use.sum()), fitted)
