"""Corridor and room dimensions from one equirectangular panorama (the geometric method).

camrange's replacement for the 360-degree paper's regression
(shared/docs/method.md part B, "Doing it properly"). Every pixel of an
equirectangular panorama is a direction. With the camera ``h_c`` above the
floor, a floor-wall boundary pixel seen at depression angle ``phi`` lies at
the horizontal distance ``d = h_c / tan(phi)``; the ceiling-wall boundary above
it, at elevation ``psi``, is ``d * tan(psi)`` above the camera. Walls are
fitted to the floor-boundary points in the ground plane under the
Manhattan-world assumption (all walls along two perpendicular directions):

1. floor-boundary pixels -> ground-plane points (camera at the origin);
2. dominant orientation from the directions between neighbouring points
   (peak of a histogram of ``4 * angle``, refined by a circular mean);
3. each point's local direction says whether it lies on an ``x = c`` or a
   ``y = c`` wall of that frame; the offsets ``c`` of each class are split into
   walls at gaps and each wall is a weighted least-squares line (weights from
   the distance error of one pixel row, ``(h^2 + d^2) / h`` per radian), with
   3-sigma outlier rejection (the robust step);
4. camera tilt: when both wall directions are seen (>= 3 walls), a small pitch
   and roll (and the yaw) are refined by non-linear least squares (robust
   soft-L1 loss) so that the floor points lie on axis-aligned lines and the
   ceiling points at one height - a tilted camera bends parallel walls
   together and tips the ceiling, so the floor plane is recovered from the
   boundary points alone; refinement and wall assignment alternate three
   times (up to 15 deg of tilt; otherwise only the yaw is refined);
5. visibility: walls are accepted strongest first, and only if a convex room
   could show them - a line behind an accepted wall along its own rays, or in
   front of an accepted wall's points, is an edge of something else (a window
   sill, a door frame, a floor pattern) and its points are dropped; unless the
   points outline a non-convex rectilinear room seen whole (an L, a recess):
   in longitude order they run along one wall after another, consecutive
   walls perpendicular (every joining wall seen), the corners go once around
   the camera and no wall is shorter than 0.2 camera heights; then all the
   outline's walls are kept, and the room's width and length are those of
   its bounding box, as for annotated corners (a sill's line is parallel to
   the wall on both sides of it, so it outlines nothing);
6. ceiling: each ceiling point takes its horizontal distance from the wall
   fitted below it (same longitude) and gives ``d * tan(psi)``; their
   weighted robust mean is the camera-ceiling distance.

Annotated room corners (LayoutMP3D / PanoAnnotator) skip steps 2-3: the walls
are the polygon edges between consecutive corners.

Frames: the ground frame of :class:`camrange.camera.Pose` (x right, y forward,
z up, origin below the camera); panorama pixels as
:class:`camrange.camera.Equirectangular` (column ``u`` = longitude, 0 at the
image centre, row ``v`` = latitude, pixel centres at integers).

Everything is computed for a unit camera height and scaled at the end, so the
same code answers the inverse question: given the room height instead of the
camera height, ``h_c = H / (1 + k)`` with ``k`` the unit-height camera-ceiling
distance (:func:`estimate_layout` with ``room_height_m``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from camrange.camera import Equirectangular, Pose
from camrange.camera._math import whole_pixels
from camrange.camera.pose import MAX_HEIGHT_M, rotation_ground_from_camera
from camrange.errors import CamrangeError, check_shape, is_real_number

__all__ = ["Boundaries", "RoomLayout", "Wall", "estimate_layout", "floor_points_m", "predicted_boundaries"]

_MAX_TILT_DEG = 15.0
_MIN_WALL_POINTS = 8  # fewer points than this do not make a wall (corner artefacts)
_MIN_RUN_POINTS = 3  # a shorter run of one wall's points between others' is corner noise
_MIN_STEP = 0.2  # camera heights (0.32 m at 1.6 m): a non-convex room's shortest wall; less is a door reveal


@dataclass(frozen=True, eq=False)
class Boundaries:
    """Floor-wall and ceiling-wall boundary pixels of one equirectangular panorama.

    Parameters
    ----------
    floor_uv : numpy.ndarray, shape (N, 2)
        Pixels ``(u, v)`` on the floor-wall boundary (px, pixel centres at integers).
        Stored as a read-only float64 copy; an empty array of any shape is ``(0, 2)``.
    ceiling_uv : numpy.ndarray, shape (M, 2)
        Pixels on the ceiling-wall boundary; may be empty (no height then). Copied likewise.
    width, height : int
        Panorama size (px), 2:1: whole numbers (``2048.0`` is stored as ``2048``).
    source : str
        Where they came from (``mask``, ``corners``, ``csv``, ``auto``, ...).
    corners : bool
        ``True`` when the points are room corners in order around the room
        (``floor_uv[i]`` and ``ceiling_uv[i]`` the same corner): the walls are
        then the polygon edges instead of a fit.
    confidence : float
        The source's own confidence in [0, 1] (1 for annotations and masks).

    Raises
    ------
    ValueError
        A point array not of shape ``(N, 2)`` (naming it), a confidence outside [0, 1],
        a *width* or *height* that is not a positive whole number of pixels (16.5).
    TypeError
        A *width* or *height* that is not a number (a bool, a str), naming it.
    CamrangeError
        A panorama size not 2:1, corners without one ceiling corner per floor corner.
    """

    floor_uv: np.ndarray
    ceiling_uv: np.ndarray
    width: int
    height: int
    source: str = "points"
    corners: bool = False
    confidence: float = 1.0

    def __post_init__(self) -> None:
        for name in ("floor_uv", "ceiling_uv"):
            a = np.array(getattr(self, name), dtype=np.float64, order="C")  # a copy: never alias the caller's
            if a.size == 0:
                a = a.reshape(0, 2)
            if a.ndim != 2:
                raise ValueError(f"{name}: expected shape (N, 2), got {a.shape}")
            check_shape(name, a, (None, 2))
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        for name in ("width", "height"):  # as Equirectangular takes them: 2048.0 is 2048, True is refused
            object.__setattr__(self, name, whole_pixels(name, getattr(self, name)))
        if self.width != 2 * self.height:
            raise CamrangeError(f"an equirectangular panorama must be 2:1, got {self.width}x{self.height}")
        if self.corners and self.ceiling_uv.shape[0] not in (0, self.floor_uv.shape[0]):
            raise CamrangeError("corner boundaries need one ceiling corner per floor corner")
        if not 0.0 <= self.confidence <= 1.0:
            raise ValueError(f"confidence must be in [0, 1], got {self.confidence}")

    @property
    def camera(self) -> Equirectangular:
        """The panorama's camera model."""
        return Equirectangular(self.width, self.height)


