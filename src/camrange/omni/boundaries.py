"""Floor-wall and ceiling-wall boundaries of a panorama: from a label mask, or found automatically.

* :func:`boundaries_from_mask`: in every column, each place where a ``ground``
  pixel has a wall-like pixel (``wall``, ``door``, ``window``) directly above
  it is a floor-wall boundary point, at the pixel edge between them; each
  ``ceiling`` pixel with a wall-like pixel directly below is a ceiling-wall
  point. Labels are :data:`camrange.semantic.LABEL_IDS`.
* :func:`find_boundaries`: two readings of the vertical grey-level gradient
  (Sobel; threshold relative to the image's own gradient noise, peaks refined
  to sub-pixel by a parabola), each fitted
  (:func:`camrange.omni.layout.estimate_layout`, levelling a tilted camera) and
  searched again within a few pixels of the fitted boundary:

  1. *plain walls*: in every column the first strong edge below the horizon is
     the floor boundary and the first above it the ceiling boundary (right in
     clean rooms and corridors);
  2. *Manhattan room* (:mod:`camrange.omni._manhattan`), for clutter: several
     edge candidates per column, the room's axes (and a clear camera tilt) from
     line segments, wall hypotheses from histograms of the candidates' offsets,
     and per column the wall whose floor *and* ceiling rows are supported,
     chosen by dynamic programming; where furniture hides the floor boundary,
     it is placed under the ceiling edge of the same wall. Where the walls
     chosen step between two parallel walls of one side (an L, a recess), the
     joining wall, seen nearly edge-on, is added, so that the fit can outline
     the non-convex room; the refits keep such a wall's fitted boundary where
     it is too steep for the gradient (more than 2 rows a column).

  The confidence of a reading is the fraction of columns whose floor and
  ceiling edges agree with its fitted room (the mean of the two); the room
  reading replaces the plain one only when it explains clearly more columns
  (0.1 more).

Any other tool's boundaries (a network's per-column output, hand clicks) can
be given to :func:`camrange.omni.layout.estimate_layout` directly as a
:class:`~camrange.omni.layout.Boundaries`.
"""

from __future__ import annotations

import math
from dataclasses import replace

import cv2
import numpy as np
from scipy.ndimage import binary_opening

from camrange.camera import Equirectangular
from camrange.camera.pose import rotation_ground_from_camera
from camrange.errors import CamrangeError
from camrange.omni._manhattan import (
    floor_below_ceiling,
    line_yaw,
    manhattan_rotation,
    room_boundaries,
    segment_normals,
)
from camrange.omni.layout import Boundaries, estimate_layout, predicted_boundaries
from camrange.semantic import LABEL_IDS

__all__ = ["WALL_LIKE", "boundaries_from_mask", "find_boundaries"]

#: Labels that belong to a wall plane (a door or window is painted on its wall).
WALL_LIKE: tuple[str, ...] = ("wall", "door", "window")
# line directions tilted less than this read as a level camera: a real room's lines are not all
# square to each other, and estimate_layout levels a small tilt from the boundaries themselves
_TILTED_RAD = math.radians(1.5)
_MARGIN = 0.1  # how much more of the panorama a room hypothesis must explain than the first edges


def _check_pano(shape: tuple[int, ...], what: str) -> tuple[int, int]:
    if len(shape) < 2 or shape[0] == 0 or shape[1] != 2 * shape[0]:
        raise CamrangeError(
            f"{what} must be a 2:1 equirectangular panorama, got {shape[1]}x{shape[0]}"
            if len(shape) >= 2
            else f"{what} must be an image, got shape {shape}"
        )
    return int(shape[1]), int(shape[0])


def boundaries_from_mask(labels: np.ndarray) -> Boundaries:
    """Boundary pixels of a label mask.

    Parameters
    ----------
    labels : numpy.ndarray, shape (H, 2H), integer
        :data:`~camrange.semantic.LABEL_IDS` per pixel.

    Returns
    -------
    Boundaries
        ``floor_uv`` at ``(u, r - 0.5)`` for ground row ``r`` under a wall-like
        row ``r - 1``; ``ceiling_uv`` at ``(u, r + 0.5)`` for a ceiling row
        ``r`` above a wall-like row ``r + 1``. Occluded columns (an object in
        between) give no point.

    Raises
    ------
    CamrangeError
        If the mask is not 2:1 or shows no floor-wall boundary.

    Examples
    --------
    >>> m = np.full((4, 8), LABEL_IDS["wall"], np.uint8)
    >>> m[3] = LABEL_IDS["ground"]; m[0] = LABEL_IDS["ceiling"]
    >>> b = boundaries_from_mask(m)
    >>> b.floor_uv[:2].tolist(), b.ceiling_uv[0].tolist()
    ([[0.0, 2.5], [1.0, 2.5]], [0.0, 0.5])
    """
    lab = np.asarray(labels)
    w, h = _check_pano(lab.shape, "the label mask")
    if lab.ndim != 2:
        raise CamrangeError(f"the label mask must be one channel of label ids, got shape {lab.shape}")
    wall = np.isin(lab, [LABEL_IDS[n] for n in WALL_LIKE])
    ground = lab == LABEL_IDS["ground"]
    ceiling = lab == LABEL_IDS["ceiling"]
    r_f, u_f = np.nonzero(ground[1:] & wall[:-1])  # row index of the ground pixel is r_f + 1
    r_c, u_c = np.nonzero(ceiling[:-1] & wall[1:])
    if r_f.size == 0:
        raise CamrangeError("the label mask shows no floor-wall boundary (ground below wall)")
    floor_uv = np.stack([u_f.astype(np.float64), r_f + 0.5], axis=1)
    ceiling_uv = np.stack([u_c.astype(np.float64), r_c + 0.5], axis=1)
    return Boundaries(floor_uv, ceiling_uv, w, h, source="mask")


