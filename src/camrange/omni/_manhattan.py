"""Room hypotheses for the automatic boundary finder: Manhattan walls chosen by edge support.

The first strong edge of a column is often a piece of furniture, a door frame
or a floor pattern. This module keeps *several* edge candidates per column
and chooses among them with the room's structure:

1. tilt and yaw: horizontal 3-D lines along the room's axes (floor boards,
   tiles, door tops, furniture, the boundaries themselves) and vertical ones
   are line segments in the panorama (OpenCV's LSD); a segment and the camera
   span a plane with normal ``n``, which must be perpendicular to one of the
   room's three axes. A histogram of ``4 * atan2`` of the horizontal directions
   ``n x z`` gives the yaw, a robust least-squares fit of ``min |n . axis|``
   the pitch and roll (the vanishing-point idea of LSD-based layout methods,
   e.g. Zou et al., LayoutNet, CVPR 2018, section 3.1);
2. walls: every floor candidate is a ground point at unit camera height, every
   ceiling candidate a ceiling point at unit camera-ceiling distance; in the
   Manhattan frame a wall ``x = c`` collects many points with the same ``x``.
   Histograms of ``log |x|`` and ``log |y|`` (per axis and side) peak at the
   walls; the floor histogram is the ceiling one shifted by ``log k`` with
   ``k`` = camera-ceiling / camera-floor distance: the peaks of their
   cross-correlation are the candidate ratios (every wall votes for the same
   ``k``, whichever parts of it are occluded; a floor pattern parallel to the
   walls votes for others);
3. for each ratio, the wall seen in each column is chosen by dynamic
   programming over columns: a wall earns the edge strength of the candidates
   on its predicted floor *and* ceiling rows (a ceiling edge counts 1.25
   times: furniture rarely hides it), changing walls costs a little at a
   corner (where the two walls' rows meet) and more at an occluding edge; the
   ratio with the best total wins. A box in front of a wall has a floor edge
   but no ceiling edge at the same ``k``; a picture rail has a ceiling-like
   edge but no floor edge: neither earns both;
4. the ratio is refined to the mode of ``tan(psi) / tan(phi)`` over the chosen
   ceiling points and the floor candidates below them, and where no floor edge
   lies under a ceiling point (furniture) the floor point is placed there;
5. non-convex rooms (:func:`outline_path`): where the chosen walls step from
   one wall to a parallel one on the same side (an L, a recess) and the
   joining wall can be seen from the camera, that wall is seen nearly edge-on
   (its boundary too steep for the vertical gradient): it is added through the
   near wall's corner, with predicted rows in its columns, and runs seen past
   an occluding edge are dropped, so that the fit can outline the room (as
   HorizonNet's post-processing puts an orthogonal wall between two adjacent
   parallel ones, Sun et al., CVPR 2019). Without a step nothing changes.

The result is a set of boundary pixels for
:func:`camrange.omni.layout.estimate_layout`; the finder refines them.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from camrange.camera import Equirectangular
from camrange.camera.pose import rotation_ground_from_camera
from camrange.omni.layout import _dominant_yaw, _ground_rays, _rot2, _sigma

_LOG_BIN = 0.01  # histogram bin of log(offset): 1 %
_LOG_LO, _LOG_HI = math.log(0.05), math.log(60.0)
_SIGMA_PX = 1.5  # a candidate supports a predicted row within about this many pixels
_MAX_WALLS_PER_SIDE = 6
# a ceiling edge counts this much more than a floor edge: furniture hides the floor-wall boundary
# far more often than the ceiling-wall one (measured: 1.15 and 1.5 each lose one of the test rooms)
_CEILING_WEIGHT = 1.25


def candidates(
    grad: np.ndarray, thr: float, pole_rows: int, per_column: int = 8
) -> tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """The strongest local maxima of each column's gradient, below and above the horizon.

    Returns ``((floor_rows, floor_w), (ceiling_rows, ceiling_w))``, each of shape
    ``(W, per_column)``: sub-pixel rows (NaN where fewer maxima) and weights in [0, 1).
    """
    h, w = grad.shape
    g = grad
    peak = np.zeros_like(g, dtype=bool)
    peak[1:-1] = (g[1:-1] >= g[:-2]) & (g[1:-1] > g[2:]) & (g[1:-1] > thr)
    peak[: pole_rows + 1] = False
    peak[h - pole_rows - 1 :] = False
    strength = np.where(peak, g, 0.0)
    ref = float(np.median(g[peak])) if peak.any() else 1.0
    mid = (h - 1) / 2.0
    rows = np.arange(h, dtype=np.float64)
    out = []
    for sel in (rows > mid + 1, rows < mid - 1):
        s = np.where(sel[:, None], strength, 0.0)
        k = min(per_column, int(sel.sum()))
        idx = np.argpartition(-s, k - 1, axis=0)[:k]  # (k, W)
        val = np.take_along_axis(s, idx, axis=0)
        r = idx.astype(np.float64)
        a = g[np.clip(idx - 1, 0, h - 1), np.arange(w)]
        b = g[idx, np.arange(w)]
        c = g[np.clip(idx + 1, 0, h - 1), np.arange(w)]
        den = a - 2 * b + c
        with np.errstate(divide="ignore", invalid="ignore"):
            off = np.where(den < 0, 0.5 * (a - c) / den, 0.0)
        r = np.where(val > 0, r + np.clip(off, -0.5, 0.5), np.nan)
        wt = np.where(val > 0, val / (val + ref), 0.0)
        out.append((r.T, wt.T))
    return out[0], out[1]


def segment_normals(grey: np.ndarray, pano: Equirectangular) -> tuple[np.ndarray, np.ndarray]:
    """Unit normals (N, 3, camera frame) of the planes through the camera and each segment; lengths (px)."""
    lines = cv2.createLineSegmentDetector(cv2.LSD_REFINE_STD).detect(grey)[0]
    if lines is None or len(lines) == 0:
        return np.zeros((0, 3)), np.zeros(0)
    seg = lines.reshape(-1, 4).astype(np.float64)
    length = np.hypot(seg[:, 2] - seg[:, 0], seg[:, 3] - seg[:, 1])
    keep = length > pano.height / 40.0
    seg, length = seg[keep], length[keep]
    n = np.cross(pano.unproject(seg[:, :2]), pano.unproject(seg[:, 2:]))
    norm = np.linalg.norm(n, axis=1)
    ok = norm > 1e-9
    return n[ok] / norm[ok, None], length[ok]


def line_yaw(normals: np.ndarray, length: np.ndarray, rot: np.ndarray) -> float:
    """Room yaw (rad, in [-pi/4, pi/4)) from the directions of horizontal line segments.

    *normals* in the camera frame, *rot* camera -> ground. A vertical 3-D line
    spans a vertical plane (``n_z = 0``): such segments are left out.
    """
    n = normals @ rot.T
    keep = np.abs(n[:, 2]) > 0.2
    ang = 4.0 * np.arctan2(-n[:, 0], n[:, 1])  # direction n x z = (n_y, -n_x)
    wt = np.where(keep, length * np.hypot(n[:, 0], n[:, 1]), 0.0)
    if wt.sum() <= 0:
        return 0.0
    hist, edges = np.histogram(np.mod(ang, 2 * np.pi), bins=144, range=(0, 2 * np.pi), weights=wt)
    hist = hist + np.roll(hist, 1) + np.roll(hist, -1)
    peak = 0.5 * (edges[np.argmax(hist)] + edges[np.argmax(hist) + 1])
    near = np.abs(np.angle(np.exp(1j * (ang - peak)))) < np.radians(4 * 5.0)
    return float(np.angle(np.sum(wt[near] * np.exp(1j * ang[near]))) / 4.0)


def manhattan_rotation(
    normals: np.ndarray, length: np.ndarray, max_tilt: float = math.radians(15.0)
) -> tuple[float, float, float]:
    """Camera (pitch, roll) and room yaw (rad) that make the segments run along three orthogonal axes.

    Each segment's plane must contain one of the room's axes (two horizontal,
    one vertical): the residual is the smallest ``|n . axis|`` (robust soft-L1
    loss); the yaw starts from :func:`line_yaw` of the level camera.
    """
    from scipy.optimize import least_squares

    if normals.shape[0] < 10:
        return 0.0, 0.0, line_yaw(normals, length, rotation_ground_from_camera(0.0, 0.0))
    yaw0 = line_yaw(normals, length, rotation_ground_from_camera(0.0, 0.0))
    sw = np.sqrt(length / length.sum())

    def fun(x: np.ndarray) -> np.ndarray:
        n = normals @ rotation_ground_from_camera(x[0], x[1]).T
        c, s = math.cos(x[2]), math.sin(x[2])
        r = np.minimum(
            np.minimum(np.abs(n[:, 0] * c + n[:, 1] * s), np.abs(-n[:, 0] * s + n[:, 1] * c)), np.abs(n[:, 2])
        )
        return sw * r

    lo = [-max_tilt, -max_tilt, yaw0 - 0.2]
    hi = [max_tilt, max_tilt, yaw0 + 0.2]
    sol = least_squares(
        fun, np.array([0.0, 0.0, yaw0]), bounds=(lo, hi), loss="soft_l1", f_scale=0.01, x_scale=0.01
    )
    if not sol.success or max(abs(sol.x[0]), abs(sol.x[1])) > 0.99 * max_tilt:
        return 0.0, 0.0, yaw0
    return float(sol.x[0]), float(sol.x[1]), float(sol.x[2])


def _points(rows: np.ndarray, pano: Equirectangular, rot: np.ndarray, yaw: float, up: bool) -> np.ndarray:
    """(W, K, 2) Manhattan-frame points of candidate rows: unit floor depth or unit ceiling height."""
    w, k = rows.shape
    u = np.broadcast_to(np.arange(w, dtype=np.float64)[:, None], rows.shape)
    uv = np.stack([u, np.nan_to_num(rows, nan=(pano.height - 1) / 2.0)], axis=-1).reshape(-1, 2)
    r = _ground_rays(uv, pano, rot)
    z = r[:, 2] if up else -r[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(z > 1e-6, 1.0 / z, np.nan)
    p = r[:, :2] * t[:, None]
    q = p @ _rot2(-yaw).T
    q[~np.isfinite(rows.reshape(-1))] = np.nan
    return q.reshape(w, k, 2)


def _histograms(q: np.ndarray, wt: np.ndarray) -> np.ndarray:
    """(4, B) weighted histograms of log offset for the sides -x, +x, -y, +y."""
    nb = round((_LOG_HI - _LOG_LO) / _LOG_BIN)
    out = np.zeros((4, nb))
    qq = q.reshape(-1, 2)
    ww = wt.reshape(-1)
    for ax in (0, 1):
        for j, sign in enumerate((-1.0, 1.0)):
            v = sign * qq[:, ax]
            ok = np.isfinite(v) & (v > 0) & (ww > 0)
            lv = np.log(v[ok])
            hist, _ = np.histogram(lv, bins=nb, range=(_LOG_LO, _LOG_HI), weights=ww[ok])
            out[2 * ax + j] = hist
    sm = cv2.GaussianBlur(out, (0, 0), sigmaX=1.5, sigmaY=1e-3, borderType=cv2.BORDER_CONSTANT)
    background = cv2.GaussianBlur(out, (0, 0), sigmaX=25.0, sigmaY=1e-3, borderType=cv2.BORDER_REFLECT)
    return np.maximum(sm - background, 0.0)


def _log_centre(i: np.ndarray | int) -> np.ndarray:
    return np.exp(_LOG_LO + (np.asarray(i, dtype=np.float64) + 0.5) * _LOG_BIN)


def ceiling_ratios(
    q_floor: np.ndarray, w_floor: np.ndarray, q_ceiling: np.ndarray, w_ceiling: np.ndarray, count: int = 6
) -> list[float]:
    """The *count* best ceiling ratios ``k``: peaks of the floor/ceiling log-offset cross-correlation.

    A wall at ``c`` camera heights has its ceiling edge at ``c / k`` camera-ceiling
    distances, so the floor histogram is the ceiling one shifted by ``log k``.
    A regular floor pattern (tiles parallel to the walls) can shift onto the
    ceiling too; the choice among the peaks is left to the room fit.
    """
    hf = _histograms(q_floor, w_floor)
    hc = _histograms(q_ceiling, w_ceiling)
    nb = hf.shape[1]
    fc = np.fft.rfft(hf, 2 * nb, axis=1)
    cc = np.fft.rfft(hc, 2 * nb, axis=1)
    corr = np.fft.irfft(fc * np.conj(cc), 2 * nb, axis=1).sum(axis=0)  # corr[s] = sum hf[b] hc[b - s]
    smax = int(math.log(10.0) / _LOG_BIN)  # k in [0.1, 10]
    shifts = np.arange(-smax, smax + 1)
    val = corr[shifts % (2 * nb)]
    peak = np.flatnonzero((val[1:-1] > val[:-2]) & (val[1:-1] >= val[2:])) + 1
    peak = peak[val[peak] > 0]
    out: list[float] = []
    for i in peak[np.argsort(-val[peak])]:
        if val[i] < 0.5 * val[peak].max():
            break
        if all(abs(shifts[i] * _LOG_BIN - math.log(k)) > 0.05 for k in out):
            out.append(math.exp(shifts[i] * _LOG_BIN))
        if len(out) == count:
            break
    return out


def wall_hypotheses(
    q_floor: np.ndarray, w_floor: np.ndarray, q_ceiling: np.ndarray, w_ceiling: np.ndarray, k: float
) -> list[tuple[int, float]]:
    """Candidate walls ``(axis, signed offset at unit camera height)`` for the ceiling ratio *k*."""
    hf = _histograms(q_floor, w_floor)
    hc = _histograms(q_ceiling, w_ceiling)
    nb = hf.shape[1]
    s = round(math.log(k) / _LOG_BIN)
    shifted = np.zeros_like(hc)
    if s >= 0:
        shifted[:, s:] = hc[:, : nb - s]
    else:
        shifted[:, :s] = hc[:, -s:]
    joint = hf + shifted
    walls: list[tuple[int, float]] = []
    for side in range(4):
        hist = joint[side]
        pk = np.flatnonzero((hist[1:-1] > hist[:-2]) & (hist[1:-1] >= hist[2:])) + 1
        if pk.size == 0:
            continue
        pk = pk[np.argsort(-hist[pk])][:_MAX_WALLS_PER_SIDE]
        pk = pk[hist[pk] > 0.02 * hist.max()]
        sign = -1.0 if side % 2 == 0 else 1.0
        walls.extend((side // 2, sign * float(c)) for c in _log_centre(pk))
    return walls


def _column_directions(pano: Equirectangular, yaw: float) -> np.ndarray:
    """(W, 2) each column's horizontal direction ``(sin lon, cos lon)`` turned into the Manhattan frame."""
    cols = np.arange(pano.width, dtype=np.float64)
    lon = pano.lonlat(np.stack([cols, np.full(pano.width, (pano.height - 1) / 2.0)], axis=1))[:, 0]
    return np.stack([np.sin(lon), np.cos(lon)], axis=1) @ _rot2(yaw)