@dataclass(frozen=True)
class Wall:
    """One fitted wall: a vertical plane seen from the camera.

    Parameters
    ----------
    distance_m : float
        Perpendicular horizontal distance from the camera to the wall plane (m).
    bearing_deg : float
        Direction of the perpendicular foot, ground frame: 0 = camera forward
        (the panorama centre), + to the right, in (-180, 180].
    points : int
        Boundary points supporting it.
    rms_m : float
        RMS distance of those points from the line (m).
    """

    distance_m: float
    bearing_deg: float
    points: int
    rms_m: float


@dataclass(frozen=True, eq=False)
class RoomLayout:
    """The room measured from one panorama.

    Parameters
    ----------
    camera_height_m : float
        Camera above the floor (m), given or (with ``room_height_m``) solved.
    camera_ceiling_m : float
        Camera below the ceiling (m); NaN without ceiling boundary points.
    height_m : float
        Floor-to-ceiling height ``camera_height_m + camera_ceiling_m`` (m).
    width_m : float
        Extent across the room between the two walls of the narrower complete
        pair (m); for a corridor, its width. NaN if no pair of opposite walls is seen.
        With a :attr:`footprint_m` (annotated corners, a non-convex room's fitted
        outline): the narrower side of the footprint's bounding box in the room's axes.
    length_m : float
        Extent along the other direction (m), NaN unless both end walls are seen
        (with a footprint, the longer side of its bounding box).
    walls : tuple of Wall
        Fitted walls, sorted by bearing.
    pitch_deg, roll_deg : float
        Camera tilt found from the boundary points (:class:`~camrange.camera.Pose`
        convention); 0 when not estimated.
    yaw_deg : float
        Bearing (deg, + to the right as :class:`~camrange.camera.Pose` yaw) of
        the room's Manhattan axes: the room's "forward" axis points
        ``yaw_deg`` right of the panorama centre (defined modulo 90 deg).
    confidence : float
        In [0, 1]: the source's confidence times the mean inlier fraction of the
        floor and the ceiling points (the ceiling counts 0 when absent).
    floor_inliers, ceiling_inliers : numpy.ndarray, shape (N,), (M,), bool
        Which boundary points the fit kept.
    footprint_m : numpy.ndarray, shape (K, 2), optional
        The room polygon ``(x, y)`` (m, ground frame) for corner layouts and for
        fitted walls that outline a non-convex room (an L, a recess; its corners
        in longitude order); None for other fitted walls (then the room is taken
        as the convex region the wall lines enclose).
    """

    camera_height_m: float
    camera_ceiling_m: float
    height_m: float
    width_m: float
    length_m: float
    walls: tuple[Wall, ...]
    pitch_deg: float
    roll_deg: float
    yaw_deg: float
    confidence: float
    floor_inliers: np.ndarray = field(repr=False)
    ceiling_inliers: np.ndarray = field(repr=False)
    footprint_m: np.ndarray | None = field(default=None, repr=False)

    @property
    def wall_distances_m(self) -> tuple[float, ...]:
        """Perpendicular distance to each wall (m), in the order of :attr:`walls`."""
        return tuple(w.distance_m for w in self.walls)

    def to_dict(self) -> dict[str, object]:
        """The JSON keys of ``camrange layout --json``, as plain JSON values.

        A quantity not measured (NaN: no ceiling points, no pair of opposite
        walls) is ``None``, so that ``json.dumps(layout.to_dict())`` is strict JSON.
        """
        return {
            "width_m": _json_float(self.width_m),
            "height_m": _json_float(self.height_m),
            "length_m": _json_float(self.length_m),
            "wall_distances_m": [_json_float(d) for d in self.wall_distances_m],
            "camera_height_m": _json_float(self.camera_height_m),
            "camera_ceiling_m": _json_float(self.camera_ceiling_m),
            "confidence": _json_float(self.confidence),
            "pitch_deg": _json_float(self.pitch_deg),
            "roll_deg": _json_float(self.roll_deg),
            "yaw_deg": _json_float(self.yaw_deg),
            "walls": [
                {k: v if isinstance(v, int) else _json_float(v) for k, v in vars(w).items()}
                for w in self.walls
            ],
        }


def _json_float(value: float) -> float | None:
    """A finite float as itself, NaN and infinities as ``None`` (JSON null)."""
    value = float(value)
    return value if math.isfinite(value) else None


# --------------------------------------------------------------------------- geometry


