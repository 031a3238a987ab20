"""Pitch (and roll, and height) self-calibration from boxes of known classes (camrange's extension).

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

The roll (``fit_roll``) tilts the horizon: it makes the ground-plane distance
of boxes left and right of the image centre err in opposite directions, so it
is seen only in boxes spread across the image. One more residual,
``(roll - roll_0) / 10 deg``, holds it near the starting roll where the boxes
cannot tell (all near one column): a weak prior, negligible once they can.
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
from camrange.distance.estimate import BORDER_TOL_PX, boxes_and_names
from camrange.distance.position import camera_rays
from camrange.distance.priors import lookup_priors
from camrange.distance.size import size_distances
from camrange.distance.tilt import axis_tilt, object_rows
from camrange.errors import CamrangeError

__all__ = [
    "SELFCAL_CHOICES",
    "SELFCAL_ROLLS",
    "SelfCal",
    "SelfCalResult",
    "SelfCalRoll",
    "estimate_pitch",
    "estimate_pose",
    "selfcal_fits",
]

SelfCal = Literal["none", "pitch", "pitch_height", "pitch_roll", "pitch_roll_height"]
#: Self-calibration choices (``--selfcal`` of ``camrange eval`` and ``camrange measure``):
#: what is fitted besides nothing (``"none"``) or the pitch.
SELFCAL_CHOICES: tuple[str, ...] = ("none", "pitch", "pitch_height", "pitch_roll", "pitch_roll_height")

SelfCalRoll = Literal["ground", "camera"]
#: What a fitted roll is (``--selfcal-roll``): ``"ground"``, a tilt of the ground plane
#: under the objects (a road that falls away sideways; the objects keep the starting
#: roll's turn in the image, :mod:`camrange.distance.tilt`), or ``"camera"``, the
#: camera's own roll (a walker's chest camera), which turns the objects in the image too.
SELFCAL_ROLLS: tuple[str, ...] = ("ground", "camera")

#: Spread of the weak prior that holds the roll near its start where the boxes cannot tell.
ROLL_PRIOR_DEG = 10.0


def selfcal_fits(selfcal: str) -> dict[str, bool]:
    """The :func:`estimate_pitch` flags of a ``--selfcal`` choice (not ``"none"``).

    Examples
    --------
    >>> selfcal_fits("pitch_roll_height")
    {'fit_roll': True, 'fit_height': True}
    """
    if selfcal not in SELFCAL_CHOICES or selfcal == "none":
        raise ValueError(f"selfcal: expected one of {', '.join(SELFCAL_CHOICES[1:])}, got {selfcal!r}")
    return {"fit_roll": "roll" in selfcal, "fit_height": selfcal.endswith("height")}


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
    roll_deg : float
        Fitted roll (deg, + clockwise as seen from behind the camera); the
        input roll unless ``fit_roll``.
    upright_roll_deg : float
        The roll that turns upright objects in the image, for
        :func:`~camrange.distance.estimate_distances`' ``upright_roll_deg``: the
        input roll, or the fitted one with ``selfcal_roll="camera"``.
    at_bound : tuple of str
        The fitted parameters (``"pitch_deg"``, ``"roll_deg"``, ``"camera_height_m"``)
        that ended on a bound of the search (pitch +-89 deg, roll +-45 deg, height
        0.05-100 m): the boxes pull them further than a camera goes, and the pose is
        not to be trusted.
    """

    pitch_deg: float
    height_m: float
    residual_rms: float
    n_used: int
    camera: Camera
    roll_deg: float = 0.0
    upright_roll_deg: float = 0.0
    at_bound: tuple[str, ...] = ()


