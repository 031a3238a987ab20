"""Cube maps: six perspective faces, their layouts, and conversion from and to panoramas.

Faces and their orientation are py360convert's: the order F R B L U D, faces F, R,
B, L looking at yaw 0, 90, 180, -90, U at pitch -90 (the zenith; its bottom edge
borders F) and D at pitch +90 (its top edge borders F), with the angles of
:func:`~camrange.omni.project.view_rotation` (pitch + down). Layouts: the 4 x 3
"dice" cross, the 6 x 1 "strip" (py360convert's "horizon"), and a dict of faces::

        U
      L F R B
        D

camrange's faces span 90 deg between their outer pixel *edges*, so the six tile
the sphere exactly; ``face_fov_deg = 2 atan(w / (w - 1))`` gives py360convert's
faces (90 deg between the outer pixel centres). :class:`CubeMap` is the strip as
a camera model, so any camera converts to and from a cube map through
:func:`~camrange.omni.project.remap`.
"""

from __future__ import annotations

import functools
import itertools
import math
import os
import threading
from collections.abc import Callable, Mapping
from concurrent.futures import ThreadPoolExecutor, wait
from dataclasses import dataclass
from typing import Any, Literal, get_args

import numpy as np

from camrange.camera._math import as_points, whole_pixels
from camrange.camera.pinhole import Pinhole
from camrange.errors import CamrangeError, is_real_number, plain_number
from camrange.omni.project import (
    Interpolation,
    SamplingMaps,
    _check_fill,
    _equirect_of,
    sampling_maps,
    to_equirect,
    view_rotation,
)

__all__ = [
    "CUBE_DICE_CELLS",
    "CUBE_FACES",
    "CUBE_FACE_ANGLES_DEG",
    "CUBE_LAYOUTS",
    "CubeLayout",
    "CubeMap",
    "cube_face_camera",
    "cube_to_equirect",
    "equirect_to_cube",
    "join_cube",
    "split_cube",
]

CubeLayout = Literal["dice", "strip", "dict"]
#: Cube-map layouts: a 4x3 "dice" cross, a 6x1 "strip" (F R B L U D), a dict of faces.
CUBE_LAYOUTS: tuple[str, ...] = get_args(CubeLayout)

#: View direction ``(yaw_deg, pitch_deg)`` of each cube face, in face order.
CUBE_FACE_ANGLES_DEG: dict[str, tuple[float, float]] = {
    "F": (0.0, 0.0),
    "R": (90.0, 0.0),
    "B": (180.0, 0.0),
    "L": (-90.0, 0.0),
    "U": (0.0, -90.0),
    "D": (0.0, 90.0),
}
#: Face names in strip order (py360convert's order).
CUBE_FACES: tuple[str, ...] = tuple(CUBE_FACE_ANGLES_DEG)
#: ``(column, row)`` of each face in the 4 x 3 dice layout.
CUBE_DICE_CELLS: dict[str, tuple[int, int]] = {
    "F": (1, 1),
    "R": (2, 1),
    "B": (3, 1),
    "L": (0, 1),
    "U": (1, 0),
    "D": (1, 2),
}


def _face_rotations() -> np.ndarray:
    return np.stack([np.rint(view_rotation(y, p)) for y, p in CUBE_FACE_ANGLES_DEG.values()])


_FACE_R = _face_rotations()  # (6, 3, 3): face camera -> cube frame
_FACE_OF_AXIS = {(2, 1): 0, (0, 1): 1, (2, -1): 2, (0, -1): 3, (1, -1): 4, (1, 1): 5}


def _check_face_w(face_w: object) -> int:
    """*face_w* as an int: a positive whole number of pixels (``16.0`` is 16), an image side's.

    A bool, a str or an array is a ``TypeError``; 2.5, 0, inf or a side beyond
    :data:`~camrange.camera._math.MAX_IMAGE_SIDE_PX` a :class:`CamrangeError`
    (:func:`~camrange.camera._math.whole_pixels`' check and words).
    """
    try:
        return whole_pixels("face_w", face_w)
    except TypeError:
        raise
    except ValueError as exc:
        raise CamrangeError(str(exc)) from None