def _ground_rays(uv: np.ndarray, pano: Equirectangular, rotation: np.ndarray) -> np.ndarray:
    return pano.unproject(uv) @ rotation.T


def floor_points_m(
    floor_uv: np.ndarray, pano: Equirectangular, camera_height_m: float, pose: Pose | None = None
) -> np.ndarray:
    """Ground-plane points ``(x, y)`` (m) of floor pixels: ``d = h_c / tan(phi)`` along the ray.

    Parameters
    ----------
    floor_uv : numpy.ndarray, shape (N, 2)
        Pixels (px).
    pano : Equirectangular
    camera_height_m : float
        Camera height (m), > 0.
    pose : Pose, optional
        Camera tilt (``height_m`` is ignored); level by default.

    Returns
    -------
    numpy.ndarray, shape (N, 2)
        Ground frame, camera at the origin; NaN for pixels at or above the horizon.

    Examples
    --------
    >>> pano = Equirectangular(360, 180)
    >>> uv = pano.pixels_of_lonlat(np.array([0.0, -np.pi / 4]))  # 45 deg down, straight ahead
    >>> floor_points_m(uv, pano, 1.6).round(6).tolist()
    [0.0, 1.6]
    """
    rot = (pose or Pose(1.0)).replace(height_m=1.0).rotation
    r = _ground_rays(np.asarray(floor_uv, dtype=np.float64), pano, rot)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(r[..., 2] < -1e-9, camera_height_m / -r[..., 2], np.nan)
    return r[..., :2] * t[..., None]


def _rot2(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s], [s, c]])


def _sigma(d: np.ndarray, h: float) -> np.ndarray:
    # distance error of one radian of depression error: d(h/tan phi)/dphi = (h^2 + d^2) / h
    return (h * h + d * d) / h


def _sigma_xy(q: np.ndarray, h: float) -> np.ndarray:
    # (N, 2): error of each coordinate; the error is along the ray, so coordinate k gets |q_k| / d of it
    d = np.hypot(q[:, 0], q[:, 1])
    dd = np.where(np.isfinite(d) & (d > 0), d, 1.0)
    return _sigma(dd, h)[:, None] * np.maximum(np.abs(np.nan_to_num(q)) / dd[:, None], 0.05)


def _dominant_yaw(p: np.ndarray, w: np.ndarray) -> float:
    """Manhattan orientation (rad, in [-pi/4, pi/4)) of point-to-point directions."""
    step = np.diff(p, axis=0)
    ok = np.isfinite(step).all(axis=1) & (np.hypot(*step.T) > 0)
    if ok.sum() < 1:
        return 0.0
    ang = np.arctan2(step[ok, 1], step[ok, 0]) * 4.0
    wt = w[ok]
    hist, edges = np.histogram(np.mod(ang, 2 * np.pi), bins=72, range=(0, 2 * np.pi), weights=wt)
    peak = 0.5 * (edges[np.argmax(hist)] + edges[np.argmax(hist) + 1])
    near = np.abs(np.angle(np.exp(1j * (ang - peak)))) < np.radians(40.0)
    z = np.sum(wt[near] * np.exp(1j * ang[near]))
    return float(np.angle(z) / 4.0)


@dataclass
class _Fit:
    axis: np.ndarray  # (N,) 0: wall x = c, 1: wall y = c, -1 unassigned
    wall: np.ndarray  # (N,) wall index or -1
    walls: list[tuple[int, float]]  # (axis, offset) in the Manhattan frame
    outline: list[int] | None = None  # walls in longitude order around a non-convex room seen whole


def _assign(q: np.ndarray, sig: np.ndarray, order: np.ndarray, pix: float, visible: bool = True) -> _Fit:
    """Classify Manhattan-frame points q (N, 2) onto axis-aligned walls (pix: one row in rad)."""
    n = q.shape[0]
    axis = np.full(n, -1)
    # local direction from neighbours in longitude order (closed loop around the panorama)
    qs = q[order]
    fwd = np.roll(qs, -1, axis=0) - qs
    bwd = qs - np.roll(qs, 1, axis=0)
    for step in (fwd, bwd):
        along_x = np.abs(step[:, 0]) > 2.0 * np.abs(step[:, 1])  # moving along x: wall y = c
        along_y = np.abs(step[:, 1]) > 2.0 * np.abs(step[:, 0])
        a = np.where(along_x, 1, np.where(along_y, 0, -1))
        cur = axis[order]
        axis[order] = np.where(cur == -1, a, np.where((a != -1) & (a != cur), -2, cur))
    axis[axis == -2] = -1
    wall = np.full(n, -1)
    walls: list[tuple[int, float]] = []
    for ax in (0, 1):
        idx = np.flatnonzero(axis == ax)
        if idx.size == 0:
            continue
        vals = q[idx, ax]
        srt = np.argsort(vals)
        v = vals[srt]
        tol = 0.05 + 0.04 * np.abs(v[:-1]) + 3.0 * pix * sig[idx, ax][srt][:-1]
        cuts = np.flatnonzero(np.diff(v) > tol)
        groups = np.split(idx[srt], cuts + 1)
        for g in groups:
            if g.size < _MIN_WALL_POINTS:
                continue
            walls.append((ax, 0.0))
            wall[g] = len(walls) - 1
    fit = _Fit(axis, wall, walls)
    for _ in range(3):  # weighted lines, 3-sigma rejection, reassignment to the nearest wall
        _refit(q, sig, fit, pix)
        counts = np.bincount(fit.wall[fit.wall >= 0], minlength=len(fit.walls))
        keep = [k for k in range(len(fit.walls)) if counts[k] >= _MIN_WALL_POINTS]
        if len(keep) < len(fit.walls):
            remap = np.full(len(fit.walls) + 1, -1)
            remap[keep] = np.arange(len(keep))
            fit.wall = remap[fit.wall]
            fit.walls = [fit.walls[k] for k in keep]
    _refit(q, sig, fit, pix)
    if visible:
        _visible_walls(q, fit, pix)
    _refit(q, sig, fit, pix)
    if fit.outline is not None and not all(math.isfinite(fit.walls[k][1]) for k in fit.outline):
        fit.outline = None
    return fit


