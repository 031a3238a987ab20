"""The distance engine: position, size and fused estimates for a batch of boxes.

Error model (one sigma per box; all terms independent, combined in quadrature)
-----------------------------------------------------------------------------
Position (ground plane), ``D_p(v, h, delta)``:

* box edge: the bottom row ``v`` moved by ``+-box_px`` (``camera.uncertainty.box_px``),
  ``s_v = |D_p(v - box_px) - D_p(v + box_px)| / 2`` (a finite difference, like the
  paper's 1-pixel analysis eq. 14-15, so the growth with ``tan`` is kept);
* camera height: ``s_h = D_p * sigma_h / h`` (``D_p`` is proportional to ``h``);
* pitch: ``s_delta = |D_p(delta - sigma_delta) - D_p(delta + sigma_delta)| / 2``;
* ground slope (camrange's flat-ground term): the ground under a distant object is
  rarely the plane under the camera (road grade and its changes, cross-fall, kerbs,
  the vehicle's or walker's own pitching). A ground inclined by ``s`` between the
  camera and the object raises the contact point by ``D tan(s)``, and ``D_p`` is
  proportional to the camera's height above it, so ``s_g = D_p^2 tan(s) / h``, with
  ``s`` = ``camera.uncertainty.ground_slope_deg``, by default
  :data:`~camrange.camera.pose.GROUND_SLOPE_DEG` = 1.5 deg one sigma (a 2.6 % grade: vehicle pitch
  under braking or acceleration up to about 1 deg plus grade changes of a few
  percent). It grows with ``D^2`` like the pixel term and makes far objects lean on
  size (on the KITTI frames of shared/data it halves the fused error). A camera on
  known-flat ground (an indoor floor, a test track, a rendered scene) sets it to 0
  in its camera file.

A shift that moves the point past the horizon makes that sigma ``inf``.

Size, ``D_s = H / (tan e_top - tan e_bottom)`` (or eq. 11): relative sigma
``sqrt((sd_H / H)^2 + 2 (box_px / h_px)^2)``, the class spread and the two box edges.

Truncated boxes (an edge within one pixel of the image border, status
``"touches_border"``): the visible box is smaller than the object. A cut top or
bottom makes the size estimate an upper bound, so its sigma is multiplied by
:data:`BORDER_SIGMA_FACTOR` (10); a cut left or right side leaves the height, and
so the size estimate, intact (:data:`SIDE_SIGMA_FACTOR` = 1; on KITTI the size
estimate of side-cut cars is as good as that of whole ones). A cut bottom also
multiplies the position sigma by 10: the ground contact is below the image, so
both estimates are upper bounds of the true distance, and so is the ``distance_m``
of such a box.

Fusion (camrange's extension; neither paper combines the models): the
inverse-variance mean ``D = (D_p/s_p^2 + D_s/s_s^2) / (1/s_p^2 + 1/s_s^2)`` with
``s = (1/s_p^2 + 1/s_s^2)^-1/2``, which leans on position near the camera (small
``s_v``) and on size far away (``s_v`` grows with ``D^2``, ``s_s`` with ``D``). The
consistency ``chi = |D_p - D_s| / sqrt(s_p^2 + s_s^2)`` is checked:

* ``1 < chi <= 3``: the mean is kept and its sigma multiplied by ``chi`` (the
  Birge ratio, as the Particle Data Group scales inconsistent averages);
* ``chi > 3`` (outlier guard): the two disagree beyond their errors, so one model's
  assumption is broken (an object not on the ground, an unusual size, a wrong
  class). The estimate with the smaller sigma is reported alone, with sigma
  ``hypot(s_min, |D_p - D_s| / 2)``; no extra status is raised.

Each sigma is evaluated at the fused distance rather than at its own estimate
(:func:`fuse_at_estimate`, a fixed-point iteration): a position estimate that is too
short because the ground falls away would otherwise carry a sigma that is too small
(it grows like ``D^2``) and pull the result. On the KITTI frames of shared/data this
takes the fused AbsRel of the visible objects from 0.064 to 0.058.

Where only one estimate exists (unknown class, beyond the horizon) it is used. A sigma
of 0 (a model whose uncertainties are all set to 0, such as a class prior with
``sd_m = 0`` and ``box_px = 0``) takes all the weight; two of them give their mean
with sigma ``|D_p - D_s| / 2`` (:func:`fuse`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from camrange.camera import Camera, Pinhole
from camrange.camera._math import stack_last
from camrange.camera.pose import rotation_ground_from_camera
from camrange.distance import _small
from camrange.distance.effective_range import camera_effective_range_m
from camrange.distance.position import PositionModel, camera_rays, linear_angles
from camrange.distance.priors import class_name_list, lookup_priors
from camrange.distance.result import STATUS, DistanceResult
from camrange.distance.size import size_distances
from camrange.distance.tilt import object_rows
from camrange.errors import check_shape, is_real_number

__all__ = [
    "BORDER_SIGMA_FACTOR",
    "BOX_REACH_IMAGES",
    "DISTANCE_METHODS",
    "OUTLIER_CHI",
    "DistanceMethod",
    "Poi",
    "estimate_distances",
    "fuse",
    "fuse_at_estimate",
]

DistanceMethod = Literal["position", "size", "fused"]
Poi = Literal["bottom_center", "nearest_corner"]

#: Sigma multiplier for an estimate whose decisive box edge is cut by the image border.
BORDER_SIGMA_FACTOR = 10.0
#: Sigma multiplier of the size estimate for a box cut at its left or right side.
SIDE_SIGMA_FACTOR = 1.0
#: Disagreement (in combined sigmas) above which fusion keeps only the surer estimate.
OUTLIER_CHI = 3.0
#: An edge this close (px) to the image border counts as touching it.
BORDER_TOL_PX = 1.0
#: How far beyond the image border a box's edge may reach, in image widths (heights) left
#: and right (above and below), before the box is ``"invalid_box"``: an unclipped box of a
#: near, wide object reaches one image size out (a car alongside, seen in part), while
#: 1e300 made a distance of 0 m.
BOX_REACH_IMAGES = 10.0

_POIS = ("bottom_center", "nearest_corner")


def _position_weight(s_p: np.ndarray, s_s: np.ndarray) -> np.ndarray:
    """The inverse-variance weight of the position estimate, ``1 / (1 + (s_p / s_s)^2)``.

    ``s_s^2 / (s_p^2 + s_s^2)`` written as one ratio, so that a zero sigma (or one
    whose ``1 / s^2`` overflows) takes all the weight instead of giving ``inf / inf``.
    """
    ratio = s_p / s_s
    return 1.0 / (1.0 + ratio * ratio)


def fuse(d_p: np.ndarray, s_p: np.ndarray, d_s: np.ndarray, s_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inverse-variance fusion with the Birge scaling and outlier guard (module docs).

    A sigma of 0 (an exact estimate: every uncertainty of its model set to 0) takes
    all the weight, the limit of the inverse-variance mean: the fused distance is
    that estimate with sigma 0, or with ``|D_p - D_s| / 2`` where the other estimate
    lies beyond :data:`OUTLIER_CHI` of its own sigma (the outlier guard at
    ``s_min = 0``). Two exact estimates give their mean with sigma ``|D_p - D_s| / 2``:
    0 where they agree, and where they do not, a spread that covers both rather than
    a certainty that neither alone supports (the limit of two vanishing sigmas depends
    on their ratio, so it picks no side).

    Parameters
    ----------
    d_p, s_p, d_s, s_s : numpy.ndarray, shape (N,)
        Position and size estimates and their sigmas (m); NaN estimates, and NaN or
        negative sigmas, are missing.

    Returns
    -------
    distance_m, sigma_m : numpy.ndarray, shape (N,)

    Examples
    --------
    >>> d, s = fuse(np.array([10.0]), np.array([1.0]), np.array([12.0]), np.array([1.0]))
    >>> round(float(d[0]), 3), round(float(s[0]), 3)  # chi = 1.414: sigma scaled
    (11.0, 1.0)
    >>> fuse(np.array([10.0]), np.array([1.0]), np.array([12.0]), np.array([0.0]))  # exact size estimate
    (array([12.]), array([0.]))
    """
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        has_p = np.isfinite(d_p) & (s_p >= 0)
        has_s = np.isfinite(d_s) & (s_s >= 0)
        sp = np.where(has_p, s_p, np.inf)  # a missing estimate is an infinitely uncertain one
        ss = np.where(has_s, s_s, np.inf)
        a = _position_weight(sp, ss)
        mean = a * np.where(has_p, d_p, 0.0) + (1.0 - a) * np.where(has_s, d_s, 0.0)
        s_lo, s_hi = np.minimum(sp, ss), np.maximum(sp, ss)
        q = s_lo / s_hi
        sigma = s_lo / np.sqrt(1.0 + q * q)  # (1/s_p^2 + 1/s_s^2)^-1/2
        both = has_p & has_s & np.isfinite(sp) & np.isfinite(ss)
        diff = np.abs(d_p - d_s)
        chi = np.where(both, diff / np.hypot(sp, ss), 0.0)
        sigma = np.where(chi > 1.0, sigma * chi, sigma)
        outlier = chi > OUTLIER_CHI
        pick_p = sp <= ss
        d_out = np.where(outlier, np.where(pick_p, d_p, d_s), mean)
        s_out = np.where(outlier, np.hypot(s_lo, diff / 2.0), sigma)
        # a single estimate (the other missing, or infinitely uncertain)
        only_p = has_p & ~has_s
        only_s = has_s & ~has_p
        d_out = np.where(only_p, d_p, np.where(only_s, d_s, d_out))
        s_out = np.where(only_p, s_p, np.where(only_s, s_s, s_out))
        none = ~has_p & ~has_s
        # both exact: their mean, with a sigma that covers both
        both_zero = has_p & has_s & (sp == 0) & (ss == 0)
        d_out = np.where(both_zero, 0.5 * d_p + 0.5 * d_s, d_out)
        s_out = np.where(both_zero, diff / 2.0, s_out)
        # both present but both sigmas infinite: keep the size estimate (no horizon issue)
        both_inf = has_p & has_s & np.isinf(sp) & np.isinf(ss)
        d_out = np.where(both_inf, d_s, np.where(none, np.where(np.isfinite(d_p), d_p, d_s), d_out))
        s_out = np.where(both_inf | none, np.inf, s_out)
        s_out = np.where(np.isfinite(d_out), s_out, np.nan)
    return d_out, s_out