def _fov_number(face_fov_deg: object) -> float:
    """*face_fov_deg* as a float; ``TypeError`` naming it if not a number (a str, a bool)."""
    face_fov_deg = plain_number(face_fov_deg)
    if not is_real_number(face_fov_deg):
        raise TypeError(
            f"face_fov_deg must be a number of degrees, got {type(face_fov_deg).__name__} {face_fov_deg!r}"
        )
    return float(face_fov_deg)


def _check_face_fov(face_fov_deg: float) -> None:
    """Faces of at least 90 deg cover the sphere, so that the cube converts back (:class:`CubeMap`)."""
    fov = _fov_number(face_fov_deg)
    if not math.isfinite(fov) or not 90.0 <= fov < 180.0:
        raise CamrangeError(f"face_fov_deg must be in [90, 180), got {face_fov_deg}")


def cube_face_camera(face_w: int, face_fov_deg: float = 90.0) -> Pinhole:
    """The perspective camera of one cube face.

    Parameters
    ----------
    face_w : int
        Face side (px), a positive whole number.
    face_fov_deg : float
        Field of view across the face between its outer pixel edges (deg), in (0, 180):
        a perspective (pinhole) face sees less than a half space. 90 tiles the sphere
        exactly, py360convert's faces are ``2 * atan(face_w / (face_w - 1))``; a
        :class:`CubeMap` needs at least 90.

    Raises
    ------
    CamrangeError
        A *face_w* that is not a positive whole number, a *face_fov_deg* outside (0, 180).
    TypeError
        Either of them not a number (a str, a bool).

    Examples
    --------
    >>> cube_face_camera(512).fx  # 256 / tan(45 deg)
    256.0
    """
    face_w = _check_face_w(face_w)
    fov = _fov_number(face_fov_deg)
    if not (math.isfinite(fov) and 0.0 < fov < 180.0):
        raise CamrangeError(f"face_fov_deg must be in (0, 180) for a perspective face, got {face_fov_deg}")
    half = 1.0 if face_fov_deg == 90.0 else math.tan(math.radians(face_fov_deg) / 2.0)  # exact at 90
    f = face_w / 2.0 / half
    c = (face_w - 1) / 2.0
    return Pinhole(f, f, c, c, face_w, face_w)