def estimate_pitch(
    camera: Camera,
    xyxy: ArrayLike,
    class_names: Sequence[str],
    *,
    fit_height: bool = False,
    fit_roll: bool = False,
    selfcal_roll: SelfCalRoll = "ground",
) -> SelfCalResult:
    """Fit the camera pitch (and optionally roll and height) to boxes of known classes.

    Parameters
    ----------
    camera : Camera
        Starting camera; its yaw is kept, and its roll unless ``fit_roll``.
    xyxy : array_like, shape (N, 4), pixels
        Boxes (Detections convention), from one frame or many frames concatenated
        (the pose must be the same).
    class_names : sequence of str, length N
        Their classes (not a single str); boxes of classes without a height prior are ignored.
    fit_height : bool
        Also fit the camera height (needs boxes at several distances).
    fit_roll : bool
        Also fit the roll (needs boxes left and right of the image centre).
    selfcal_roll : {"ground", "camera"}
        What a fitted roll is (:data:`SELFCAL_ROLLS`): with ``"camera"`` it turns the
        objects' boxes as the camera's roll does (:mod:`camrange.distance.tilt`), with
        ``"ground"`` they keep the starting roll's turn.

    Returns
    -------
    SelfCalResult

    Raises
    ------
    CamrangeError
        If fewer usable boxes remain than parameters are fitted (one for the
        pitch, one more for each of roll and height).
    ValueError, TypeError
        As :func:`~camrange.distance.estimate_distances` for *xyxy* not ``(N, 4)``,
        *class_names* of another length, or a single str.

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
    if selfcal_roll not in SELFCAL_ROLLS:
        raise ValueError(f"selfcal_roll: expected one of {', '.join(SELFCAL_ROLLS)}, got {selfcal_roll!r}")
    boxes, names = boxes_and_names(xyxy, class_names)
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
    need = 1 + int(fit_height) + int(fit_roll)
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
    rays_bottom = camera_rays(camera, bottom)  # the POI (bottom centre) of a level camera, unprojected once
    used = boxes[use]

    turned_by_fit = fit_roll and selfcal_roll == "camera"
    never_turned = not turned_by_fit and camera.pose.roll == 0.0  # nothing turns the objects

    def edges(pitch: float, roll: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Top, bottom and POI rays at *pitch*: the roll that turns the objects (distance.tilt).

        The starting roll, unless the fitted roll is the camera's (``selfcal_roll``).
        """
        if never_turned:  # axis_tilt is exactly 0 at roll 0, for every lens
            return top, bottom, rays_bottom
        upright = rotation_ground_from_camera(pitch, roll if turned_by_fit else pose.roll, pose.yaw)
        if axis_tilt(camera.model, upright) == 0.0:
            return top, bottom, rays_bottom
        v_top, v_bottom, _, u_poi, v_poi = object_rows(camera.model, upright, used, u)
        poi_rays = camera_rays(camera, np.stack([u_poi, v_poi], -1))
        return np.stack([u, v_top], -1), np.stack([u, v_bottom], -1), poi_rays

    box_px = max(camera.uncertainty.box_px, 1e-3)
    h_px = y2 - y1
    spread = np.sqrt((sd / mean) ** 2 + 2.0 * (box_px / h_px) ** 2)
    pose = camera.pose

    i_roll, i_height = 1, 1 + int(fit_roll)  # parameter order: pitch, [roll], [log height]

    def log_ratio(params: np.ndarray) -> np.ndarray:
        pitch = params[0]
        roll = params[i_roll] if fit_roll else pose.roll
        height = math.exp(params[i_height]) if fit_height else pose.height_m
        rot = rotation_ground_from_camera(pitch, roll, pose.yaw)
        top_uv, bottom_uv, rays = edges(pitch, roll)
        # the engine's own size model (angular extent with the leaning-axis correction)
        d_size = size_distances(camera, top_uv, bottom_uv, mean, "exact", rotation=rot)
        g = rays @ rot.T
        tan_depression = np.maximum(-g[..., 2] / np.hypot(g[..., 0], g[..., 1]), _MIN_DEPRESSION)
        d_pos = height / tan_depression
        with np.errstate(invalid="ignore"):
            r = np.log(d_pos / d_size)
        return np.where(np.isfinite(r), r, 0.0)

    roll_prior = math.radians(ROLL_PRIOR_DEG)

    def residuals(params: np.ndarray) -> np.ndarray:
        r = log_ratio(params) / spread
        if fit_roll:
            r = np.append(r, (params[i_roll] - pose.roll) / roll_prior)
        return r

    # (start, lower, upper) per parameter: pitch, [roll], [log height]
    lim = math.radians(89.0)
    start = [(pose.pitch, -lim, lim)]
    if fit_roll:
        start.append((pose.roll, -math.radians(45.0), math.radians(45.0)))
    if fit_height:
        start.append((math.log(pose.height_m), math.log(0.05), math.log(100.0)))
    x0, lower, upper = (list(v) for v in zip(*start, strict=True))
    # a starting pose beyond a bound (a file's roll of 60 deg) starts on it: least_squares refuses one outside
    x0 = [min(max(x, lo), hi) for x, lo, hi in zip(x0, lower, upper, strict=True)]
    from scipy.optimize import least_squares  # lazy, as in effective_range

    fit = least_squares(residuals, x0, bounds=(lower, upper), loss="soft_l1", f_scale=1.0, x_scale="jac")
    pitch_deg = math.degrees(float(fit.x[0]))
    roll_deg = math.degrees(float(fit.x[i_roll])) if fit_roll else pose.roll_deg
    height = math.exp(float(fit.x[i_height])) if fit_height else pose.height_m
    rms = float(np.sqrt(np.mean(log_ratio(fit.x) ** 2)))
    fitted = camera.with_pose(pose.replace(pitch_deg=pitch_deg, roll_deg=roll_deg, height_m=height))
    upright = roll_deg if turned_by_fit else pose.roll_deg
    names_fitted = ["pitch_deg"] + ["roll_deg"] * fit_roll + ["camera_height_m"] * fit_height
    on_bound = tuple(
        name
        for name, x, lo, hi in zip(names_fitted, fit.x, lower, upper, strict=True)
        if min(x - lo, hi - x) <= 1e-6 * max(1.0, hi - lo)
    )
    return SelfCalResult(pitch_deg, height, rms, int(use.sum()), fitted, roll_deg, upright, on_bound)