def _vertical_gradient(image: np.ndarray) -> np.ndarray:
    img = np.asarray(image)
    grey = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY) if img.ndim == 3 else img
    g = cv2.GaussianBlur(grey.astype(np.float32), (0, 0), 1.0)
    return np.abs(cv2.Sobel(g, cv2.CV_32F, 0, 1, ksize=3))


def _first_peak(col_grad: np.ndarray, rows: np.ndarray, thr: float) -> float:
    """Sub-pixel row of the first local maximum above *thr* along *rows* (ordered outwards)."""
    vals = col_grad[rows]
    above = np.flatnonzero(vals > thr)
    if above.size == 0:
        return math.nan
    i = int(above[0])
    while i + 1 < vals.size and vals[i + 1] >= vals[i]:  # climb to the peak
        i += 1
    r = int(rows[i])
    if 0 < r < col_grad.size - 1:
        a, b, c = col_grad[r - 1], col_grad[r], col_grad[r + 1]
        den = a - 2 * b + c
        off = 0.5 * (a - c) / den if den < 0 else 0.0
        return r + float(np.clip(off, -0.5, 0.5))
    return float(r)


def _scan(
    grad: np.ndarray,
    thr: float,
    floor_band: tuple[np.ndarray, np.ndarray] | None,
    pole_rows: int,
) -> tuple[np.ndarray, np.ndarray]:
    h, w = grad.shape
    mid = (h - 1) / 2.0
    fv = np.full(w, np.nan)
    cv = np.full(w, np.nan)
    for u in range(w):
        col = grad[:, u]
        if floor_band is None:
            down = np.arange(math.ceil(mid) + 1, h - pole_rows)
            up = np.arange(math.floor(mid) - 1, pole_rows - 1, -1)
        else:
            pf, pc = floor_band[0][u], floor_band[1][u]
            down = np.arange(int(pf) - 3, int(pf) + 5) if math.isfinite(pf) else np.arange(0)
            up = np.arange(int(pc) + 4, int(pc) - 4, -1) if math.isfinite(pc) else np.arange(0)
            down = down[(down > 0) & (down < h - 1)]
            up = up[(up > 0) & (up < h - 1)]
        if down.size:
            fv[u] = _first_peak(col, down, thr)
        if up.size:
            cv[u] = _first_peak(col, up, thr)
    return fv, cv


def _rows_per_column(uv: np.ndarray, width: int) -> np.ndarray:
    ok = np.isfinite(uv).all(axis=1)
    if ok.sum() < 2:
        return np.full(width, np.nan)
    srt = np.argsort(uv[ok, 0])
    return np.interp(np.arange(width, dtype=np.float64), uv[ok, 0][srt], uv[ok, 1][srt], period=width)