@dataclass(frozen=True)
class CubeMap:
    """A cube map as a camera model: six perspective faces side by side (the "strip").

    Faces in :data:`CUBE_FACES` order, face ``k`` in columns ``[k * face_w, (k + 1) * face_w)``,
    each a :func:`cube_face_camera` looking along :data:`CUBE_FACE_ANGLES_DEG`.

    Parameters
    ----------
    face_w : int
        Face side (px); the image is ``6 * face_w`` wide and ``face_w`` high.
    face_fov_deg : float
        Field of view of each face between its outer pixel edges (deg), in [90, 180).

    Examples
    --------
    >>> cube = CubeMap(256)
    >>> cube.project(np.array([1.0, 0.0, 0.0])).tolist()  # the R face's centre
    [383.5, 127.5]
    """

    face_w: int
    face_fov_deg: float = 90.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "face_w", _check_face_w(self.face_w))
        _check_face_fov(self.face_fov_deg)

    @property
    def width(self) -> int:
        """Image width (px), six faces."""
        return 6 * self.face_w

    @property
    def height(self) -> int:
        """Image height (px), one face."""
        return self.face_w

    @property
    def fx(self) -> float:
        """Focal length of each face (px)."""
        return cube_face_camera(self.face_w, self.face_fov_deg).fx

    @property
    def fy(self) -> float:
        """Focal length of each face (px)."""
        return self.fx

    @property
    def edge_margin_px(self) -> float:
        """How far inside its face (px) a direction on a face edge projects (above float32 rounding)."""
        return max(1e-3, 8.0 * float(np.finfo(np.float32).eps) * self.width)

    def project(self, points: np.ndarray) -> np.ndarray:
        """Project directions to strip pixels; each lands on the face of its dominant axis.

        Parameters
        ----------
        points : array_like, shape (..., 3)
            Directions in the cube frame (x right, y down, z forward = face F).

        Returns
        -------
        numpy.ndarray, shape (..., 2)
            Pixels; NaN for the zero vector and non-finite input. A direction on the
            edge between two faces lands :attr:`edge_margin_px` inside its face, so
            that every strip column names one face (also after float32 rounding).
        """
        p = as_points("points", points, 3)
        out = np.full((*p.shape[:-1], 2), np.nan)
        axis = np.argmax(np.abs(np.nan_to_num(p, nan=0.0)), axis=-1)
        comp = np.take_along_axis(p, axis[..., None], axis=-1)[..., 0]
        ok = np.isfinite(p).all(axis=-1) & (comp != 0)
        f, c = self.fx, (self.face_w - 1) / 2.0
        margin = self.edge_margin_px
        for (ax, sign), face in _FACE_OF_AXIS.items():
            sel = ok & (axis == ax) & (np.sign(comp) == sign)
            d = p[sel] @ _FACE_R[face]  # R^T p: face-camera frame
            local = np.clip(c + f * d[:, 0] / d[:, 2], -0.5 + margin, self.face_w - 0.5 - margin)
            out[sel, 0] = face * self.face_w + local
            out[sel, 1] = c + f * d[:, 1] / d[:, 2]
        return out

    def unproject(self, pixels: np.ndarray) -> np.ndarray:
        """Unit rays (cube frame) through strip pixels; NaN outside the strip.

        Parameters
        ----------
        pixels : array_like, shape (..., 2)

        Returns
        -------
        numpy.ndarray, shape (..., 3)
        """
        uv = as_points("pixels", pixels, 2)
        w = self.face_w
        with np.errstate(invalid="ignore"):
            inside = (uv[..., 0] >= -0.5) & (uv[..., 0] <= 6 * w - 0.5)
            inside &= (uv[..., 1] >= -0.5) & (uv[..., 1] <= w - 0.5)
        face = np.clip(np.floor((np.nan_to_num(uv[..., 0]) + 0.5) / w), 0, 5).astype(np.intp)
        f, c = self.fx, (w - 1) / 2.0
        local = np.stack([(uv[..., 0] - face * w - c) / f, (uv[..., 1] - c) / f, np.ones(uv.shape[:-1])], -1)
        local /= np.linalg.norm(local, axis=-1, keepdims=True)
        out = np.full((*uv.shape[:-1], 3), np.nan)
        for k in range(6):
            sel = inside & (face == k)
            out[sel] = local[sel] @ _FACE_R[k].T
        return out

    def clamp_samples(self, map_x: np.ndarray, map_y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Clamp strip sampling positions into their own face, so that faces are never blended.

        Within half a pixel of a face edge a sample takes the face's edge pixels (an error
        of at most half a pixel there); used by :func:`~camrange.omni.project.sampling_maps`.

        Parameters
        ----------
        map_x, map_y : numpy.ndarray, float32
            Strip pixel coordinates.

        Returns
        -------
        map_x, map_y : numpy.ndarray, float32
        """
        w = self.face_w
        face = np.clip(np.floor((map_x + 0.5) / w), 0, 5)
        local = np.clip(map_x - face * w, 0.0, w - 1.0)
        return (face * w + local).astype(np.float32), np.clip(map_y, 0.0, w - 1.0).astype(np.float32)

    def scaled(self, width: int, height: int) -> CubeMap:
        """The same cube map at another face size (``width == 6 * height``)."""
        if width != 6 * height:
            raise ValueError(f"a cube strip must be 6:1, got {width}x{height}")
        return CubeMap(height, self.face_fov_deg)


def split_cube(
    cube: np.ndarray | Mapping[str, np.ndarray], layout: CubeLayout = "dice"
) -> dict[str, np.ndarray]:
    """The six faces of a cube map (views into *cube*, no copy), keyed by :data:`CUBE_FACES`.

    Parameters
    ----------
    cube : numpy.ndarray or dict
        ``(3w, 4w[, C])`` for "dice", ``(w, 6w[, C])`` for "strip", a dict of six
        ``(w, w[, C])`` faces for "dict".
    layout : {"dice", "strip", "dict"}
    """
    if layout == "dict":
        if not isinstance(cube, Mapping) or set(cube) != set(CUBE_FACES):
            raise CamrangeError(f"cube: a dict layout needs the faces {', '.join(CUBE_FACES)}")
        shapes = {np.shape(f) for f in cube.values()}
        if any(len(shape) not in (2, 3) for shape in shapes):
            raise CamrangeError(
                f"cube: faces must be (w, w) or (w, w, C) images, got shapes {sorted(shapes)}"
            )
        if len(shapes) != 1 or next(iter(shapes))[0] != next(iter(shapes))[1]:
            raise CamrangeError(f"cube: faces must be square and of one size, got shapes {sorted(shapes)}")
        return {k: np.asarray(cube[k]) for k in CUBE_FACES}
    if not isinstance(cube, np.ndarray):
        raise CamrangeError(f"cube: a {layout} layout needs an image array")
    if cube.ndim not in (2, 3):
        raise CamrangeError(
            f"cube: a {layout} cube map must be an (H, W) or (H, W, C) image, got {cube.shape}"
        )
    h, w = cube.shape[:2]
    if layout == "strip":
        if w != 6 * h:
            raise CamrangeError(f"cube: a strip cube map must be 6:1, got {w}x{h}")
        return {k: cube[:, i * h : (i + 1) * h] for i, k in enumerate(CUBE_FACES)}
    if layout == "dice":
        if 3 * w != 4 * h or h % 3:
            raise CamrangeError(f"cube: a dice cube map must be 4:3 with square faces, got {w}x{h}")
        s = h // 3
        return {k: cube[r * s : (r + 1) * s, c * s : (c + 1) * s] for k, (c, r) in CUBE_DICE_CELLS.items()}
    raise CamrangeError(f"cube layout must be one of {', '.join(CUBE_LAYOUTS)}, got {layout!r}")


def join_cube(
    faces: Mapping[str, np.ndarray], layout: CubeLayout = "dice", fill: float = 0
) -> np.ndarray | dict[str, np.ndarray]:
    """Assemble six faces into a "dice" or "strip" image ("dict" returns the faces).

    The empty cells of the dice are *fill*.
    """
    faces = split_cube(faces, "dict")
    if layout == "dict":
        return faces
    first = faces["F"]
    s = first.shape[0]
    if layout == "strip":
        return np.concatenate([faces[k] for k in CUBE_FACES], axis=1)
    if layout != "dice":
        raise CamrangeError(f"cube layout must be one of {', '.join(CUBE_LAYOUTS)}, got {layout!r}")
    out = np.full((3 * s, 4 * s, *first.shape[2:]), _check_fill(fill, first), dtype=first.dtype)
    for k, (c, r) in CUBE_DICE_CELLS.items():
        out[r * s : (r + 1) * s, c * s : (c + 1) * s] = faces[k]
    return out


def equirect_to_cube(
    pano: np.ndarray,
    face_w: int,
    layout: CubeLayout = "dice",
    *,
    face_fov_deg: float = 90.0,
    yaw_deg: float = 0.0,
    pitch_deg: float = 0.0,
    roll_deg: float = 0.0,
    interpolation: Interpolation = "bilinear",
    fill: float = 0,
    mask: bool = False,
) -> np.ndarray | dict[str, np.ndarray]:
    """Cube map of an equirectangular panorama (py360convert's face order and orientation).

    Parameters
    ----------
    pano : numpy.ndarray, shape (H, 2H[, C])
    face_w : int
        Face side (px).
    layout : {"dice", "strip", "dict"}
    face_fov_deg : float
        Face field of view between outer pixel edges (deg), in [90, 180) as
        :class:`CubeMap` takes it (narrower faces leave gaps, and
        :func:`cube_to_equirect` could not convert the cube back), see
        :func:`cube_face_camera`.
    yaw_deg, pitch_deg, roll_deg : float
        Orientation of the cube in the panorama (face F's view).
    interpolation, fill, mask
        As :func:`remap`; *fill* also fills the empty dice cells.

    Returns
    -------
    numpy.ndarray or dict of numpy.ndarray
        ``(3 face_w, 4 face_w[, C])`` dice, ``(face_w, 6 face_w[, C])`` strip, or six faces.

    Examples
    --------
    >>> pano = np.zeros((64, 128), np.uint8); pano[:8] = 255  # a bright polar cap
    >>> cube = equirect_to_cube(pano, 16, "dict")
    >>> int(cube["U"][8, 8]), int(cube["D"][8, 8])
    (255, 0)
    """
    if layout not in CUBE_LAYOUTS:
        raise CamrangeError(f"cube layout must be one of {', '.join(CUBE_LAYOUTS)}, got {layout!r}")
    src = _equirect_of(pano)
    s = _check_face_w(face_w)
    _check_face_fov(face_fov_deg)
    fill_value = _check_fill(fill, pano)
    interpolation = "nearest" if mask else interpolation
    camera = cube_face_camera(s, face_fov_deg)
    r = view_rotation(yaw_deg, pitch_deg, roll_deg)
    maps = [sampling_maps(src, camera, r @ face_r, interpolation) for face_r in _FACE_R]
    shape = {"dice": (3 * s, 4 * s), "strip": (s, 6 * s), "dict": (s, s)}[layout]
    if layout == "dict":
        faces = [np.empty((s, s, *pano.shape[2:]), pano.dtype) for _ in CUBE_FACES]
    else:
        canvas = np.zeros((*shape, *pano.shape[2:]), pano.dtype)
        cells = [CUBE_DICE_CELLS[k] if layout == "dice" else (i, 0) for i, k in enumerate(CUBE_FACES)]
        faces = [canvas[row * s : (row + 1) * s, c * s : (c + 1) * s] for c, row in cells]
        if layout == "dice" and np.any(fill_value != 0):
            for c, row in set(itertools.product(range(4), range(3))) - set(cells):
                canvas[row * s : (row + 1) * s, c * s : (c + 1) * s] = fill_value
    # The faces are cut into bands of rows, resampled concurrently (see _band_rows and
    # _run_concurrently): same output as one cv2.remap per face, about 15% faster on 2 cores
    # (the six faces' unequal costs and a core busy elsewhere no longer leave a thread idle).
    rows = _band_rows(s)

    def band(task: tuple[int, int]) -> None:
        k, r0 = task
        r1 = min(s, r0 + rows)
        _rows_of(maps[k], r0, r1).apply(pano, interpolation, fill_value, out=faces[k][r0:r1])

    _run_concurrently(band, [(k, r0) for k in range(len(faces)) for r0 in range(0, s, rows)])
    return dict(zip(CUBE_FACES, faces, strict=True)) if layout == "dict" else canvas


#: Destination pixels per :func:`cv2.remap` call of :func:`equirect_to_cube` (at most).
_BAND_PX = 1 << 16


def _band_rows(face_w: int) -> int:
    """Rows of a face per resampling task: bands of at most :data:`_BAND_PX` pixels.

    Small enough that OpenCV never splits a call over its own threads (it asks for
    ``pixels / 2**16`` stripes, rounded, so from 1.5 * 2**16 pixels on): the calls run
    side by side on :func:`_face_pool` whatever :func:`cv2.setNumThreads` says, never
    more threads than that; large enough to keep the Python overhead per call (a few
    microseconds) small.
    """
    return max(1, min(face_w, _BAND_PX // face_w))


def _rows_of(maps: SamplingMaps, r0: int, r1: int) -> SamplingMaps:
    """Destination rows ``r0:r1`` of *maps* as maps of their own (views of the maps)."""
    w = maps.dst_size_wh[0]
    invalid = maps.invalid_index
    if invalid.size:
        lo, hi = np.searchsorted(invalid, (r0 * w, r1 * w))
        invalid = invalid[lo:hi] - r0 * w
    map2 = None if maps.map2 is None else maps.map2[r0:r1]
    return SamplingMaps(
        maps.map1[r0:r1], map2, invalid, maps.border_mode, maps.nearest, maps.src_size_wh, (w, r1 - r0)
    )


def _run_concurrently(fn: Callable[[Any], None], tasks: list[Any]) -> None:
    """``fn(task)`` for every task, on the calling thread and the :func:`_face_pool` workers.

    cv2.remap releases the GIL, so the bands are resampled side by side; each thread takes
    the next task when done with one, which balances the faces' unequal costs (and a core
    busy with another process).
    """
    pool, workers = _face_pool()
    if workers == 0 or len(tasks) < 2:
        for task in tasks:
            fn(task)
        return
    todo = iter(tasks)
    lock = threading.Lock()

    def drain() -> None:
        while True:
            with lock:
                task = next(todo, None)
            if task is None:
                return
            fn(task)

    futures = [pool.submit(drain) for _ in range(workers)]
    try:
        drain()
    finally:
        wait(futures)
    for future in futures:
        future.result()


@functools.lru_cache(maxsize=1)
def _face_pool() -> tuple[ThreadPoolExecutor, int]:
    workers = min(6, os.cpu_count() or 1) - 1  # the calling thread is the other one
    return ThreadPoolExecutor(max_workers=max(1, workers), thread_name_prefix="camrange-cube"), workers


def cube_to_equirect(
    cube: np.ndarray | Mapping[str, np.ndarray],
    size_wh: tuple[int, int] | None = None,
    layout: CubeLayout = "dice",
    *,
    face_fov_deg: float = 90.0,
    yaw_deg: float = 0.0,
    pitch_deg: float = 0.0,
    roll_deg: float = 0.0,
    interpolation: Interpolation = "bilinear",
    fill: float = 0,
    mask: bool = False,
) -> np.ndarray:
    """Equirectangular panorama of a cube map (inverse of :func:`equirect_to_cube`).

    Within half a pixel of a face edge the sample is clamped to that face's edge
    pixels (faces are never blended), an error of at most half a pixel there.

    Parameters
    ----------
    cube : numpy.ndarray or dict
        As :func:`split_cube` reads it for *layout*.
    size_wh : (int, int), optional
        Panorama size (2:1); ``(4 face_w, 2 face_w)`` by default.
    layout : {"dice", "strip", "dict"}
    face_fov_deg, yaw_deg, pitch_deg, roll_deg, interpolation, fill, mask
        As :func:`equirect_to_cube`.

    Returns
    -------
    numpy.ndarray, shape (h, w[, C])
    """
    faces = split_cube(cube, layout)
    s = faces["F"].shape[0]
    strip = np.ascontiguousarray(np.concatenate([faces[k] for k in CUBE_FACES], axis=1))
    return to_equirect(
        strip,
        CubeMap(s, face_fov_deg),
        size_wh or (4 * s, 2 * s),
        yaw_deg,
        pitch_deg,
        roll_deg,
        interpolation=interpolation,
        fill=fill,
        mask=mask,
    )