def _hits(q: np.ndarray, walls: list[tuple[int, float]]) -> np.ndarray:
    """(N, K) distance along each point's horizontal ray to each wall line (inf if not hit)."""
    d = np.hypot(q[:, 0], q[:, 1])
    dd = np.where(d > 0, d, 1.0)
    out = np.full((q.shape[0], len(walls)), np.inf)
    for k, (ax, c) in enumerate(walls):
        comp = q[:, ax] / dd
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(comp * c > 0, c / comp, np.inf)
        out[:, k] = np.where(np.isfinite(c) & (t > 0), t, np.inf)
    return out


def _visible_walls(q: np.ndarray, fit: _Fit, pix: float) -> None:
    """Keep the walls a convex room can show: strongest first, none hiding another's points.

    A fake wall (a window sill, a door frame, a floor pattern) either lies behind
    a real wall along its own rays, or in front of the points of a real one.
    The walls of a non-convex room seen whole (:func:`_outline`) are kept
    instead when they include the convex room's walls and add some.
    """
    if len(fit.walls) < 2:
        return
    d = np.hypot(q[:, 0], q[:, 1])
    tol = 0.01 * d + 3.0 * pix * _sigma(np.where(d > 0, d, 1.0), 1.0)
    hits = _hits(q, fit.walls)
    support = np.bincount(fit.wall[fit.wall >= 0], minlength=len(fit.walls))
    accepted: list[int] = []
    for k in np.argsort(-support, kind="stable"):
        own = fit.wall == k
        if not own.any():
            continue
        trial = [*accepted, int(k)]
        nearest = hits[:, trial].min(axis=1)
        own_ok = np.mean(hits[own, k] <= nearest[own] + tol[own])
        others = np.isin(fit.wall, accepted)
        hidden = np.mean(hits[others, k] < d[others] - tol[others]) if others.any() else 0.0
        if own_ok > 0.5 and hidden < 0.05:
            accepted.append(int(k))
    outline = _outline(q, fit, pix)
    non_convex = outline is not None and set(accepted) < set(outline)
    keep = sorted(set(outline)) if outline is not None and non_convex else sorted(accepted)
    remap = np.full(len(fit.walls) + 1, -1)
    remap[keep] = np.arange(len(keep))
    fit.wall = remap[fit.wall]
    fit.walls = [fit.walls[k] for k in keep]
    fit.outline = [int(remap[k]) for k in outline] if outline is not None and non_convex else None


def _outline(q: np.ndarray, fit: _Fit, pix: float) -> list[int] | None:
    """The walls of a rectilinear room seen whole, in longitude order, or None.

    The assigned points, in longitude order, fall into runs of one wall each
    (runs of fewer than ``_MIN_RUN_POINTS`` points are corner noise and left
    out). They outline a room when consecutive runs are perpendicular walls
    (every joining wall seen), their corners (the intersections of
    consecutive walls) go once around the camera in longitude order with each
    wall less than 180 deg wide, no wall is shorter than ``_MIN_STEP`` camera
    heights, and at least 95 % of the points lie on the wall the outline
    shows at their longitude (within three pixels of a corner, either one).
    A sill, a door frame or a floor pattern in front of a wall or behind it
    is parallel to the wall on both sides of it, so it outlines nothing. A
    wall may show twice (both sides of a recess).
    """
    own = np.flatnonzero(fit.wall >= 0)
    if own.size < 4 * _MIN_RUN_POINTS:
        return None
    lon = np.arctan2(q[own, 0], q[own, 1])
    srt = np.argsort(lon)
    lon, lab = lon[srt], fit.wall[own][srt]
    first = np.flatnonzero(lab != np.roll(lab, 1))
    if first.size == 0:
        return None
    lab_c = np.roll(lab, -first[0])  # starts at a change of wall, so no run wraps around
    start = np.flatnonzero(lab_c != np.roll(lab_c, 1))
    size = np.diff(np.r_[start, lab_c.size])
    runs = lab_c[start[size >= _MIN_RUN_POINTS]]
    runs = runs[runs != np.roll(runs, 1)] if runs.size > 1 else runs  # rejoin runs split by noise
    m = runs.size
    if m < 4:
        return None
    axis = np.array([fit.walls[k][0] for k in runs])
    nxt = np.roll(np.arange(m), -1)
    if np.any(axis == axis[nxt]):
        return None
    corner = _outline_corners(fit.walls, runs.tolist())
    if not np.isfinite(corner).all():
        return None
    theta = np.arctan2(corner[:, 0], corner[:, 1])
    span = np.mod(theta - np.roll(theta, 1), 2 * np.pi)  # run i lies between corners i - 1 and i
    length = np.hypot(*(corner - np.roll(corner, 1, axis=0)).T)
    if not (np.all((span > 0) & (span < np.pi)) and abs(span.sum() - 2 * np.pi) < 1e-6):
        return None
    if np.any(length < _MIN_STEP):
        return None
    # the run each point's longitude falls in, measured from the corner before run 0
    rel = np.mod(lon - theta[-1], 2 * np.pi)
    ends = np.cumsum(span)
    e = np.minimum(np.searchsorted(ends, rel), m - 1)
    tol = 3.0 * pix
    before = rel - np.r_[0.0, ends[:-1]][e] < tol
    after = ends[e] - rel < tol
    ok = (runs[e] == lab) | (before & (runs[e - 1] == lab)) | (after & (runs[nxt[e]] == lab))
    if ok.mean() < 0.95:
        return None
    return [int(k) for k in runs]