def find_boundaries(
    image: np.ndarray, camera_height_m: float = 1.0, *, threshold: float | None = None
) -> Boundaries:
    """Find the floor-wall and ceiling-wall boundaries of a panorama automatically.

    Parameters
    ----------
    image : numpy.ndarray, shape (H, 2H) or (H, 2H, 3), uint8
        The panorama (BGR or grey).
    camera_height_m : float
        Only used to fit the intermediate room (the boundaries do not depend on it).
    threshold : float, optional
        Gradient threshold (grey levels per pixel); by default 8 times the
        median absolute gradient, at least 4.

    Returns
    -------
    Boundaries
        ``source="auto"``; ``confidence`` the mean of the fractions of columns
        whose floor edge and whose ceiling edge lie within 1.5 px of the fitted
        room's boundaries (0 if no room fits). Floor points hidden behind
        furniture (a stretch of columns whose ceiling edge agrees but whose floor
        edge does not) are placed under the ceiling edge, with the fitted
        room's height ratio; they do not count as agreeing.

    Raises
    ------
    CamrangeError
        If the image is not 2:1 or no boundary is found.
    """
    img = np.asarray(image)
    w, h = _check_pano(img.shape, "the panorama")
    grad = _vertical_gradient(img)
    thr = float(threshold) if threshold is not None else max(4.0, 8.0 * float(np.median(grad)))
    pole = max(2, h // 20)
    u = np.arange(w, dtype=np.float64)
    fv, cv = _scan(grad, thr, None, pole)
    f, c = np.isfinite(fv), np.isfinite(cv)
    first = Boundaries(np.stack([u[f], fv[f]], 1), np.stack([u[c], cv[c]], 1), w, h, "auto")
    best = _refit(first, grad, thr, pole, camera_height_m) if first.floor_uv.shape[0] >= 10 else None
    if best is None or best.confidence < 1.0 - _MARGIN:
        room, tilted = _room_hypothesis(img, grad, thr, pole)
        if room is not None and room.floor_uv.shape[0] >= 10:
            b = _refit(room, grad, thr, pole, camera_height_m, tilted)
            # the first edges (plain walls) stand unless the room hypothesis explains clearly more columns
            if best is None or b.confidence > best.confidence + _MARGIN:
                # and once more around the room fitted to the points kept (a wall may have gone)
                best = _refit(b, grad, thr, pole, camera_height_m, tilted) if b.confidence > 0 else b
    if best is None:
        raise CamrangeError("no floor-wall boundary found in the panorama")
    return best


def _room_hypothesis(
    img: np.ndarray, grad: np.ndarray, thr: float, pole: int
) -> tuple[Boundaries | None, bool]:
    """Boundaries of the Manhattan room the segments and edge candidates support best, and if tilted."""
    h, w = grad.shape
    grey = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY) if img.ndim == 3 else img
    normals, length = segment_normals(np.ascontiguousarray(grey, dtype=np.uint8), Equirectangular(w, h))
    pitch, roll, yaw = manhattan_rotation(normals, length)
    tilted = max(abs(pitch), abs(roll)) >= _TILTED_RAD
    if not tilted:
        pitch, roll, yaw = 0.0, 0.0, line_yaw(normals, length, rotation_ground_from_camera(0.0, 0.0))
    room = room_boundaries(grad, 0.5 * thr, pole, pitch, roll, yaw)
    return (None if room is None else Boundaries(room[0], room[1], w, h, "auto")), tilted


def _refit(
    first: Boundaries, grad: np.ndarray, thr: float, pole: int, camera_height_m: float, tilt: bool = True
) -> Boundaries:
    """Fit a room to *first*, search again near its boundaries; confidence = columns agreeing with it."""
    w, h = first.width, first.height
    u = np.arange(w, dtype=np.float64)
    try:
        lay = estimate_layout(first, camera_height_m, estimate_tilt=tilt)
    except CamrangeError:
        return replace(first, confidence=0.0)
    pf, pc = (_rows_per_column(uv, w) for uv in predicted_boundaries(lay, w, h))
    fv2, cv2_ = _scan(grad, thr * 0.5, (pf, pc), pole)
    f_ok = np.isfinite(fv2) & (np.abs(fv2 - pf) <= 1.5)
    c_ok = np.isfinite(cv2_) & (np.abs(cv2_ - pc) <= 1.5)
    conf = float(0.5 * (f_ok.mean() + c_ok.mean()))
    floor_uv = np.stack([u[f_ok], fv2[f_ok]], 1)
    ceiling_uv = np.stack([u[c_ok], cv2_[c_ok]], 1)
    k = lay.camera_ceiling_m / lay.camera_height_m
    if math.isfinite(k):  # under furniture: the floor corner below the ceiling edge seen
        rot = rotation_ground_from_camera(math.radians(lay.pitch_deg), math.radians(lay.roll_deg))
        hidden = c_ok & ~(np.abs(fv2 - pf) <= 3.0)
        # an object hides a stretch of columns; a lone miss is noise, not an occluded wall
        hidden = binary_opening(hidden, structure=np.ones(max(3, w // 128), dtype=bool))
        below = floor_below_ceiling(np.stack([u[hidden], cv2_[hidden]], 1), k, Equirectangular(w, h), rot)
        floor_uv = np.concatenate([floor_uv, below[np.isfinite(below).all(axis=1)]])
    if lay.footprint_m is not None:  # a non-convex outline: keep its joining walls seen edge-on
        floor_uv = np.concatenate([floor_uv, _edge_on(pf, f_ok)])
        ceiling_uv = np.concatenate([ceiling_uv, _edge_on(pc, c_ok)])
    return Boundaries(floor_uv, ceiling_uv, w, h, "auto", False, conf)


def _edge_on(pred: np.ndarray, found: np.ndarray) -> np.ndarray:
    """(N, 2) fitted boundary pixels too steep for the vertical gradient (> 2 rows a column), not found.

    A joining wall of an L seen nearly edge-on runs almost vertically in the
    panorama; without its points the next fit loses the wall and the outline.
    """
    u = np.arange(pred.size, dtype=np.float64)
    steep = np.isfinite(pred) & ~found & (np.abs(np.gradient(pred)) > 2.0)
    return np.stack([u[steep], pred[steep]], 1)
