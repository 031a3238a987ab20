"""Boxes seen by a rolled camera: where an upright object's top and bottom edges are (camrange's extension).

A rolled camera turns upright objects in the image, and a detector's box is
axis-aligned: it reaches the raised corner of the object's top edge and the
lowered corner of its bottom edge. Read as the object's top and bottom, the box
is too tall and its bottom row too low, so both distances come out short: for
the fences of ``benchmarks/selfcal_streets.py`` (wide objects) at a 4 deg roll,
the size model's by 9 % and the ground plane's by 3 % more than with no roll.

Model: the object's face is an upright rectangle square to the camera's
heading, of image half-width ``a`` and half-height ``b``, whose horizontal
edges make the angle ``psi`` with the image rows and whose axis leans by
``lean`` columns per row (:func:`axis_lean`; ``-tan psi`` where the image is
simply turned). Its box has half-width ``W = a cos psi + |lean| b cos psi`` and
half-height ``H = a |sin psi| + b cos psi``, so

    a = (W - |lean| H) / (cos psi - |lean| |sin psi|)

(:func:`turned_face`; ``(W cos psi - H |sin psi|) / cos 2 psi`` for a turned
image). The top and bottom edges cross the face's axis ``a |sin psi|`` inside
the box's top and bottom rows, and the bottom edge's centre is
``b cos psi * lean`` beside the box's centre column. The size model takes the
edges for the object's top and bottom; the ground-plane model's point of
interest is moved onto the bottom edge, whose every point is at the same
distance ahead (:func:`object_rows`). A thin pole (``W = |lean| H``) has no
face and keeps its box.

``psi`` is the image angle of a horizontal line square to the heading (the
direction ``(-v_y, v_x, 0)`` in the camera frame for the vertical
``v = R^T e_z``). Through a pinhole camera without distortion such lines are
parallel in the image, ``tan psi = f_y v_x / (-f_x v_y)`` everywhere
(:func:`pinhole_tilt`), which depends on the roll alone, not on the pitch.
A distorting pinhole and the paper's FOV-linear camera bend them a little;
there ``psi`` is taken at the image of the optical axis (:func:`axis_tilt`), so
that what is corrected is the turn of the whole image by the roll, not the
lens' curves (a pole bowed by a rolled lens reads as a face up to 4e-4 of its
range). Fisheye and equirectangular cameras are not corrected: across their
wide view one tilt does not hold (an object at a bearing of 90 deg under a
10 deg roll came out 13.6 m for 8 m by its size), and their boxes are read as
they are.

A level camera (roll 0) has ``psi = 0`` and no inset, whatever its lens: its
distances do not change. Where ``|psi|`` exceeds :data:`MAX_TILT_DEG` the inversion is
ill-conditioned (the box of a face turned by 45 deg is the same for every width
and height of the same sum) and no correction is made: the distances are then
unreliable, and ``camrange measure`` says so. The inset is at most a quarter of
the box's height (a box flatter than any turned rectangle is not a face seen
square on). Measured on ``benchmarks/selfcal_streets.py`` (a camera rolled
4 deg): the fused error 4.7 -> 2.2 %, as for the level camera; on 8 streets seen
rolled 10 deg by a distorting pinhole (k1 -0.25) and by the paper's FOV-linear
camera, fused AbsRel 0.082 -> 0.021 and 0.088 -> 0.021; on 6 streets of
``camrange synth street`` seen by the ``pinhole-640`` camera rolled 10, 20, 30 and
38 deg, the fused AbsRel is 0.021, 0.027, 0.027 and 0.27.
"""

from __future__ import annotations

import math

import numpy as np

from camrange.camera.base import CameraModel

__all__ = [
    "MAX_TILT_DEG",
    "axis_lean",
    "axis_tilt",
    "pinhole_tilt",
    "roll_warning",
    "turned_face",
    "turned_face_scalar",
]

#: Largest image angle of horizontal edges (deg) at which boxes are corrected.
MAX_TILT_DEG = 30.0

