"""The distance engine for a few boxes through a distortion-free pinhole, in scalar Python.

The vectorised engine (``camrange.distance.estimate._vectorised_engine``) spends about
a hundred numpy calls on a batch. On a video frame with a handful of boxes, right
after an inference that has pushed the interpreter's and numpy's working set out
of the caches, each of those calls costs several microseconds: the batch of two
boxes takes about 0.46 ms there, against 0.24 ms warm. The same arithmetic on
Python floats, one box at a time, touches far less code: 0.14 ms there, 36 us warm
(README, *Distance to detected objects*, Speed).

:func:`engine` is that arithmetic for the configuration of most video runs (the
``"exact"`` position model, a pinhole camera without distortion, up to
:data:`MAX_BOXES` boxes). It follows the vectorised engine statement by statement,
in the same order of operations, so the two agree to rounding (the property test
``tests/distance/test_small_engine.py`` holds them within 1e-12). Where numpy would
divide by zero or take a function of an infinite angle (Python raises), the caller
falls back to the vectorised engine, whose IEEE semantics define the result.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from camrange.camera import Camera
from camrange.camera.pose import rotation_ground_from_camera
from camrange.distance import estimate as _est
from camrange.distance.effective_range import camera_effective_range_m
from camrange.distance.priors import _priors_table, _user_key
from camrange.distance.result import DistanceResult
from camrange.distance.size import _columns_are_vertical
from camrange.distance.tilt import pinhole_tilt, turned_face_scalar

__all__ = ["MAX_BOXES", "engine"]

#: Largest batch the scalar engine takes; more boxes go to the vectorised one.
MAX_BOXES = 8

_NAN = math.nan
_INF = math.inf
_TINY = 1e-12  # the ground intersection's threshold (distance.position)
_NAN_ROW = (_NAN,) * 9  # an invalid box: NaN everywhere


def _dot(rot: Sequence[Sequence[float]], x: float, y: float, z: float) -> tuple[float, float, float]:
    """``R @ (x, y, z)``."""
    r0, r1, r2 = rot
    return (
        r0[0] * x + r0[1] * y + r0[2] * z,
        r1[0] * x + r1[1] * y + r1[2] * z,
        r2[0] * x + r2[1] * y + r2[2] * z,
    )


def _ground(rot: Sequence[Sequence[float]], x: float, y: float, h: float) -> tuple[float, float, float]:
    """Ground ray of the camera ray ``(x, y, 1)``: ``(t, g_x, g_y)`` with ``t`` NaN above the horizon."""
    gx, gy, gz = _dot(rot, x, y, 1.0)
    down = -gz
    return (h / down if down > _TINY else _NAN), gx, gy


def _position_weight(s_p: float, s_s: float) -> float:
    """``estimate._position_weight`` for one box: ``1 / (1 + (s_p / s_s)^2)``."""
    ratio = s_p / s_s if s_s > 0 else _INF
    return 1.0 / (1.0 + ratio * ratio)


def _fuse(d_p: float, s_p: float, d_s: float, s_s: float) -> tuple[float, float]:
    """:func:`~camrange.distance.estimate.fuse` for one box."""
    has_p = math.isfinite(d_p) and s_p >= 0
    has_s = math.isfinite(d_s) and s_s >= 0
    if has_p and has_s:
        if s_p == _INF and s_s == _INF:  # both sigmas infinite: the size estimate (no horizon issue)
            return d_s, _INF
        diff = abs(d_p - d_s)
        if s_p == 0 and s_s == 0:  # both exact: their mean, with a sigma that covers both
            return 0.5 * d_p + 0.5 * d_s, diff / 2.0
        a = _position_weight(s_p, s_s)
        d_out = a * d_p + (1.0 - a) * d_s
        s_lo, s_hi = min(s_p, s_s), max(s_p, s_s)
        q = s_lo / s_hi
        s_out = s_lo / math.sqrt(1.0 + q * q)
        chi = diff / math.hypot(s_p, s_s) if math.isfinite(s_p) and math.isfinite(s_s) else 0.0
        if chi > 1.0:
            s_out = s_out * chi
        if chi > _est.OUTLIER_CHI:
            d_out = d_p if s_p <= s_s else d_s
            s_out = math.hypot(s_lo, diff / 2.0)
    elif has_p:
        d_out, s_out = d_p, s_p
    elif has_s:
        d_out, s_out = d_s, s_s
    else:
        d_out, s_out = (d_p if math.isfinite(d_p) else d_s), _INF
    return d_out, (s_out if math.isfinite(d_out) else _NAN)


def _fuse_at_estimate(d_p: float, s_p: float, d_s: float, s_s: float) -> tuple[float, float]:
    """:func:`~camrange.distance.estimate.fuse_at_estimate` for one box."""
    n_iter = _est.FUSE_ITERATIONS
    finite = math.isfinite(d_p) and math.isfinite(d_s) and math.isfinite(s_p) and math.isfinite(s_s)
    if n_iter > 0 and finite and s_p > 0 and s_s > 0:
        a = _position_weight(s_p, s_s)
        ref = a * d_p + (1.0 - a) * d_s
        for _ in range(n_iter):
            r = ref / d_p
            a = _position_weight(s_p * (r * r), s_s * (ref / d_s))
            ref = a * d_p + (1.0 - a) * d_s
        r = ref / d_p
        s_p, s_s = s_p * (r * r), s_s * (ref / d_s)
    return _fuse(d_p, s_p, d_s, s_s)


def engine(
    camera: Camera,
    boxes: np.ndarray,
    names: list[str],
    poi: str,
    max_error_pct: float,
    method: str,
    upright: np.ndarray | None = None,
) -> DistanceResult:
    """The vectorised engine's result for ``position_model="exact"`` on a distortion-free pinhole.

    Parameters
    ----------
    camera : Camera
        Its model must be a :class:`~camrange.camera.Pinhole` without distortion.
    boxes : numpy.ndarray, shape (N, 4), float64
        Validated boxes, N <= :data:`MAX_BOXES` (not checked: any N works, slowly).
    names : list of str, length N
    poi, max_error_pct, method
        As in :func:`~camrange.distance.estimate_distances`.
    upright : numpy.ndarray, shape (3, 3), optional
        The camera-to-ground rotation under the roll that turns upright objects
        (``upright_roll_deg``); default the pose's.

    Raises
    ------
    ArithmeticError, ValueError
        At a zero divisor or an infinite angle, where numpy's result would be inf/NaN:
        the caller then uses the vectorised engine.
    """
    lens = camera.model
    pose, unc = camera.pose, camera.uncertainty
    fx, fy, cx, cy = lens.fx, lens.fy, lens.cx, lens.cy  # type: ignore[attr-defined]
    w_img, h_img = camera.width, camera.height
    reach = _est.BOX_REACH_IMAGES
    h = pose.height_m
    dv = unc.box_px
    dp = math.radians(unc.pitch_deg)
    rot_np = pose.rotation
    rot = rot_np.tolist()
    if dp > 0:
        rot_up = rotation_ground_from_camera(pose.pitch - dp, pose.roll, pose.yaw).tolist()
        rot_dn = rotation_ground_from_camera(pose.pitch + dp, pose.roll, pose.yaw).tolist()
    shift = dv / fy
    h_ratio = unc.height_m / h
    tan_slope = math.tan(math.radians(unc.ground_slope_deg))
    tol = _est.BORDER_TOL_PX
    border, side = _est.BORDER_SIGMA_FACTOR, _est.SIDE_SIGMA_FACTOR
    want_p = method in ("position", "fused")
    want_s = method in ("size", "fused")
    if want_s:
        table = _priors_table(_user_key(camera.class_heights_m))
        level = _columns_are_vertical(camera, rot_np)
    vx, vy, vz = rot[2]
    ux, uy, uz = (vx, vy, vz) if upright is None else upright[2].tolist()
    tan_psi = pinhole_tilt(fx, fy, (ux, uy, uz))  # a rolled camera's turned edges (distance.tilt)
    nearest = poi == "nearest_corner"
    u_centre = _est._principal_column(camera)
    near, far = camera_effective_range_m(camera, max_error_pct)

    values: list[tuple[float, ...]] = []
    status: list[str] = []
    in_range: list[bool] = []
    for (x1, y1, x2, y2), name in zip(boxes.tolist(), names, strict=True):
        finite = math.isfinite(x1) and math.isfinite(y1) and math.isfinite(x2) and math.isfinite(y2)
        inside = x2 > 0 and x1 < w_img and y2 > 0 and y1 < h_img
        bounded = (  # estimate.BOX_REACH_IMAGES
            x1 >= -reach * w_img
            and x2 <= (1.0 + reach) * w_img
            and y1 >= -reach * h_img
            and y2 <= (1.0 + reach) * h_img
        )
        if not (finite and x2 > x1 and y2 > y1 and inside and bounded):
            values.append(_NAN_ROW)
            status.append("invalid_box")
            in_range.append(False)
            continue
        cut_top = y1 <= tol
        cut_bottom = y2 >= h_img - tol
        cut_side = x1 <= tol or x2 >= w_img - tol
        u_mid = (x1 + x2) / 2.0 - 0.5
        u_poi = min(max(u_centre, x1 - 0.5), x2 - 0.5) if nearest else u_mid
        if tan_psi == 0.0:
            v_bottom, v_top = y2 - 0.5, y1 - 0.5
            h_px = y2 - y1
            v_poi = v_bottom
        else:  # estimate._vectorised_engine: the turned object's edges (distance.tilt)
            x_c, y_c = (u_mid - cx) / fx, ((y1 + y2) / 2.0 - 0.5 - cy) / fy
            lean = fx * (ux - uz * x_c) / (fy * (uy - uz * y_c))
            a, b, sin_psi, cos_psi = turned_face_scalar(x2 - x1, y2 - y1, tan_psi, lean)
            inset = a * abs(sin_psi)
            v_bottom, v_top = y2 - 0.5 - inset, y1 - 0.5 + inset
            h_px = y2 - y1 - 2.0 * inset
            u_bottom = u_mid + b * cos_psi * lean
            u_poi = min(max(u_poi, u_bottom - a * cos_psi), u_bottom + a * cos_psi)
            v_poi = min(max(v_bottom + (u_poi - u_bottom) * tan_psi, y2 - 0.5 - 2.0 * inset), y2 - 0.5)

        # position: the five ground intersections (the ray, one box_px up and down, and
        # the ray under pitch -/+ sigma), as in estimate._position
        x, y = (u_poi - cx) / fx, (v_poi - cy) / fy
        t0, gx, gy = _ground(rot, x, y, h)
        bearing = math.atan2(gx, gy)
        if want_p:
            d_p = t0 * math.hypot(gx, gy)
            lateral, forward = t0 * gx, t0 * gy
            t1, ax, ay = _ground(rot, x, y - shift, h)
            t2, bx, by = _ground(rot, x, y + shift, h)
            s_v = abs(t1 * math.hypot(ax, ay) - t2 * math.hypot(bx, by)) / 2.0
            if dp > 0:
                t3, ax, ay = _ground(rot_up, x, y, h)
                t4, bx, by = _ground(rot_dn, x, y, h)
                s_d = abs(t3 * math.hypot(ax, ay) - t4 * math.hypot(bx, by)) / 2.0
            else:
                s_d = 0.0
            s_v = _INF if math.isnan(s_v) else s_v
            s_d = _INF if math.isnan(s_d) else s_d
            s_h = d_p * h_ratio
            s_g = d_p * d_p * tan_slope / h
            s_p = math.sqrt(s_v * s_v + s_d * s_d + s_h * s_h + s_g * s_g) if math.isfinite(d_p) else _NAN
        else:
            d_p = s_p = _NAN

        if want_s:
            prior = table.get(str(name).strip().lower())
            mean, sd = (prior.mean_m, prior.sd_m) if prior is not None else (_NAN, _NAN)
            x_mid = (u_mid - cx) / fx
            y_t, y_b = (v_top - cy) / fy, (v_bottom - cy) / fy
            if level:
                x_t = x_b = x_mid
            else:  # size._axis_rays_pinhole: the object's axis leans towards the vertical's vanishing point
                k = (y_t - y_b) / (vy - vz * y_b)
                x_b = (2.0 * x_mid - k * vx) / (2.0 - k * vz)
                x_t = 2.0 * x_mid - x_b
            tx, ty, tz = _dot(rot, x_t, y_t, 1.0)
            bx, by, bz = _dot(rot, x_b, y_b, 1.0)
            span = tz / math.hypot(tx, ty) - bz / math.hypot(bx, by)
            d_s = mean / span if span > 0 else _NAN
            ratio, edge = sd / mean, dv / h_px
            rel = math.sqrt(ratio * ratio + 2.0 * (edge * edge))
            s_s = d_s * rel
            if cut_side:
                s_s = s_s * side
            if cut_top or cut_bottom:
                s_s = d_s * rel * border
        else:
            d_s = s_s = _NAN
        if cut_bottom:
            s_p = s_p * border

        d_p = d_p if math.isfinite(d_p) and d_p > 0 else _NAN
        d_s = d_s if math.isfinite(d_s) and d_s > 0 else _NAN
        if method == "position":
            dist, sigma = d_p, s_p
        elif method == "size":
            dist, sigma = d_s, s_s
        else:
            dist, sigma = _fuse_at_estimate(d_p, s_p, d_s, s_s)

        if want_p:
            beyond = math.isnan(d_p)
        else:  # distance.position.ground_points: the POI's ground point exists
            beyond = math.isnan(t0) or math.isnan(math.hypot(t0 * gx, t0 * gy))
        if not beyond and not math.isfinite(dist):  # estimate._vectorised_engine: no distance, not "ok"
            values.append(_NAN_ROW)
            status.append("no_estimate")
            in_range.append(False)
            continue
        if beyond:
            status.append("beyond_horizon")
        elif cut_top or cut_bottom or cut_side:
            status.append("touches_border")
        else:
            status.append("ok")

        ok = math.isfinite(dist)
        sigma = sigma if ok else _NAN
        s_p = s_p if math.isfinite(d_p) else _NAN
        s_s = s_s if math.isfinite(d_s) else _NAN
        if method == "position":
            lateral, forward = (lateral, forward) if ok else (_NAN, _NAN)
        else:
            forward, lateral = dist * math.cos(bearing), dist * math.sin(bearing)
        values.append((dist, d_p, d_s, sigma, s_p, s_s, forward, lateral, math.degrees(bearing)))
        in_range.append(ok and near <= dist <= far)

    # (9, N), each row contiguous, like the vectorised engine's columns
    columns = np.array(values, dtype=np.float64).reshape(len(values), 9).T.copy()
    return DistanceResult(
        distance_m=columns[0],
        distance_position_m=columns[1],
        distance_size_m=columns[2],
        sigma_m=columns[3],
        sigma_position_m=columns[4],
        sigma_size_m=columns[5],
        forward_m=columns[6],
        lateral_m=columns[7],
        bearing_deg=columns[8],
        status=np.array(status, dtype="<U14"),
        in_range=np.array(in_range, dtype=bool),
        method=method,
    )