def _distorted_pinhole_rays(
    model: Pinhole, uv: np.ndarray, dv: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rays through pixels and through the pixels ``dv`` rows above and below, one undistortion.

    The shifted rows are mapped through the inverse of the distortion's Jacobian at
    the undistorted point (a forward-difference Jacobian of :meth:`Pinhole.distort`)
    instead of two more Newton undistortions; over one pixel the difference is
    far below the pixel error it propagates.
    """
    xd = np.stack([(uv[..., 0] - model.cx) / model.fx, (uv[..., 1] - model.cy) / model.fy], axis=-1)
    xy = model.undistort(xd)
    eps = 1e-7
    d0 = model.distort(xy)
    jx = (model.distort(xy + np.array([eps, 0.0])) - d0) / eps
    jy = (model.distort(xy + np.array([0.0, eps])) - d0) / eps
    t = dv / model.fy
    with np.errstate(invalid="ignore", divide="ignore"):
        det = jx[..., 0] * jy[..., 1] - jy[..., 0] * jx[..., 1]
        step = np.stack([-jy[..., 0] * t / det, jx[..., 0] * t / det], axis=-1)
    ones = np.ones((*xy.shape[:-1], 1))
    return (
        np.concatenate([xy, ones], axis=-1),
        np.concatenate([xy - step, ones], axis=-1),
        np.concatenate([xy + step, ones], axis=-1),
    )


#: Re-evaluations of the sigmas at the fused distance (see :func:`fuse_at_estimate`).
FUSE_ITERATIONS = 3


def fuse_at_estimate(
    d_p: np.ndarray, s_p: np.ndarray, d_s: np.ndarray, s_s: np.ndarray, iterations: int | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`fuse` with each model's sigma evaluated at the fused distance, not at its own estimate.

    The position sigma grows like ``D^2`` and the size sigma like ``D``; evaluated at a
    position estimate that is too short (ground lower than assumed), the position sigma
    is too small and the wrong estimate gets too much weight. So the sigmas are
    rescaled to the current fused distance ``D*`` (``s_p (D*/D_p)^2``, ``s_s D*/D_s``) and
    the fusion repeated :data:`FUSE_ITERATIONS` times (a fixed-point iteration).
    """
    n_iter = FUSE_ITERATIONS if iterations is None else iterations
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        finite = np.isfinite(d_p) & np.isfinite(d_s) & np.isfinite(s_p) & np.isfinite(s_s)
        both = finite & (s_p > 0) & (s_s > 0)
        if n_iter <= 0 or not both.any():
            return fuse(d_p, s_p, d_s, s_s)
        # the iteration needs only the weighted mean; the full fusion (Birge scaling,
        # outlier guard) runs once at the end on the rescaled sigmas
        a = _position_weight(s_p, s_s)
        ref = a * d_p + (1.0 - a) * d_s
        for _ in range(n_iter):
            a = _position_weight(s_p * (ref / d_p) ** 2, s_s * (ref / d_s))
            ref = a * d_p + (1.0 - a) * d_s
        s_p = np.where(both, s_p * (ref / d_p) ** 2, s_p)
        s_s = np.where(both, s_s * (ref / d_s), s_s)
    return fuse(d_p, s_p, d_s, s_s)


def _position(
    camera: Camera, uv: np.ndarray, model: PositionModel
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Ground distance, lateral, forward and sigma of POIs; bearing returned separately."""
    pose, unc = camera.pose, camera.uncertainty
    h = pose.height_m
    dv = unc.box_px
    dp = math.radians(unc.pitch_deg)
    pitch = pose.pitch
    if model == "paper":
        a_u, a_v, _, k_v = linear_angles(camera, uv)
        cos_u = np.cos(a_u)
        with np.errstate(invalid="ignore", divide="ignore"):

            def dist(depression: np.ndarray) -> np.ndarray:
                ok = (depression > 1e-12) & (depression < math.pi / 2) & (cos_u > 1e-12)
                return np.where(ok, h / (np.tan(depression) * cos_u), np.nan)

            dep = pitch + a_v
            d = dist(dep)
            forward = d * cos_u
            lateral = forward * np.tan(a_u)
            s_v = np.abs(dist(dep - k_v * dv) - dist(dep + k_v * dv)) / 2.0
            s_d = np.abs(dist(dep - dp) - dist(dep + dp)) / 2.0
        bearing = a_u
    elif model == "exact":
        lens = camera.model
        if isinstance(lens, Pinhole) and not lens.has_distortion:
            rays = camera_rays(camera, uv)
            shift = np.array([0.0, dv / lens.fy, 0.0])
            rays_up, rays_dn = rays - shift, rays + shift
        elif isinstance(lens, Pinhole):
            rays, rays_up, rays_dn = _distorted_pinhole_rays(lens, uv, dv)
        else:
            rays = camera_rays(camera, uv)
            rays_up = camera_rays(camera, uv - np.array([0.0, dv])) if dv > 0 else rays
            rays_dn = camera_rays(camera, uv + np.array([0.0, dv])) if dv > 0 else rays
        rot = pose.rotation
        # the five ground intersections the estimate and its sigmas need, in one batch:
        # (rays, rays_up, rays_dn) under the pose, and the rays under pitch -/+ sigma
        if dp > 0:
            rot_up = rotation_ground_from_camera(pitch - dp, pose.roll, pose.yaw)
            rot_dn = rotation_ground_from_camera(pitch + dp, pose.roll, pose.yaw)
            g = np.stack([rays, rays_up, rays_dn, rays, rays]) @ np.stack(
                [rot.T, rot.T, rot.T, rot_up.T, rot_dn.T]
            )
        else:
            g = np.stack([rays, rays_up, rays_dn]) @ rot.T
        down = -g[..., 2]
        with np.errstate(invalid="ignore", divide="ignore"):
            t = np.where(down > 1e-12, h / down, np.nan)
        ranges = t * np.hypot(g[..., 0], g[..., 1])  # (3 or 5, N)
        d = ranges[0]
        lateral, forward = t[0] * g[0, :, 0], t[0] * g[0, :, 1]
        bearing = np.arctan2(g[0, :, 0], g[0, :, 1])
        s_v = np.abs(ranges[1] - ranges[2]) / 2.0
        s_d = np.abs(ranges[3] - ranges[4]) / 2.0 if dp > 0 else np.zeros_like(d)
    else:
        raise ValueError(f"position_model must be 'exact' or 'paper', got {model!r}")
    with np.errstate(invalid="ignore"):
        s_v = np.where(np.isnan(s_v), np.inf, s_v)
        s_d = np.where(np.isnan(s_d), np.inf, s_d)
        s_h = d * (unc.height_m / h)
        s_g = d * d * math.tan(math.radians(unc.ground_slope_deg)) / h  # ground slope, see module docs
        sigma = np.sqrt(s_v**2 + s_d**2 + s_h**2 + s_g**2)
        sigma = np.where(np.isfinite(d), sigma, np.nan)
    return d, stack_last(lateral, forward), sigma, bearing


def _principal_column(camera: Camera) -> float:
    model = camera.model
    return float(getattr(model, "cx", (model.width - 1) / 2.0))


def estimate_distances(
    camera: Camera,
    xyxy: ArrayLike,
    class_names: Sequence[str],
    *,
    method: DistanceMethod = "fused",
    position_model: PositionModel = "exact",
    poi: Poi = "bottom_center",
    max_error_pct: float = 5.0,
    upright_roll_deg: float | None = None,
) -> DistanceResult:
    """Distance, ground position, bearing and uncertainty of each box.

    Parameters
    ----------
    camera : Camera
        Intrinsics, pose (height, pitch, roll), uncertainties and user class heights.
    xyxy : array_like, shape (N, 4), pixels
        Boxes ``x_min, y_min, x_max, y_max`` with the origin at the top-left corner
        of the top-left pixel (the :class:`~camrange.detect.detections.Detections`
        convention); converted to the camera models' pixel-centre coordinates by
        subtracting 0.5. ``(0, 4)`` gives an empty result.
    class_names : sequence of str, length N
        Class of each box (a list or tuple, not a single str); priors from
        :data:`~camrange.distance.CLASS_HEIGHTS_M` and ``camera.class_heights_m``
        (case-insensitive). Unknown: no size estimate.
    method : {"position", "size", "fused"}
        Which estimate becomes ``distance_m`` (see :data:`DISTANCE_METHODS`).
    position_model : {"exact", "paper"}
        Ground-plane model (:mod:`camrange.distance.position`); ``"paper"`` also
        makes the size model use eq. 11 literally instead of the angular extent.
    poi : {"bottom_center", "nearest_corner"}
        Point of interest: the middle of the bottom edge (the paper), or the point
        of the bottom edge nearest the image's principal column (the bottom corner
        nearer the centre line; the column itself when the box straddles it), which
        is where the nearest point of a car or a fence usually projects.
    max_error_pct : float
        Tolerated error defining the effective range for ``in_range``
        (:func:`~camrange.distance.effective_range_m` with
        ``pixel_error_px = camera.uncertainty.box_px``).
    upright_roll_deg : float, optional
        The camera's roll against the vertical of upright objects (deg, as
        :attr:`Pose.roll_deg`), which turns them in the image
        (:mod:`camrange.distance.tilt`); default the camera's roll. Self-calibration
        passes the camera file's: a fitted roll tilts the ground plane, and a
        ground that falls away sideways (KITTI's road) does not turn people or poles.

    Returns
    -------
    DistanceResult
        Statuses per box (:data:`STATUS`); never raises for a bad box. An invalid
        box has NaN everywhere; so has, for ``method="size"``, a box below the horizon
        without a size estimate (an unknown class, or rows without a positive angular
        extent), with status ``"no_estimate"``: ``"ok"`` and ``"touches_border"`` always
        come with a finite ``distance_m``. A box beyond the horizon has no position
        estimate; ``distance_m`` then comes from the size model for
        ``method="size"``/``"fused"`` and is NaN for ``"position"``. Reported distances
        are positive or NaN.

    Raises
    ------
    ValueError
        If *xyxy* is not (N, 4), *class_names* has another length, an argument
        is not one of its choices, *max_error_pct* is not positive or
        *upright_roll_deg* not within +-90.
    TypeError
        If *class_names* is a single str, or *max_error_pct* or *upright_roll_deg*
        is not a number.

    Examples
    --------
    >>> from camrange.camera import Pinhole, Pose
    >>> cam = Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(1.5))
    >>> r = estimate_distances(cam, [[300.5, 205.0, 340.5, 290.0]], ["person"], method="position")
    >>> round(float(r.distance_m[0]), 3), str(r.status[0])  # bottom 50 px below cy: 1.5*500/50
    (15.0, 'ok')
    """
    if method not in DISTANCE_METHODS:
        raise ValueError(f"method must be one of {', '.join(DISTANCE_METHODS)}, got {method!r}")
    if position_model not in ("exact", "paper"):
        raise ValueError(f"position_model must be 'exact' or 'paper', got {position_model!r}")
    if poi not in _POIS:
        raise ValueError(f"poi must be one of {', '.join(_POIS)}, got {poi!r}")
    boxes, names = boxes_and_names(xyxy, class_names)
    if upright_roll_deg is not None and not is_real_number(upright_roll_deg):
        kind = type(upright_roll_deg).__name__
        raise TypeError(f"upright_roll_deg must be a number or None, got {kind} {upright_roll_deg!r}")
    if upright_roll_deg is not None and not abs(upright_roll_deg) <= 90.0:  # NaN too, as Pose.roll_deg
        raise ValueError(f"upright_roll_deg must be within +-90 degrees, got {upright_roll_deg}")
    return DISTANCE_METHODS[method](
        camera, boxes, names, position_model, poi, max_error_pct, upright_roll_deg
    )


def boxes_and_names(xyxy: ArrayLike, class_names: Sequence[str]) -> tuple[np.ndarray, list[str]]:
    """Boxes as float64 ``(N, 4)`` and their class names as a list of N, checked.

    An empty input of at most two axes (``[]``, ``(0,)``, ``(0, 4)``) is ``(0, 4)``.

    Raises
    ------
    ValueError
        If *xyxy* is not ``(N, 4)`` (a flat ``(4,)`` box, a row of 8 values, a
        3-D array) or *class_names* has another length than N.
    TypeError
        If *class_names* is a single str (:func:`~camrange.distance.priors.class_name_list`).
    """
    boxes = np.asarray(xyxy, dtype=np.float64)
    if boxes.size == 0 and boxes.ndim <= 2:
        boxes = boxes.reshape(0, 4)
    if boxes.ndim != 2:
        raise ValueError(f"xyxy: expected shape (N, 4), got {boxes.shape}")
    check_shape("xyxy", boxes, (4,))
    names = class_name_list(class_names)
    if len(names) != len(boxes):
        raise ValueError(f"class_names: expected {len(boxes)} names (one per box), got {len(names)}")
    return boxes, names


def _engine(
    camera: Camera,
    boxes: np.ndarray,
    names: list[str],
    position_model: PositionModel,
    poi: Poi,
    max_error_pct: float,
    method: str,
    upright_roll_deg: float | None = None,
) -> DistanceResult:
    """The engine on validated boxes: scalar for a few boxes through a plain pinhole, else vectorised."""
    pose = camera.pose
    upright = (
        pose.rotation
        if upright_roll_deg is None or upright_roll_deg == pose.roll_deg
        else rotation_ground_from_camera(pose.pitch, math.radians(upright_roll_deg), pose.yaw)
    )
    lens = camera.model
    small = len(boxes) <= _small.MAX_BOXES and position_model == "exact"
    if small and isinstance(lens, Pinhole) and not lens.has_distortion:
        try:  # a video frame's few boxes: the same arithmetic on floats, far fewer numpy calls
            return _small.engine(camera, boxes, names, poi, max_error_pct, method, upright)
        except (ArithmeticError, ValueError):
            pass  # a zero divisor or an infinite angle: numpy's inf/NaN semantics decide
    return _vectorised_engine(camera, boxes, names, position_model, poi, max_error_pct, method, upright)


def _vectorised_engine(
    camera: Camera,
    boxes: np.ndarray,
    names: list[str],
    position_model: PositionModel,
    poi: Poi,
    max_error_pct: float,
    method: str,
    upright: np.ndarray | None = None,
) -> DistanceResult:
    n = boxes.shape[0]
    upright = camera.pose.rotation if upright is None else upright
    w, h = camera.width, camera.height
    x1, y1, x2, y2 = boxes.T
    with np.errstate(invalid="ignore"):
        valid = (
            np.isfinite(boxes).all(axis=1) & (x2 > x1) & (y2 > y1) & (x2 > 0) & (x1 < w) & (y2 > 0) & (y1 < h)
        )
        # an edge far beyond the border: no detector's box (1e300 would give 0 m)
        reach = BOX_REACH_IMAGES
        valid &= (
            (x1 >= -reach * w) & (x2 <= (1.0 + reach) * w) & (y1 >= -reach * h) & (y2 <= (1.0 + reach) * h)
        )
        cut_top = y1 <= BORDER_TOL_PX
        cut_bottom = y2 >= h - BORDER_TOL_PX
        cut_side = (x1 <= BORDER_TOL_PX) | (x2 >= w - BORDER_TOL_PX)
    # neutral stand-in for invalid rows so that no warning or NaN spreads
    safe = np.where(valid[:, None], boxes, np.array([0.0, 0.0, 1.0, 1.0]))
    x1, y1, x2, y2 = safe.T
    u_mid = (x1 + x2) / 2.0 - 0.5
    if poi == "nearest_corner":
        u_poi = np.clip(_principal_column(camera), x1 - 0.5, x2 - 0.5)
    else:
        u_poi = u_mid
    if position_model == "paper":  # the paper's eq. 4-6 and 11 read the box as it is
        v_top, v_bottom, h_px, v_poi = y1 - 0.5, y2 - 0.5, y2 - y1, y2 - 0.5
    else:  # a rolled camera turns the objects: their edges lie inside their boxes (distance.tilt)
        v_top, v_bottom, h_px, u_poi, v_poi = object_rows(camera.model, upright, safe, u_poi)
    uv_poi = stack_last(u_poi, v_poi)

    nan = np.full(n, np.nan)
    if method in ("position", "fused"):
        d_p, ground, s_p, bearing = _position(camera, uv_poi, position_model)
    else:
        d_p, s_p = nan.copy(), nan.copy()
        ground = np.full((n, 2), np.nan)
        bearing = _bearing(camera, uv_poi, position_model)
    if method in ("size", "fused"):
        mean, sd = lookup_priors(names, camera.class_heights_m)
        top = stack_last(u_mid, v_top)
        bottom = stack_last(u_mid, v_bottom)
        d_s = size_distances(camera, top, bottom, mean, position_model)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            rel = np.sqrt((sd / mean) ** 2 + 2.0 * (camera.uncertainty.box_px / h_px) ** 2)
            s_s = d_s * rel
            s_s = np.where(cut_side, s_s * SIDE_SIGMA_FACTOR, s_s)
            s_s = np.where(cut_top | cut_bottom, d_s * rel * BORDER_SIGMA_FACTOR, s_s)
    else:
        d_s, s_s = nan.copy(), nan.copy()
    s_p = np.where(cut_bottom, s_p * BORDER_SIGMA_FACTOR, s_p)

    # a below-horizon position with a non-positive/inf value never leaves the engine
    with np.errstate(invalid="ignore"):
        d_p = np.where(np.isfinite(d_p) & (d_p > 0), d_p, np.nan)
        d_s = np.where(np.isfinite(d_s) & (d_s > 0), d_s, np.nan)
    if method == "position":
        dist, sigma = d_p, s_p
    elif method == "size":
        dist, sigma = d_s, s_s
    else:
        dist, sigma = fuse_at_estimate(d_p, s_p, d_s, s_s)

    # a point of interest the lens has no ray for (outside a fisheye's image circle, past a
    # distorted pinhole's fold) is not above the horizon: its NaN bearing marks it
    seen = np.isfinite(bearing)
    beyond = valid & seen & np.isnan(_horizon_test(camera, uv_poi, position_model, d_p, method))
    # below the horizon but no distance by the asked method (size: an unknown class, or no
    # positive angular extent; any method: a point of interest with no ray): "no_estimate",
    # not "ok", which promises a finite distance
    unmeasured = valid & ~beyond & ~np.isfinite(dist)
    valid &= ~unmeasured
    status = np.full(n, STATUS[0], dtype="<U14")
    status[valid & (cut_top | cut_bottom | cut_side)] = "touches_border"
    status[beyond] = "beyond_horizon"
    status[~valid] = "invalid_box"
    status[unmeasured] = "no_estimate"  # the box is fine: the method asked cannot measure it

    dist = np.where(valid, dist, np.nan)
    sigma = np.where(np.isfinite(dist), sigma, np.nan)
    d_p = np.where(valid, d_p, np.nan)
    d_s = np.where(valid, d_s, np.nan)
    s_p = np.where(np.isfinite(d_p), s_p, np.nan)
    s_s = np.where(np.isfinite(d_s), s_s, np.nan)
    bearing = np.where(valid, bearing, np.nan)
    if method == "position":
        lateral, forward = ground[:, 0], ground[:, 1]
        lateral = np.where(np.isfinite(dist), lateral, np.nan)
        forward = np.where(np.isfinite(dist), forward, np.nan)
    else:
        forward = dist * np.cos(bearing)
        lateral = dist * np.sin(bearing)

    near, far = camera_effective_range_m(camera, max_error_pct)
    with np.errstate(invalid="ignore"):
        in_range = np.isfinite(dist) & (dist >= near) & (dist <= far)
    return DistanceResult(
        distance_m=dist,
        distance_position_m=d_p,
        distance_size_m=d_s,
        sigma_m=sigma,
        sigma_position_m=s_p,
        sigma_size_m=s_s,
        forward_m=forward,
        lateral_m=lateral,
        bearing_deg=np.degrees(bearing),
        status=status,
        in_range=in_range,
        method=method,
    )


def _bearing(camera: Camera, uv: np.ndarray, model: PositionModel) -> np.ndarray:
    """Azimuth (rad, + right) of the POI rays."""
    if model == "paper":
        return linear_angles(camera, uv)[0]
    g = camera.rays_ground(uv)
    return np.arctan2(g[:, 0], g[:, 1])


def _horizon_test(
    camera: Camera, uv: np.ndarray, model: PositionModel, d_p: np.ndarray, method: str
) -> np.ndarray:
    """``d_p`` if already computed, else the position distance (NaN beyond the horizon)."""
    if method != "size":
        return d_p
    from camrange.distance.position import ground_points

    return np.hypot(*ground_points(camera, uv, model).T)


def _method(name: str) -> Callable[..., DistanceResult]:
    def run(
        camera: Camera,
        boxes: np.ndarray,
        names: list[str],
        position_model: PositionModel = "exact",
        poi: Poi = "bottom_center",
        max_error_pct: float = 5.0,
        upright_roll_deg: float | None = None,
    ) -> DistanceResult:
        return _engine(camera, boxes, names, position_model, poi, max_error_pct, name, upright_roll_deg)

    run.__name__ = f"{name}_distances"
    run.__doc__ = f"The {name!r} method of :func:`estimate_distances` on validated (N, 4) boxes."
    return run


#: Distance methods by name (``method`` argument, ``--method`` choices):
#: ``fn(camera, xyxy (N, 4), class_names, position_model, poi, max_error_pct, upright_roll_deg)
#: -> DistanceResult``.
DISTANCE_METHODS: dict[str, Callable[..., DistanceResult]] = {
    "position": _method("position"),
    "size": _method("size"),
    "fused": _method("fused"),
}