_MAX_TAN = math.tan(math.radians(MAX_TILT_DEG))


def roll_warning(roll_deg: float) -> str | None:
    """The line to show for a camera rolled beyond :data:`MAX_TILT_DEG`, else None.

    Examples
    --------
    >>> roll_warning(4.0) is None
    True
    >>> roll_warning(38.0)[:60]
    'the camera is rolled 38 deg: beyond 30 deg a box no longer t'
    """
    if abs(roll_deg) <= MAX_TILT_DEG:
        return None
    return (
        f"the camera is rolled {roll_deg:g} deg: beyond {MAX_TILT_DEG:g} deg a box no longer tells an "
        "upright object's top and bottom, so its distances are unreliable (README: A rolled camera's boxes)"
    )


def pinhole_tilt(fx: float, fy: float, vertical: tuple[float, float, float]) -> float:
    """``tan psi`` of horizontal edges through a distortion-free pinhole (0 beyond :data:`MAX_TILT_DEG`).

    Parameters
    ----------
    fx, fy : float
        Focal lengths (px).
    vertical : (float, float, float)
        The ground's up direction in the camera frame, ``R^T e_z`` (the third row of
        the camera-to-ground rotation).

    Returns
    -------
    float
        Row change per column along the edge (+ falling to the right); 0 for a
        level camera, an upside-down one or a tilt beyond :data:`MAX_TILT_DEG`.

    Examples
    --------
    >>> from camrange.camera.pose import rotation_ground_from_camera
    >>> rot = rotation_ground_from_camera(math.radians(3.0), math.radians(4.0), 0.0)
    >>> round(math.degrees(math.atan(pinhole_tilt(500.0, 500.0, tuple(rot[2])))), 9)  # the roll, rising
    -4.0
    """
    vx, vy, _ = vertical
    if not -vy > 0.0:
        return 0.0
    tan_psi = fy * vx / (fx * -vy)
    return tan_psi if abs(tan_psi) <= _MAX_TAN else 0.0


def axis_tilt(model: CameraModel, rotation: np.ndarray) -> float:
    """``tan psi`` of horizontal edges at the image of the optical axis, for any camera model.

    Parameters
    ----------
    model : CameraModel
    rotation : numpy.ndarray, shape (3, 3)
        Camera-to-ground rotation.

    Returns
    -------
    float
        As :func:`pinhole_tilt` (which it is for a distortion-free pinhole): the
        slope of a short step along the edge's direction from the optical axis,
        projected. 0 for a level camera (exactly), where undefined, or beyond
        :data:`MAX_TILT_DEG`.

    Notes
    -----
    A lens that bends lines (distortion) tilts the edges of a level camera's
    off-centre objects too, but along curves whose lowest point may lie inside
    the box; the turn of the whole image by the roll is what is corrected. For
    fisheye and equirectangular cameras the tilt is 0: one tilt does not hold
    across a wide view.
    """
    from camrange.camera import Equirectangular, Fisheye, Pinhole

    vx, vy, vz = (float(c) for c in rotation[2])
    if isinstance(model, Pinhole) and not model.has_distortion:
        return pinhole_tilt(model.fx, model.fy, (vx, vy, vz))
    if isinstance(model, (Fisheye, Equirectangular)):
        return 0.0  # one tilt does not hold across their view: boxes are read as they are
    if not -vy > 0.0:
        return 0.0
    eps = 1e-4 / math.hypot(vx, vy)
    with np.errstate(invalid="ignore", divide="ignore"):
        p = model.project(np.array([[0.0, 0.0, 1.0], [-vy * eps, vx * eps, 1.0]]))
    du, dv = float(p[1, 0] - p[0, 0]), float(p[1, 1] - p[0, 1])
    if not (du > 0.0 and math.isfinite(dv)):
        return 0.0
    tan_psi = dv / du
    return tan_psi if abs(tan_psi) <= _MAX_TAN else 0.0