def predicted_rows(
    walls: list[tuple[int, float]], z: float, pano: Equirectangular, rot: np.ndarray, yaw: float
) -> np.ndarray:
    """(W, J) rows where each infinite wall line at height *z* (unit camera height) is seen; NaN behind."""
    w = pano.width
    out = np.full((w, len(walls)), np.nan)
    theta = np.linspace(-1.55, 1.55, 721)
    to_ground = _rot2(yaw).T  # Manhattan -> ground, for row vectors
    cols = np.arange(w, dtype=np.float64)
    # each column's horizontal direction in the Manhattan frame: a wall is seen where it faces it
    dirm = _column_directions(pano, yaw)
    for j, (ax, c) in enumerate(walls):
        t = abs(c) * np.tan(theta)
        qm = np.zeros((theta.size, 2))
        qm[:, ax] = c
        qm[:, 1 - ax] = t
        p = qm @ to_ground
        g = np.stack([p[:, 0], p[:, 1], np.full(theta.size, z)], axis=1)
        uv = pano.project(g @ rot)  # ground -> camera is the transpose
        ok = np.isfinite(uv).all(axis=1)
        if ok.sum() < 2:
            continue
        uu, vv = uv[ok, 0], uv[ok, 1]
        srt = np.argsort(uu)
        interp = np.interp(cols, uu[srt], vv[srt], period=w)
        # columns of the visible half: the ray direction must point towards the wall
        facing = np.sign(dirm[:, ax]) == np.sign(c)
        facing &= np.abs(dirm[:, ax]) > 0.05
        out[:, j] = np.where(facing, interp, np.nan)
    return out