def _outline_corners(walls: list[tuple[int, float]], outline: list[int]) -> np.ndarray:
    """(K, 2) Manhattan-frame corners of an outline of perpendicular walls: corner i joins walls i, i + 1.

    Its ``x`` is the offset of the ``x = c`` wall of the two, its ``y`` that of the ``y = c`` one.
    """
    axis = np.array([walls[k][0] for k in outline])
    off = np.array([walls[k][1] for k in outline])
    nxt = np.roll(off, -1)
    return np.where((axis == 0)[:, None], np.stack([off, nxt], 1), np.stack([nxt, off], 1))


def _refit(q: np.ndarray, sig: np.ndarray, fit: _Fit, pix: float) -> None:
    new: list[tuple[int, float]] = []
    for k, (ax, _) in enumerate(fit.walls):
        m = fit.wall == k
        w = 1.0 / sig[m, ax] ** 2
        c = float(np.sum(w * q[m, ax]) / np.sum(w)) if m.any() else math.nan
        new.append((ax, c))
    fit.walls = new
    if not new:
        return
    # residual of each point to each wall of its axis class, in units of its sigma
    best = np.full(q.shape[0], -1)
    best_r = np.full(q.shape[0], np.inf)
    for k, (ax, c) in enumerate(new):
        if not math.isfinite(c):
            continue
        r = np.abs(q[:, ax] - c) / sig[:, ax]
        take = ((fit.axis == ax) | (fit.axis == -1)) & (r < best_r)
        best[take], best_r[take] = k, r[take]
    # robust scale of the normalised residuals; keep points within 3 sigma (at least 1 mm/m)
    good = np.isfinite(best_r)
    scale = 1.4826 * float(np.median(best_r[good])) if good.any() else 0.0
    keep = good & (best_r <= max(3.0 * scale, pix))
    fit.wall = np.where(keep, best, -1)