def axis_lean(model: CameraModel, rotation: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Columns per row (signed ``du/dv``) of an upright object's axis through pixels *uv*.

    A vertical line leans in the image of a pitched, rolled or distorted camera
    (towards the vertical's vanishing point for a pinhole). The lean is part of a
    box's width that is not the object's.

    Parameters
    ----------
    model : CameraModel
    rotation : numpy.ndarray, shape (3, 3)
        Camera-to-ground rotation.
    uv : numpy.ndarray, shape (N, 2), pixels
        The boxes' centres.

    Returns
    -------
    numpy.ndarray, shape (N,)
        0 for a level pinhole; 0 where undefined.

    Examples
    --------
    A pinhole rolled 4 deg: verticals lean by the roll everywhere when the camera is level otherwise

    >>> from camrange.camera import Pinhole
    >>> from camrange.camera.pose import rotation_ground_from_camera
    >>> rot = rotation_ground_from_camera(0.0, math.radians(4.0), 0.0)
    >>> lean = axis_lean(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), rot, np.array([[100.0, 50.0]]))
    >>> round(math.degrees(math.atan(float(lean[0]))), 9)
    4.0
    """
    from camrange.camera import Pinhole

    vx, vy, vz = (float(c) for c in rotation[2])
    uv = np.asarray(uv, dtype=np.float64).reshape(-1, 2)
    with np.errstate(invalid="ignore", divide="ignore"):
        if isinstance(model, Pinhole) and not model.has_distortion:
            x = (uv[:, 0] - model.cx) / model.fx
            y = (uv[:, 1] - model.cy) / model.fy
            lean = model.fx * (vx - vz * x) / (model.fy * (vy - vz * y))
        else:
            rays = model.unproject(uv)
            d = model.project(rays + 1e-4 * np.array([vx, vy, vz])) - model.project(rays)
            lean = d[:, 0] / d[:, 1]
    return np.where(np.isfinite(lean), lean, 0.0)


def turned_face(
    width_px: np.ndarray, height_px: np.ndarray, tan_psi: float, lean: np.ndarray
) -> tuple[np.ndarray, np.ndarray, float, float]:
    """The upright face whose image, turned by ``psi``, fills each box.

    Parameters
    ----------
    width_px, height_px : numpy.ndarray, shape (N,)
        The boxes' widths and heights (px).
    tan_psi : float
        Image slope of the face's horizontal edges (:func:`pinhole_tilt`, :func:`axis_tilt`).
    lean : numpy.ndarray, shape (N,)
        Lean of the face's axis (:func:`axis_lean`): ``|lean|`` columns per row of the
        box's width are the axis', not the face's.

    Returns
    -------
    a, b : numpy.ndarray, shape (N,)
        The face's image half-width and half-height (px), from
        ``W = a cos psi + |lean| b cos psi`` and ``H = a |sin psi| + b cos psi`` (half
        the box's width and height); ``a`` clipped to ``[0, W]`` and the edges' inset
        ``a |sin psi|`` to at most ``H / 2``.
    sin_psi, cos_psi : float
        Of the (signed) ``psi``.

    Notes
    -----
    The face's top and bottom edges cross its axis ``a |sin psi|`` inside the box's
    top and bottom rows; its bottom centre is ``b cos psi * lean`` right of the box's
    centre column. With ``lean = -tan psi`` (a turned image) ``a`` is
    ``(W cos psi - H |sin psi|) / cos 2 psi``.

    Examples
    --------
    A 200x50 px face turned by 4 deg has a box of about 203.0x63.8 px; its edges are
    ``100 sin 4 deg`` = 6.98 px inside the box's top and bottom rows:

    >>> psi = math.radians(4.0)
    >>> w = 200 * math.cos(psi) + 50 * math.sin(psi)
    >>> h = 200 * math.sin(psi) + 50 * math.cos(psi)
    >>> t = math.tan(psi)
    >>> a, b, sin_psi, _ = turned_face(np.array([w]), np.array([h]), t, np.array([-t]))
    >>> round(float(a[0]), 9), round(float(b[0]), 9), round(float(a[0]) * sin_psi, 6)
    (100.0, 25.0, 6.975647)
    """
    c = 1.0 / math.sqrt(1.0 + tan_psi * tan_psi)
    s = tan_psi * c
    s_abs = abs(s)
    half_w, half_h = np.asarray(width_px) / 2.0, np.asarray(height_px) / 2.0
    run = np.abs(lean)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        a = (half_w - run * half_h) / (c - run * s_abs)
        a = np.where(np.isfinite(a) & (c - run * s_abs > 0.5 * c), np.clip(a, 0.0, half_w), 0.0)
        a = np.minimum(a, half_h / 2.0 / s_abs) if s_abs > 0.0 else a
    return a, (half_h - a * s_abs) / c, s, c


def turned_face_scalar(
    width_px: float, height_px: float, tan_psi: float, lean: float
) -> tuple[float, float, float, float]:
    """:func:`turned_face` for one box, on floats (the scalar engine's), in the same order of operations."""
    c = 1.0 / math.sqrt(1.0 + tan_psi * tan_psi)
    s = tan_psi * c
    s_abs = abs(s)
    half_w, half_h = width_px / 2.0, height_px / 2.0
    run = abs(lean)
    den = c - run * s_abs
    a = min(max((half_w - run * half_h) / den, 0.0), half_w) if den > 0.5 * c else 0.0
    if s_abs > 0.0:
        a = min(a, half_h / 2.0 / s_abs)
    return a, (half_h - a * s_abs) / c, s, c


def object_rows(
    model: CameraModel, rotation: np.ndarray, xyxy: np.ndarray, u_poi: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The rows of the objects' top and bottom edges and their ground contact, from their boxes.

    Parameters
    ----------
    model : CameraModel
    rotation : numpy.ndarray, shape (3, 3)
        Camera-to-ground rotation.
    xyxy : numpy.ndarray, shape (N, 4), pixels
        Valid boxes (edge convention: pixel ``i`` spans ``[i, i + 1)``).
    u_poi : numpy.ndarray, shape (N,)
        Pixel-centre column of each box's point of interest.

    Returns
    -------
    v_top, v_bottom : numpy.ndarray, shape (N,)
        Pixel-centre rows of the top and bottom edges on the box's centre column
        (the box's own rows, ``y - 0.5``, for a level camera).
    height_px : numpy.ndarray, shape (N,)
        ``v_bottom - v_top`` (the box's height for a level camera).
    u_poi, v_poi : numpy.ndarray, shape (N,)
        The point of interest moved onto the bottom edge: its column within the
        edge's ends, its row the edge's there (within the box).
    """
    x1, y1, x2, y2 = xyxy.T
    tan_psi = axis_tilt(model, rotation)
    if tan_psi == 0.0:  # a level camera: the box's rows are the object's
        return y1 - 0.5, y2 - 0.5, y2 - y1, u_poi, y2 - 0.5
    u_mid = (x1 + x2) / 2.0 - 0.5
    lean = axis_lean(model, rotation, np.stack([u_mid, (y1 + y2) / 2.0 - 0.5], -1))
    a, b, sin_psi, cos_psi = turned_face(x2 - x1, y2 - y1, tan_psi, lean)
    inset = a * abs(sin_psi)
    u_bottom = u_mid + b * cos_psi * lean  # the bottom edge's centre
    v_bottom = y2 - 0.5 - inset
    u_poi = np.clip(u_poi, u_bottom - a * cos_psi, u_bottom + a * cos_psi)  # on the bottom edge
    v_poi = np.clip(v_bottom + (u_poi - u_bottom) * tan_psi, y2 - 0.5 - 2.0 * inset, y2 - 0.5)
    return y1 - 0.5 + inset, v_bottom, y2 - y1 - 2.0 * inset, u_poi, v_poi