def estimate_pose(
    camera: Camera,
    xyxy: ArrayLike,
    class_names: Sequence[str],
    selfcal: str,
    selfcal_roll: SelfCalRoll = "ground",
) -> tuple[SelfCalResult, bool] | None:
    """The fit a ``--selfcal`` choice asks for, as far as the boxes allow.

    Each parameter fitted beyond the pitch needs one more usable box: with too
    few, the roll is dropped first, then the height (the pitch alone needs one).

    Parameters
    ----------
    camera, xyxy, class_names
        As for :func:`estimate_pitch`.
    selfcal : str
        One of :data:`SELFCAL_CHOICES` but ``"none"``.
    selfcal_roll : {"ground", "camera"}
        What a fitted roll is (:func:`estimate_pitch`).

    Returns
    -------
    (SelfCalResult, bool) or None
        The fit, and whether it fitted fewer parameters than asked; None when
        not even the pitch can be fitted (no whole box of a class with a prior).

    Examples
    --------
    >>> from camrange.camera import Pinhole, Pose
    >>> cam = Camera(Pinhole(700.0, 700.0, 639.5, 359.5, 1280, 720), Pose(1.6))
    >>> fit, reduced = estimate_pose(cam, [[600.0, 300.0, 640.0, 420.0]], ["person"], "pitch_roll")
    >>> reduced, fit.roll_deg  # one box: the pitch only
    (True, 0.0)
    >>> estimate_pose(cam, [[600.0, 300.0, 640.0, 420.0]], ["zebra"], "pitch") is None
    True
    """
    asked = selfcal_fits(selfcal)
    tries = [asked]
    for fewer in ({**asked, "fit_roll": False}, {"fit_roll": False, "fit_height": False}):
        if fewer not in tries:  # each set of parameters tried once
            tries.append(fewer)
    for flags in tries:
        try:
            return estimate_pitch(
                camera, xyxy, class_names, **flags, selfcal_roll=selfcal_roll
            ), flags != asked
        except CamrangeError:  # too few usable boxes for these parameters
            continue
    return None