def _ceiling_heights(
    ceiling_r: np.ndarray,
    floor_lon: np.ndarray,
    floor_wall: np.ndarray,
    walls: list[tuple[int, float]],
    yaw: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Per ceiling ray: horizontal distance to the wall below it and height above the camera."""
    n = ceiling_r.shape[0]
    d = np.full(n, np.nan)
    if n == 0 or not walls or floor_lon.size == 0:
        return d, d.copy()
    lon = np.arctan2(ceiling_r[:, 0], ceiling_r[:, 1])
    assigned = floor_wall >= 0
    if not assigned.any():
        return d, d.copy()
    flon, fw = floor_lon[assigned], floor_wall[assigned]
    srt = np.argsort(flon)
    flon, fw = flon[srt], fw[srt]
    pos = np.searchsorted(flon, lon)
    lo, hi = np.clip(pos - 1, 0, flon.size - 1), np.clip(pos, 0, flon.size - 1)
    gap_lo = np.abs(np.angle(np.exp(1j * (lon - flon[lo]))))
    gap_hi = np.abs(np.angle(np.exp(1j * (lon - flon[hi]))))
    # wrap-around neighbours
    gap_first = np.abs(np.angle(np.exp(1j * (lon - flon[0]))))
    gap_last = np.abs(np.angle(np.exp(1j * (lon - flon[-1]))))
    cand = np.stack([lo, hi, np.zeros_like(lo), np.full_like(lo, flon.size - 1)], axis=1)
    gaps = np.stack([gap_lo, gap_hi, gap_first, gap_last], axis=1)
    nearest = cand[np.arange(n), np.argmin(gaps, axis=1)]
    wall_idx = fw[nearest]
    hor = ceiling_r[:, :2] / np.hypot(ceiling_r[:, 0], ceiling_r[:, 1])[:, None]
    dirs = hor @ _rot2(-yaw).T
    ax = np.array([walls[k][0] for k in wall_idx])
    off = np.array([walls[k][1] for k in wall_idx])
    comp = dirs[np.arange(n), ax]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(comp * off > 0, off / comp, np.nan)
    tan_psi = ceiling_r[:, 2] / np.hypot(ceiling_r[:, 0], ceiling_r[:, 1])
    z = np.where(tan_psi > 0, t * tan_psi, np.nan)
    return t, z


def _robust_height(t: np.ndarray, z: np.ndarray) -> tuple[float, np.ndarray]:
    ok = np.isfinite(z) & np.isfinite(t)
    if not ok.any():
        return math.nan, ok
    # error of one radian of elevation: d(d tan psi)/dpsi = d / cos^2(psi) = (d^2 + z^2) / d
    sig = (t**2 + z**2) / np.where(ok, t, 1.0)
    med = float(np.median(z[ok]))
    res = np.abs(z - med) / sig
    scale = 1.4826 * float(np.median(res[ok]))
    keep = ok & (res <= max(3.0 * scale, 1e-4))
    w = 1.0 / sig[keep] ** 2
    return float(np.sum(w * z[keep]) / np.sum(w)), keep


def predicted_boundaries(layout: RoomLayout, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """Where the fitted room's floor-wall and ceiling-wall boundaries appear in the panorama.

    One sample per longitude of the levelled ground frame (``width`` of them):
    at bearing ``lambda`` the nearest fitted wall is at ``d(lambda)``; the
    boundary points ``(d, -h_c)`` and ``(d, camera_ceiling_m)`` are rotated
    into the (tilted) camera and projected.

    Returns
    -------
    floor_uv, ceiling_uv : numpy.ndarray, shape (width, 2)
        Pixels (px); NaN where no wall is hit (or no ceiling height is known).
    """
    pano = Equirectangular(width, height)
    u = np.arange(width, dtype=np.float64)
    lon = pano.lonlat(np.stack([u, np.full_like(u, (height - 1) / 2)], axis=-1))[:, 0]
    d = np.full(width, np.inf)
    if layout.footprint_m is not None:  # nearest crossing of each bearing with the polygon's edges
        a = layout.footprint_m
        e = np.roll(a, -1, axis=0) - a
        ray = np.stack([np.sin(lon), np.cos(lon)], axis=1)
        for k in range(a.shape[0]):
            den = ray[:, 0] * (-e[k, 1]) - ray[:, 1] * (-e[k, 0])
            with np.errstate(divide="ignore", invalid="ignore"):
                t = (a[k, 0] * (-e[k, 1]) - a[k, 1] * (-e[k, 0])) / den
                s = (ray[:, 0] * a[k, 1] - ray[:, 1] * a[k, 0]) / den
            hit = (np.abs(den) > 1e-12) & (t > 0) & (s >= -1e-9) & (s <= 1 + 1e-9)
            d = np.where(hit, np.minimum(d, t), d)
    else:
        for w in layout.walls:
            c = np.cos(lon - math.radians(w.bearing_deg))
            with np.errstate(divide="ignore"):
                d = np.minimum(d, np.where(c > 1e-6, w.distance_m / c, np.inf))
    d = np.where(np.isfinite(d), d, np.nan)
    rot = rotation_ground_from_camera(math.radians(layout.pitch_deg), math.radians(layout.roll_deg))
    out = []
    for z in (-layout.camera_height_m, layout.camera_ceiling_m):
        ground = np.stack([d * np.sin(lon), d * np.cos(lon), np.full_like(d, z)], axis=-1)
        out.append(pano.project(ground @ rot))  # ground -> camera is the transpose
    return out[0], out[1]


# --------------------------------------------------------------------------- the estimate


def _level_fit(
    b: Boundaries, rot: np.ndarray, yaw: float | None = None, visible: bool = True
) -> tuple[float, _Fit, np.ndarray, np.ndarray]:
    pano = b.camera
    p = _floor_rot(b.floor_uv, pano, rot)
    finite = np.isfinite(p).all(axis=1)
    d = np.hypot(p[:, 0], p[:, 1])
    sig_d = _sigma(np.where(finite, d, 1.0), 1.0)
    lon = np.arctan2(p[:, 0], p[:, 1])
    order = np.argsort(np.where(finite, lon, np.inf))[: int(finite.sum())]
    if yaw is None:
        yaw = _dominant_yaw(p[order], 1.0 / sig_d[order][:-1] ** 2) if order.size > 2 else 0.0
    q = p @ _rot2(-yaw).T
    sig = _sigma_xy(q, 1.0)
    fit = _assign(np.where(finite[:, None], q, 0.0), sig, order, math.pi / b.height, visible)
    fit.wall[~finite] = -1
    return yaw, fit, q, sig


def _floor_rot(uv: np.ndarray, pano: Equirectangular, rot: np.ndarray) -> np.ndarray:
    r = _ground_rays(uv, pano, rot)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(r[:, 2] < -1e-9, 1.0 / -r[:, 2], np.nan)
    return r[:, :2] * t[:, None]


def _tilt_residuals(x: np.ndarray, b: Boundaries, fit: _Fit, ceiling_weight: float) -> np.ndarray:
    pitch, roll, yaw = x
    rot = rotation_ground_from_camera(pitch, roll)
    pano = b.camera
    p = _floor_rot(b.floor_uv, pano, rot)
    q = p @ _rot2(-yaw).T
    d = np.hypot(p[:, 0], p[:, 1])
    sig = _sigma_xy(q, 1.0)
    res = []
    walls = []
    for k, (ax, _) in enumerate(fit.walls):
        m = fit.wall == k  # fixed assignment: the residual vector keeps its length
        ok = m & np.isfinite(d)
        if not ok.any():
            walls.append((ax, math.nan))
            res.append(np.zeros(int(m.sum())))
            continue
        w = 1.0 / sig[ok, ax] ** 2
        c = float(np.sum(w * q[ok, ax]) / np.sum(w))
        walls.append((ax, c))
        res.append(np.nan_to_num((q[m, ax] - c) / sig[m, ax], nan=0.0))
    if ceiling_weight > 0 and b.ceiling_uv.shape[0]:
        cr = _ground_rays(b.ceiling_uv, pano, rot)
        t, z = _ceiling_heights(cr, np.arctan2(p[:, 0], p[:, 1]), fit.wall, walls, yaw)
        ok = np.isfinite(z) & np.isfinite(t) & (t > 0)
        rc = np.zeros(z.shape[0])
        if ok.sum() > 2:
            zs = (t[ok] ** 2 + z[ok] ** 2) / t[ok]
            zm = float(np.median(z[ok]))
            rc[ok] = ceiling_weight * (z[ok] - zm) / zs
        res.append(rc)
    return np.concatenate(res) if res else np.zeros(1)


def _refine(
    b: Boundaries, fit: _Fit, yaw: float, tilt: bool, pitch0: float = 0.0, roll0: float = 0.0
) -> tuple[float, float, float] | None:
    """Least-squares (pitch, roll, yaw) - or yaw alone - making the walls straight and axis-aligned."""
    from scipy.optimize import least_squares

    axes = {ax for ax, _ in fit.walls}
    if tilt and (len(fit.walls) < 3 or axes != {0, 1}):
        return None
    lim = math.radians(_MAX_TILT_DEG)
    if tilt:
        x0, lo, hi = np.array([pitch0, roll0, yaw]), [-lim, -lim, yaw - 0.3], [lim, lim, yaw + 0.3]

        def fun(x: np.ndarray) -> np.ndarray:
            return _tilt_residuals(x, b, fit, 1.0)
    else:
        x0, lo, hi = np.array([yaw]), [yaw - 0.3], [yaw + 0.3]

        def fun(x: np.ndarray) -> np.ndarray:
            return _tilt_residuals(np.array([0.0, 0.0, x[0]]), b, fit, 0.0)

    sol = least_squares(
        fun,
        x0,
        method="trf",
        bounds=(lo, hi),
        x_scale=0.01,
        diff_step=1e-5,
        xtol=1e-10,
        ftol=1e-10,
        loss="soft_l1",
        f_scale=2.0 * math.pi / b.height,  # two pixel rows
    )
    if not sol.success:
        return None
    if not tilt:
        return 0.0, 0.0, float(sol.x[0])
    pitch, roll, yaw_new = sol.x
    if max(abs(pitch), abs(roll)) > 0.99 * lim:
        return None
    return float(pitch), float(roll), float(yaw_new)


def _extent(walls: list[tuple[int, float]], ax: int) -> float:
    offs = [c for a, c in walls if a == ax and math.isfinite(c)]
    lo = [c for c in offs if c < 0]
    hi = [c for c in offs if c > 0]
    return (max(hi) - min(lo)) if lo and hi else math.nan


def _corner_layout(
    b: Boundaries,
) -> tuple[list[Wall], float, np.ndarray, np.ndarray, float, float, float, np.ndarray]:
    pano = b.camera
    p = floor_points_m(b.floor_uv, pano, 1.0)
    if p.shape[0] < 3 or not np.isfinite(p).all():
        raise CamrangeError("corner layouts need at least three floor corners below the horizon")
    area = 0.5 * abs(float(np.dot(p[:, 0], np.roll(p[:, 1], -1)) - np.dot(p[:, 1], np.roll(p[:, 0], -1))))
    if not area > 1e-6 * float(np.max(np.abs(p))) ** 2:
        raise CamrangeError("the floor corners enclose no area (all on one line): not a room outline")
    walls = []
    seg = np.roll(p, -1, axis=0) - p
    yaw = _dominant_yaw(np.vstack([p, p[:1]]), np.hypot(*seg.T))
    q = p @ _rot2(-yaw).T
    for i in range(p.shape[0]):
        a, c = p[i], p[(i + 1) % p.shape[0]]
        e = c - a
        length = float(np.hypot(*e))
        if length == 0:
            continue
        normal = np.array([e[1], -e[0]]) / length
        dist = float(a @ normal)
        if dist < 0:
            normal, dist = -normal, -dist
        walls.append(Wall(dist, math.degrees(math.atan2(normal[0], normal[1])), 2, 0.0))
    ext = (float(np.ptp(q[:, 0])), float(np.ptp(q[:, 1])))
    z = np.full(b.ceiling_uv.shape[0], np.nan)
    if b.ceiling_uv.shape[0]:
        r = _ground_rays(b.ceiling_uv, pano, Pose(1.0).rotation)
        tan_psi = r[:, 2] / np.hypot(r[:, 0], r[:, 1])
        z = np.hypot(p[:, 0], p[:, 1]) * tan_psi
    ok = np.isfinite(z) & (z > 0)
    k = float(np.median(z[ok])) if ok.any() else math.nan
    inl = ok & (np.abs(z - k) <= 0.02 * k) if ok.any() else ok
    return walls, yaw, np.ones(p.shape[0], bool), inl, k, float(min(ext)), float(max(ext)), p


def _check_height(name: str, value: object) -> None:
    """The heights :class:`~camrange.camera.Pose` holds: a number in (0, MAX_HEIGHT_M] metres."""
    if not is_real_number(value):
        raise CamrangeError(f"{name} must be a number of metres, got {value!r}")
    value = float(value)
    if not (math.isfinite(value) and 0 < value <= MAX_HEIGHT_M):
        raise CamrangeError(
            f"{name} must be a positive number of metres, at most {MAX_HEIGHT_M:g}, got {value:g}"
        )


def estimate_layout(
    boundaries: Boundaries,
    camera_height_m: float | None = None,
    *,
    room_height_m: float | None = None,
    estimate_tilt: bool = True,
) -> RoomLayout:
    """Walls, width, length and height of a room from its boundary pixels.

    Parameters
    ----------
    boundaries : Boundaries
        Floor-wall (and ceiling-wall) boundary pixels from a mask, an
        annotation, a CSV, the automatic finder or any other tool.
    camera_height_m : float, optional
        Camera above the floor (m), in (0, :data:`~camrange.camera.pose.MAX_HEIGHT_M`]
        as a :class:`~camrange.camera.Pose` holds it. Give this or ``room_height_m``.
    room_height_m : float, optional
        Floor-to-ceiling height (m), in the same range, for the inverse problem: the camera height
        is then ``H / (1 + k)``, ``k`` the camera-ceiling distance per metre of
        camera height seen in the image. Needs ceiling points.
    estimate_tilt : bool
        Refine a small camera pitch/roll from the boundary points (dense
        boundaries with both wall directions seen; up to 15 deg).

    Returns
    -------
    RoomLayout

    Raises
    ------
    CamrangeError
        No usable floor points; a height that is not a number (``True``, a
        string), not positive, not finite or above ``MAX_HEIGHT_M`` (10 km);
        neither or both heights given; ``room_height_m`` without ceiling points.

    Examples
    --------
    A 2 m wide corridor seen by a level camera 1.5 m up, 0.5 m from the left wall:

    >>> pano = Equirectangular(720, 360)
    >>> y = np.linspace(-6, 6, 200)
    >>> left, right = np.stack([np.full_like(y, -0.5), y], 1), np.stack([np.full_like(y, 1.5), y], 1)
    >>> pts = np.concatenate([left, right])
    >>> lon = np.arctan2(pts[:, 0], pts[:, 1]); lat = -np.arctan2(1.5, np.hypot(*pts.T))
    >>> uv = pano.pixels_of_lonlat(np.stack([lon, lat], 1))
    >>> lay = estimate_layout(Boundaries(uv, np.zeros((0, 2)), 720, 360), 1.5)
    >>> round(lay.width_m, 3), [round(d, 3) for d in lay.wall_distances_m]
    (2.0, [0.5, 1.5])
    """
    b = boundaries
    for name, value in (("camera_height_m", camera_height_m), ("room_height_m", room_height_m)):
        if value is not None:
            _check_height(name, value)
    if (camera_height_m is None) == (room_height_m is None):
        raise CamrangeError("give exactly one of camera_height_m and room_height_m")
    if b.floor_uv.shape[0] == 0:
        raise CamrangeError("no floor-wall boundary points: cannot place any wall")

    pitch = roll = 0.0
    footprint = None
    if b.corners:
        walls_out, yaw, f_in, c_in, k, width1, length1, footprint = _corner_layout(b)
    else:
        # before levelling, a tilted camera's walls are not yet axis-aligned: no visibility check
        yaw, fit, q, _ = _level_fit(b, Pose(1.0).rotation, visible=not estimate_tilt)
        if not fit.walls:
            raise CamrangeError("the floor boundary points do not line up along any wall")
        for _ in range(3 if estimate_tilt else 1):
            t = _refine(b, fit, yaw, estimate_tilt, pitch, roll)
            if t is None:
                break
            pitch, roll, yaw = t
            # re-fit in the levelled frame (assignment may change once the walls are straight)
            yaw, fit, q, _ = _level_fit(b, rotation_ground_from_camera(pitch, roll), yaw, visible=False)
        rot = rotation_ground_from_camera(pitch, roll)
        yaw, fit, q, _ = _level_fit(b, rot, yaw)
        p = _floor_rot(b.floor_uv, b.camera, rot)
        walls_out = []
        for k_w, (ax, c) in enumerate(fit.walls):
            m = fit.wall == k_w
            if not m.any() or not math.isfinite(c):
                continue
            rms = float(np.sqrt(np.mean((q[m, ax] - c) ** 2)))
            normal = np.zeros(2)
            normal[ax] = math.copysign(1.0, c)
            nb = _rot2(yaw) @ normal
            walls_out.append(Wall(abs(c), math.degrees(math.atan2(nb[0], nb[1])), int(m.sum()), rms))
        cr = _ground_rays(b.ceiling_uv, b.camera, rot)
        tt, zz = _ceiling_heights(cr, np.arctan2(p[:, 0], p[:, 1]), fit.wall, fit.walls, yaw)
        k, c_in = _robust_height(tt, zz)
        f_in = fit.wall >= 0
        if fit.outline is not None:  # a non-convex room seen whole: its bounding box, as for corners
            outline = _outline_corners(fit.walls, fit.outline)
            ext = np.ptp(outline, axis=0)
            width1, length1 = float(ext.min()), float(ext.max())
            footprint = outline @ _rot2(yaw).T
        else:
            ex, ey = _extent(fit.walls, 0), _extent(fit.walls, 1)
            complete = sorted(e for e in (ex, ey) if math.isfinite(e))
            width1 = complete[0] if complete else math.nan
            length1 = complete[1] if len(complete) == 2 else math.nan

    if room_height_m is not None:
        if not math.isfinite(k):
            raise CamrangeError(
                "room_height_m needs ceiling-wall boundary points to solve the camera height; "
                "give camera_height_m instead"
            )
        h = room_height_m / (1.0 + k)
    else:
        assert camera_height_m is not None
        h = camera_height_m
    walls_sorted = tuple(
        sorted(
            (replace(w, distance_m=w.distance_m * h, rms_m=w.rms_m * h) for w in walls_out),
            key=lambda w: w.bearing_deg,
        )
    )
    ceiling_frac = float(c_in.mean()) if c_in.size else 0.0
    confidence = b.confidence * 0.5 * (float(f_in.mean()) + ceiling_frac)
    return RoomLayout(
        camera_height_m=h,
        camera_ceiling_m=k * h,
        height_m=h + k * h,
        width_m=width1 * h,
        length_m=length1 * h,
        walls=walls_sorted,
        pitch_deg=math.degrees(pitch),
        roll_deg=math.degrees(roll),
        yaw_deg=-math.degrees(yaw),
        confidence=float(np.clip(confidence, 0.0, 1.0)),
        floor_inliers=f_in,
        ceiling_inliers=c_in,
        footprint_m=None if footprint is None else footprint * h,
    )