def support(pred: np.ndarray, rows: np.ndarray, wt: np.ndarray) -> np.ndarray:
    """(W, J) best candidate weight near each predicted row (Gaussian in pixels)."""
    d = rows[:, None, :] - pred[:, :, None]  # (W, J, K)
    with np.errstate(invalid="ignore"):
        s = wt[:, None, :] * np.exp(-0.5 * (d / _SIGMA_PX) ** 2)
    return np.nan_to_num(s, nan=0.0).max(axis=2)


def choose_walls(
    unary: np.ndarray, pf: np.ndarray, pc: np.ndarray, switch: float = 1.0, jump: float = 3.0
) -> tuple[np.ndarray, float]:
    """(W,) wall index per column maximising support minus switching costs (columns wrap), and the score."""
    w, nj = unary.shape
    pad = w // 4
    idx = np.r_[np.arange(w - pad, w), np.arange(w), np.arange(pad)]
    un = np.where(np.isnan(pf[idx]) & np.isnan(pc[idx]), -np.inf, unary[idx])
    n = idx.size
    a = np.where(np.isnan(pf), pc, pf)  # (W, J) the row that tells a corner (rows meet) from a jump
    dif = np.nan_to_num(np.abs(a[:, :, None] - a[:, None, :]), nan=99.0)
    costs = switch + jump * np.minimum(dif / 4.0, 1.0)  # (W, J, J): from j' (axis 1) to j (axis 2)
    costs[:, np.arange(nj), np.arange(nj)] = 0.0
    back = np.zeros((n, nj), dtype=np.int64)
    score = un[0].copy()
    cols = np.arange(nj)
    for i in range(1, n):
        tot = score[:, None] - costs[idx[i]]
        back[i] = np.argmax(tot, axis=0)
        score = tot[back[i], cols] + un[i]
    path = np.zeros(n, dtype=np.int64)
    path[-1] = int(np.argmax(score))
    total = float(score[path[-1]])
    for i in range(n - 1, 0, -1):
        path[i - 1] = back[i, path[i]]
    return path[pad : pad + w], total


def _tan_elevation(uv: np.ndarray, pano: Equirectangular, rot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ground rays of pixels (N, 3) and tan of their elevation (N,)."""
    r = _ground_rays(np.nan_to_num(uv, nan=0.0), pano, rot)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = r[:, 2] / np.hypot(r[:, 0], r[:, 1])
    return r, np.where(np.isfinite(uv).all(axis=1), t, np.nan)


def floor_below_ceiling(
    ceiling_uv: np.ndarray, k: float, pano: Equirectangular, rot: np.ndarray
) -> np.ndarray:
    """(N, 2) floor-wall pixels under ceiling-wall pixels of the same wall, for ratio *k*.

    A ceiling point at elevation ``psi`` is ``k / tan(psi)`` camera heights away
    horizontally; the floor point below it is one camera height down.
    """
    r, t = _tan_elevation(ceiling_uv, pano, rot)
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.where(t > 1e-6, k / t, np.nan)
        hor = r[:, :2] / np.hypot(r[:, 0], r[:, 1])[:, None]
    g = np.concatenate([hor * d[:, None], -np.ones((d.size, 1))], axis=1)
    out = pano.project(g @ rot)
    out[~np.isfinite(d)] = np.nan
    return out


def refine_ratio(
    k: float,
    ceiling_rows: np.ndarray,
    floor_rows: np.ndarray,
    floor_w: np.ndarray,
    pano: Equirectangular,
    rot: np.ndarray,
) -> float:
    """Mode of ``tan(psi) / tan(phi)`` near *k* (25 %): each column's ceiling point, its floor candidates."""
    w = pano.width
    u = np.arange(w, dtype=np.float64)
    _, tc = _tan_elevation(np.stack([u, ceiling_rows], axis=1), pano, rot)
    uu = np.broadcast_to(u[:, None], floor_rows.shape).reshape(-1)
    _, tf = _tan_elevation(np.stack([uu, floor_rows.reshape(-1)], axis=1), pano, rot)
    with np.errstate(invalid="ignore", divide="ignore"):
        lk = np.log(tc[:, None]) - np.log(-tf.reshape(floor_rows.shape))
    lo = math.log(k)
    win = 0.25
    ok = np.isfinite(lk) & (np.abs(lk - lo) < win)
    if not ok.any():
        return k
    hist, edges = np.histogram(lk[ok], bins=int(800 * win), range=(lo - win, lo + win), weights=floor_w[ok])
    hist = np.convolve(hist, np.exp(-0.5 * (np.arange(-6, 7) / 2.0) ** 2), "same")
    i = int(np.argmax(hist))
    return math.exp(0.5 * (edges[i] + edges[i + 1]))


def room_boundaries(
    grad: np.ndarray, thr: float, pole_rows: int, pitch: float, roll: float, yaw: float
) -> tuple[np.ndarray, np.ndarray, float] | None:
    """Floor and ceiling boundary pixels chosen by the Manhattan room hypotheses.

    Returns ``(floor_uv (N, 2), ceiling_uv (M, 2), k)``, or None when no ceiling
    ratio or no wall is found. Floor pixels hidden behind furniture are placed
    under the ceiling pixel of the same column (:func:`floor_below_ceiling`).
    """
    h, w = grad.shape
    pano = Equirectangular(w, h)
    (fr, fw), (cr, cw) = candidates(grad, thr, pole_rows)
    rot = rotation_ground_from_camera(pitch, roll)
    qf = _points(fr, pano, rot, yaw, up=False)
    qc = _points(cr, pano, rot, yaw, up=True)
    best: tuple[float, float, list[tuple[int, float]], np.ndarray, np.ndarray, np.ndarray] | None = None
    for k in ceiling_ratios(qf, fw, qc, cw):
        walls = wall_hypotheses(qf, fw, qc, cw, k)
        if not walls:
            continue
        pf = predicted_rows(walls, -1.0, pano, rot, yaw)
        pc = predicted_rows(walls, k, pano, rot, yaw)
        unary = support(pf, fr, fw) + _CEILING_WEIGHT * support(pc, cr, cw)
        path, score = choose_walls(unary, pf, pc)
        if best is None or score > best[0]:
            best = (score, k, walls, pf, pc, path)
    if best is None:
        return None
    _, k, walls, pf, pc, path = best
    u = np.arange(w)
    path, joins, mids, inferred = outline_path(path, walls, pano, yaw, max(3, w // 64))
    joining = np.where(inferred, path - len(walls), -1)  # which joining wall, per column
    path = np.where(inferred | (path < 0), len(walls), path)  # no wall (or a joining wall): NaN rows
    pf = np.concatenate([pf, np.full((w, 1), np.nan)], axis=1)
    pc = np.concatenate([pc, np.full((w, 1), np.nan)], axis=1)

    def nearest(pred: np.ndarray, rows: np.ndarray, tol: float) -> np.ndarray:
        d = np.nan_to_num(np.abs(rows - pred[:, None]), nan=np.inf)
        i = np.argmin(d, axis=1)
        return np.where(d[u, i] <= tol, rows[u, i], np.nan)

    cv = nearest(pc[u, path], cr, 2.5)
    k = refine_ratio(k, cv, fr, fw, pano, rot)
    ceiling_uv = np.stack([u.astype(np.float64), cv], axis=1)
    below = floor_below_ceiling(ceiling_uv, k, pano, rot)
    seen = nearest(below[:, 1], fr, 1.5)  # the floor edge where it is not hidden
    fv = np.where(np.isfinite(seen), seen, nearest(pf[u, path], fr, 2.5))
    floor_uv = np.stack([u.astype(np.float64), fv], axis=1)
    hidden = ~np.isfinite(fv) & np.isfinite(below).all(axis=1)
    floor_uv = np.concatenate([floor_uv[np.isfinite(fv)], below[hidden]])
    ceiling_uv = ceiling_uv[np.isfinite(cv)]
    if joins:
        floor_uv, ceiling_uv = _with_joining_walls(
            floor_uv, ceiling_uv, joins, mids, joining, k, pano, rot, yaw
        )
    return floor_uv, ceiling_uv, k


def _runs(lab: np.ndarray) -> list[tuple[int, int, int]]:
    """Circular runs ``(start, length, label)`` of a (W,) label array."""
    w = lab.size
    change = np.flatnonzero(lab != np.roll(lab, 1))
    if change.size == 0:
        return [(0, w, int(lab[0]))]
    ends = np.roll(change, -1)
    return [(int(s), int((e - s - 1) % w) + 1, int(lab[s])) for s, e in zip(change, ends, strict=True)]


def outline_path(
    path: np.ndarray, walls: list[tuple[int, float]], pano: Equirectangular, yaw: float, min_run: int
) -> tuple[np.ndarray, list[tuple[int, float]], list[float], np.ndarray]:
    """The chosen walls as a rectilinear outline, with a joining wall at each step between parallel walls.

    The dynamic programme may choose two parallel walls on one side next to
    each other: the two arms of an L (or a recess) whose joining wall it did
    not see, since a wall seen nearly edge-on has a boundary too steep for a
    vertical gradient. That joining wall can be seen from the camera only when
    the near wall lies wholly to one side of the camera's perpendicular to it
    (its points' coordinate along the wall has one sign, for 90 % of them) and
    the step is at the near wall's end closer to that perpendicular; its
    offset is then the near wall's corner there. Otherwise the step is an
    occluding edge (a door opening, a wall seen past furniture) and the far
    run is dropped. Runs shorter than *min_run* columns are dropped, and two
    neighbouring runs on one side less than 10 % apart are one wall. A step
    gets its joining wall when both its runs are at least ``W / 16`` columns
    long and the joining wall spans at least 8 columns (fewer make no wall in
    :func:`camrange.omni.layout.estimate_layout`).

    Parameters
    ----------
    path : numpy.ndarray, shape (W,), int
        The wall chosen per column (:func:`choose_walls`).
    walls : list of (int, float)
        ``(axis, offset)`` of each wall, at unit camera height.
    pano : Equirectangular
        The panorama's camera.
    yaw : float
        Room yaw (rad) of the Manhattan frame.
    min_run : int
        Shortest run kept (columns).

    Returns
    -------
    path : numpy.ndarray, shape (W,), int
        With no step joined, *path* unchanged (a convex room, as before);
        otherwise the cleaned path: -1 for dropped columns, ``len(walls) + i``
        for the columns of joining wall ``i``.
    joins : list of (int, float)
        The joining walls ``(axis, offset)``.
    mids : list of float
        Each joining wall's middle along its own line (the mean of the two arms' offsets).
    inferred : numpy.ndarray, shape (W,), bool
        The joining walls' columns (between their two corners).
    """
    w = pano.width
    lab = path.astype(np.int64).copy()
    dirm = _column_directions(pano, yaw)

    def perp(j: int, idx: np.ndarray) -> np.ndarray:
        ax, c = walls[j]
        return c / dirm[idx, ax] * dirm[idx, 1 - ax]

    def same_side(a: int, b: int) -> bool:
        return walls[a][0] == walls[b][0] and walls[a][1] * walls[b][1] > 0

    def seg(s: int, n: int) -> np.ndarray:
        return (s + np.arange(n)) % w

    def visible_step(near: tuple[int, int, int], at_start: bool) -> float | None:
        idx = seg(near[0], near[1])
        p = perp(near[2], idx)
        sgn = np.sign(np.median(p))
        if np.mean(np.sign(p) == sgn) < 0.9:
            return None
        end, other = (p[0], p[-1]) if at_start else (p[-1], p[0])
        return float(end) if abs(end) < abs(other) else None

    for _ in range(50):
        changed = False
        for s, n, j in _runs(lab):
            if j >= 0 and n < min_run:
                lab[seg(s, n)] = -1
                changed = True
        runs = [r for r in _runs(lab) if r[2] >= 0]
        m = len(runs)
        if m < 2:
            break
        for i in range(m):
            a, b = runs[i], runs[(i + 1) % m]
            if a[2] != b[2] and same_side(a[2], b[2]):
                ca, cb = abs(walls[a[2]][1]), abs(walls[b[2]][1])
                if abs(math.log(ca / cb)) < 0.1:  # one wall
                    keep, drop = (a, b) if a[1] >= b[1] else (b, a)
                    lab[seg(drop[0], drop[1])] = keep[2]
                    changed = True
                    break
                near, far, at_start = (a, b, False) if ca < cb else (b, a, True)
                if visible_step(near, at_start) is None:  # seen past an occluding edge
                    lab[seg(far[0], far[1])] = -1
                    changed = True
                    break
        if not changed:
            break
    inferred = np.zeros(w, dtype=bool)
    joins: list[tuple[int, float]] = []
    mids: list[float] = []
    runs = [r for r in _runs(lab) if r[2] >= 0]
    m = len(runs)
    for i in range(m if m > 1 else 0):
        a, b = runs[i], runs[(i + 1) % m]
        if a[2] == b[2] or not same_side(a[2], b[2]):
            continue
        ca, cb = abs(walls[a[2]][1]), abs(walls[b[2]][1])
        near, far, at_start = (a, b, False) if ca < cb else (b, a, True)
        x0 = visible_step(near, at_start)
        if x0 is None or min(near[1], far[1]) < w // 16:
            continue
        ax = walls[near[2]][0]
        corners = np.zeros((2, 2))
        corners[:, 1 - ax] = x0
        corners[:, ax] = [walls[near[2]][1], walls[far[2]][1]]
        g = corners @ _rot2(yaw).T
        uc = pano.pixels_of_lonlat(np.stack([np.arctan2(g[:, 0], g[:, 1]), np.zeros(2)], axis=1))[:, 0]
        lo, hi = np.sort(uc)
        if hi - lo > w / 2:
            lo, hi = hi, lo + w
        span = np.arange(math.ceil(lo), math.floor(hi) + 1) % w
        if span.size < 8:
            continue
        joins.append((1 - ax, x0))
        mids.append(0.5 * (walls[near[2]][1] + walls[far[2]][1]))
        lab[span] = len(walls) + len(joins) - 1
        inferred[span] = True
    if not joins:
        return path, joins, mids, inferred
    return lab, joins, mids, inferred


def _floor_yaw(floor_uv: np.ndarray, pano: Equirectangular, rot: np.ndarray) -> float:
    """The Manhattan yaw the room fit reads from floor pixels (its own estimator, same weights)."""
    r = _ground_rays(floor_uv, pano, rot)
    with np.errstate(divide="ignore", invalid="ignore"):
        p = r[:, :2] / -r[:, 2:3]
    ok = np.isfinite(p).all(axis=1) & (r[:, 2] < -1e-9)
    p = p[ok][np.argsort(np.arctan2(p[ok, 0], p[ok, 1]))]
    if p.shape[0] < 3:
        return 0.0
    return _dominant_yaw(p, 1.0 / _sigma(np.hypot(p[:-1, 0], p[:-1, 1]), 1.0) ** 2)


def _with_joining_walls(
    floor_uv: np.ndarray,
    ceiling_uv: np.ndarray,
    joins: list[tuple[int, float]],
    mids: list[float],
    joining: np.ndarray,
    k: float,
    pano: Equirectangular,
    rot: np.ndarray,
    yaw: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The boundary pixels with the predicted rows of the joining walls added (columns *joining*).

    A joining wall seen nearly edge-on has a boundary that runs nearly vertically
    in the panorama, where a vertical gradient finds no edge, so its rows are
    predicted. The room fit takes its axes from the directions between the floor
    points, which may differ from the segments' by a fraction of a degree; a wall
    drawn in the segments' axes would then be a slanted line of points, which the
    fit drops. So the wall is redrawn in the axes the fit reads from the points
    (twice: its own points count).
    """
    u = np.arange(pano.width, dtype=np.float64)
    cols = np.arange(pano.width)
    fit_yaw = yaw
    f_out, c_out = floor_uv, ceiling_uv
    for _ in range(2):
        moved = []
        for (ax, x0), mid in zip(joins, mids, strict=True):
            q = np.zeros(2)
            q[ax], q[1 - ax] = x0, mid
            g = q @ _rot2(yaw).T  # segments' Manhattan frame -> ground
            moved.append((ax, float((g @ _rot2(-fit_yaw).T)[ax])))
        j = np.maximum(joining, 0)
        fj = predicted_rows(moved, -1.0, pano, rot, fit_yaw)[cols, j]
        cj = predicted_rows(moved, k, pano, rot, fit_yaw)[cols, j]
        fs, cs = (joining >= 0) & np.isfinite(fj), (joining >= 0) & np.isfinite(cj)
        f_out = np.concatenate([floor_uv, np.stack([u[fs], fj[fs]], 1)])
        c_out = np.concatenate([ceiling_uv, np.stack([u[cs], cj[cs]], 1)])
        fit_yaw = _floor_yaw(f_out, pano, rot)
    return f_out, c_out
