"""Reprojection between equirectangular, fisheye, perspective and cube-map images.

Every conversion is one resampling built on the camera models: for each pixel
of the destination image, its ray (``dst.unproject``), rotated into the source
camera's frame, is projected into the source image (``src.project``); that
gives the sampling maps, which :func:`cv2.remap` applies (:func:`remap_maps`,
:func:`sampling_maps`, :func:`remap`). Any pair of camera models works:
:class:`~camrange.camera.Equirectangular`, :class:`~camrange.camera.Fisheye`
(all five projections, any field of view up to 360 deg),
:class:`~camrange.camera.Pinhole` (perspective views, distortion included),
:class:`~camrange.camera.FovLinear` and :class:`~camrange.omni.cube.CubeMap`
(six faces side by side; cube maps live in :mod:`camrange.omni.cube`).

Orientation convention (the same as :class:`~camrange.camera.Pose`): a view
with ``yaw_deg``, ``pitch_deg``, ``roll_deg`` is what a camera at the centre of
the panorama would see with ``Pose(h, pitch_deg, roll_deg, yaw_deg)``:

* ``yaw_deg`` > 0 turns the view to the right (towards larger longitude);
* ``pitch_deg`` > 0 tilts the view **down** (``pitch_deg=-90`` looks at the zenith);
* ``roll_deg`` > 0 turns the view about its axis so that its right side goes down.

The panorama frame is the equirectangular camera's frame: x right, y down,
z forward (longitude 0, latitude 0 at the image centre, longitude + right,
latitude + up). py360convert's ``e2p(img, fov_deg, u_deg, v_deg, out_hw,
in_rot_deg)`` is ``yaw_deg = u_deg``, ``pitch_deg = -v_deg``,
``roll_deg = in_rot_deg``, with its ``fov_deg`` measured between the outer
pixel *centres* (camrange measures between the outer pixel edges, as
:func:`~camrange.camera.pinhole_from_fov` does). Its cube faces are ours: the
order F R B L U D, views at yaw 0, 90, 180, -90 and pitch -90 (up), +90
(down), the dice layout::

        U
      L F R B
        D

Sampling maps are cached (an LRU bounded in bytes, keyed by the frozen camera
dataclasses, the rotation and the interpolation family) and stored as
OpenCV fixed-point maps (1/32 px); the equirectangular seam is handled by
``BORDER_WRAP``; pixels whose ray the source does not see get ``fill`` and are
``False`` in :func:`valid_mask`. Label masks (``mask=True``) are always
sampled nearest, so no label id is ever blended.
"""

from __future__ import annotations

import functools
import math
import threading
from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import cv2
import numpy as np

from camrange.camera import Equirectangular, rotation_ground_from_camera
from camrange.camera.base import CameraModel
from camrange.errors import CamrangeError, is_real_number

__all__ = [
    "INTERPOLATIONS",
    "Interpolation",
    "SamplingMaps",
    "clear_maps_cache",
    "from_equirect",
    "maps_cache_info",
    "remap",
    "remap_maps",
    "sampling_maps",
    "to_equirect",
    "valid_mask",
    "view_rotation",
]

Interpolation = Literal["nearest", "bilinear", "bicubic"]
#: OpenCV interpolation flag of each interpolation name (the CLI's choices).
INTERPOLATIONS: dict[str, int] = {
    "nearest": cv2.INTER_NEAREST,
    "bilinear": cv2.INTER_LINEAR,
    "bicubic": cv2.INTER_CUBIC,
}

_LEVEL = rotation_ground_from_camera(0.0, 0.0, 0.0)  # camera frame -> ground frame, level camera
_CHUNK_PX = 1 << 18  # destination pixels per block while building maps (memory, cache locality)
_RAYS_CACHE_PX = 1 << 21  # destinations up to this size keep their pixel rays (48 MB) for the next map
_FIXED_POINT_LIMIT = 32000  # int16 fixed-point maps address sources up to this size
#: Byte budget of the sampling-map cache.
MAPS_CACHE_BYTES = 768 * 2**20
_CV_MAX_CHANNELS = 128  # the most channels one cv2.remap call takes (OpenCV's Python binding)


def _finite(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise CamrangeError(f"{name} must be a finite number of degrees, got {value}")
    return value


def view_rotation(yaw_deg: float = 0.0, pitch_deg: float = 0.0, roll_deg: float = 0.0) -> np.ndarray:
    """Rotation taking a view camera's rays to the panorama frame.

    Parameters
    ----------
    yaw_deg : float
        Heading of the view (deg), + right.
    pitch_deg : float
        Tilt of the view (deg), + **down** (as :class:`~camrange.camera.Pose`); any finite value.
    roll_deg : float
        Roll about the view axis (deg), + right side down.

    Returns
    -------
    numpy.ndarray, shape (3, 3)
        ``R`` with ``ray_panorama = R @ ray_view``; both frames x right, y down, z forward.

    Raises
    ------
    CamrangeError
        A non-finite angle (named).

    Examples
    --------
    >>> (view_rotation(yaw_deg=90.0) @ np.array([0.0, 0.0, 1.0])).round(6).tolist()  # looks right
    [1.0, 0.0, 0.0]
    >>> (view_rotation(pitch_deg=-90.0) @ np.array([0.0, 0.0, 1.0])).round(6).tolist()  # zenith (y down)
    [0.0, -1.0, 0.0]
    """
    yaw = math.radians(_finite("yaw_deg", yaw_deg))
    pitch = math.radians(_finite("pitch_deg", pitch_deg))
    roll = math.radians(_finite("roll_deg", roll_deg))
    return _LEVEL.T @ rotation_ground_from_camera(pitch, roll, yaw)


# -- maps ------------------------------------------------------------------------------


def _check_interpolation(interpolation: str) -> None:
    if interpolation not in INTERPOLATIONS:
        choices = ", ".join(INTERPOLATIONS)
        raise CamrangeError(f"interpolation must be one of {choices}, got {interpolation!r}")


def _check_rotation(rotation: np.ndarray | None) -> np.ndarray:
    if rotation is None:
        return np.eye(3)
    r = np.asarray(rotation, dtype=np.float64)
    if r.shape != (3, 3) or not np.isfinite(r).all():
        raise ValueError(f"rotation must be a finite 3x3 matrix, got shape {r.shape}")
    if np.abs(r @ r.T - np.eye(3)).max() > 1e-6 or np.linalg.det(r) < 0:
        raise ValueError("rotation must be a proper rotation matrix (orthonormal, det +1)")
    return r


@functools.lru_cache(maxsize=1)
def _all_dst_rays(dst: Any) -> np.ndarray:  # Any: a hashable (frozen) camera model
    uu, vv = np.meshgrid(np.arange(dst.width, dtype=np.float64), np.arange(dst.height, dtype=np.float64))
    with np.errstate(invalid="ignore", divide="ignore"):
        rays = dst.unproject(np.stack([uu, vv], axis=-1))
    rays.setflags(write=False)
    return rays


def _dst_rays(dst: Any, r0: int, n: int) -> np.ndarray | None:
    """Rays of rows ``r0 .. r0 + n`` of a small destination, computed once (the six cube faces share them)."""
    if dst.width * dst.height > _RAYS_CACHE_PX:
        return None
    return _all_dst_rays(dst)[r0 : r0 + n]


def remap_maps(
    src: CameraModel, dst: CameraModel, rotation: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Where each destination pixel samples the source image (the exact geometry).

    Parameters
    ----------
    src, dst : camera model
        Source and destination cameras (any model with ``project``/``unproject``,
        including :class:`~camrange.omni.cube.CubeMap`); ``dst.width x dst.height`` is the
        output size.
    rotation : numpy.ndarray, shape (3, 3), optional
        Takes destination-frame rays to the source frame (``ray_src = R @ ray_dst``),
        e.g. :func:`view_rotation` for a view taken out of a panorama; identity by default.

    Returns
    -------
    map_x, map_y : numpy.ndarray, shape (dst.height, dst.width), float32
        Source pixel coordinates (pixel centres at integers); NaN where the
        destination pixel has no ray (outside its own field of view) or the
        source does not see the ray (outside its field of view or image).

    Examples
    --------
    >>> from camrange.camera import pinhole_from_fov
    >>> pano, view = Equirectangular(360, 180), pinhole_from_fov(90.0, None, 3, 3)
    >>> mx, my = remap_maps(pano, view, view_rotation(yaw_deg=90.0))
    >>> float(mx[1, 1]), float(my[1, 1])  # the view's centre: longitude +90, latitude 0
    (269.5, 89.5)
    """
    r = _check_rotation(rotation)
    w, h = int(dst.width), int(dst.height)
    map_x = np.empty((h, w), np.float32)
    map_y = np.empty((h, w), np.float32)
    cols = np.arange(w, dtype=np.float64)
    step = max(1, _CHUNK_PX // max(w, 1))
    with np.errstate(invalid="ignore", divide="ignore"):
        for r0 in range(0, h, step):
            rows = np.arange(r0, min(h, r0 + step), dtype=np.float64)
            rays = _dst_rays(dst, r0, len(rows))
            if rays is None:
                uu, vv = np.meshgrid(cols, rows)
                rays = dst.unproject(np.stack([uu, vv], axis=-1))
            uv = src.project(rays @ r.T)
            inside = (uv[..., 0] >= -0.5) & (uv[..., 0] <= src.width - 0.5)
            inside &= (uv[..., 1] >= -0.5) & (uv[..., 1] <= src.height - 0.5)
            uv[~inside] = np.nan
            map_x[r0 : r0 + len(rows)] = uv[..., 0]
            map_y[r0 : r0 + len(rows)] = uv[..., 1]
    return map_x, map_y


@dataclass(frozen=True, eq=False)
class SamplingMaps:
    """Sampling maps ready for :func:`cv2.remap`, as :func:`sampling_maps` caches them.

    Attributes
    ----------
    map1, map2 : numpy.ndarray or None
        OpenCV maps: fixed-point ``(H, W, 2) int16`` + ``(H, W) uint16`` (``map2`` is
        None for nearest), or float32 ``x``/``y`` maps for sources over 32000 px.
    invalid_index : numpy.ndarray, shape (n,)
        Flat indices of destination pixels the source does not see.
    border_mode : int
        ``cv2.BORDER_WRAP`` for equirectangular sources (the 360-degree seam), else replicate.
    nearest : bool
        Whether the maps are rounded for nearest sampling.
    src_size_wh, dst_size_wh : tuple of int
        Source and destination image sizes (px).
    """

    map1: np.ndarray
    map2: np.ndarray | None
    invalid_index: np.ndarray
    border_mode: int
    nearest: bool
    src_size_wh: tuple[int, int]
    dst_size_wh: tuple[int, int]

    @property
    def nbytes(self) -> int:
        """Memory held by the maps (bytes)."""
        extra = 0 if self.map2 is None else self.map2.nbytes
        return int(self.map1.nbytes + extra + self.invalid_index.nbytes)

    @property
    def valid(self) -> np.ndarray:
        """Destination pixels the source sees, bool (H, W)."""
        w, h = self.dst_size_wh
        out = np.ones(h * w, dtype=bool)
        out[self.invalid_index] = False
        return out.reshape(h, w)

    def apply(
        self,
        image: np.ndarray,
        interpolation: Interpolation = "bilinear",
        fill: float | Sequence[float] | np.ndarray = 0,
        out: np.ndarray | None = None,
    ) -> np.ndarray:
        """Resample *image* (the source) to the destination.

        Parameters
        ----------
        image : array_like, shape (H, W) or (H, W, C)
            Source image of size ``src_size_wh``; any dtype (bool and integer
            types OpenCV cannot interpolate are sampled nearest by numpy). A
            nested list is taken as :func:`numpy.asarray` reads it.
        interpolation : {"nearest", "bilinear", "bicubic"}
            Must be "nearest" if the maps were built for nearest sampling.
        fill : float or sequence of float
            Value of destination pixels the source does not see: one number, or one
            per channel of an ``(H, W, C)`` image (:func:`_check_fill` also takes
            OpenCV's ``Scalar`` form ``(b, g, r, 0)``, and a grey ``(v, v, v)`` on a
            one-channel image).
        out : numpy.ndarray, optional
            Where to write the result, ``(h, w[, C])`` of the image's dtype (a view
            into a larger canvas is fine); a new array by default.

        Returns
        -------
        numpy.ndarray, shape (h, w) or (h, w, C), the dtype of *image*
        """
        _check_interpolation(interpolation)
        image = np.asarray(image)  # a nested list is an image too
        w, h = self.src_size_wh
        if image.ndim not in (2, 3) or image.shape[:2] != (h, w):
            raise CamrangeError(f"image: expected {w}x{h} pixels for this camera, got shape {image.shape}")
        if image.ndim == 3 and image.shape[2] == 0:
            raise CamrangeError(f"image: needs at least one channel, got shape {image.shape}")
        fill_value = _check_fill(fill, image)
        if self.nearest != (interpolation == "nearest"):
            raise ValueError("these maps were built for another interpolation family")
        dw, dh = self.dst_size_wh
        want = (dh, dw, *image.shape[2:])
        if out is not None and (out.shape != want or out.dtype != image.dtype):
            raise ValueError(f"out must be {want} {image.dtype}, got {out.shape} {out.dtype}")
        if image.ndim == 3 and image.shape[2] > _CV_MAX_CHANNELS:  # more than one cv2.remap takes
            res = np.empty(want, image.dtype) if out is None else out
            per_channel = np.broadcast_to(fill_value, (image.shape[2],))
            for c0 in range(0, image.shape[2], _CV_MAX_CHANNELS):
                c1 = min(image.shape[2], c0 + _CV_MAX_CHANNELS)
                part = self.apply(image[..., c0:c1], interpolation, per_channel[c0:c1], None)
                res[..., c0:c1] = part
            return res
        dtype = image.dtype
        work = image.view(np.uint8) if dtype == np.bool_ else image
        if work.dtype.type in (np.uint8, np.uint16, np.int16, np.float32, np.float64) or (
            work.dtype == np.int32 and self.nearest
        ):
            flag = INTERPOLATIONS[interpolation]
            target = None if out is None or dtype == np.bool_ else out
            res = cv2.remap(work, self.map1, self.map2, flag, dst=target, borderMode=self.border_mode)
            if res.ndim < work.ndim:  # OpenCV drops a trailing axis of length 1
                res = res[..., None]
        elif self.nearest:
            res = self._gather(work)
        else:
            raise CamrangeError(f"cannot interpolate a {dtype} image; use mask=True (nearest sampling)")
        res = res.view(np.bool_) if dtype == np.bool_ else res
        if out is not None and not np.shares_memory(res, out):
            out[...] = res
            res = out
        if self.invalid_index.size:
            rows, cols = np.divmod(self.invalid_index, dw)
            res[rows, cols] = fill_value
        return res

    def _gather(self, image: np.ndarray) -> np.ndarray:
        """Nearest sampling by numpy indexing (dtypes OpenCV cannot remap)."""
        w, h = self.src_size_wh
        if self.map2 is None and self.map1.dtype == np.int16:
            x, y = self.map1[..., 0].astype(np.intp), self.map1[..., 1].astype(np.intp)
        else:
            assert self.map2 is not None  # float maps come in pairs
            x, y = np.rint(self.map1).astype(np.intp), np.rint(self.map2).astype(np.intp)
        x = np.mod(x, w) if self.border_mode == cv2.BORDER_WRAP else np.clip(x, 0, w - 1)
        return image[np.clip(y, 0, h - 1), x]


def _check_fill(fill: float | Sequence[float] | np.ndarray, image: np.ndarray) -> np.ndarray:
    """*fill* as values of *image*'s dtype: one number, or one per channel of an ``(H, W, C)`` image.

    Two spellings a user of OpenCV writes are taken as meant: a ``cv2.Scalar``-style
    4-tuple ``(b, g, r, 0)`` on an image of fewer than 4 channels is ``(b, g, r)``
    (OpenCV pads its Scalar with 0 and ignores the slots the image has not), and a
    grey written as a colour, ``(v, v, v)``, on a one-channel image is ``v``. A real
    colour on a grey image (``(0, 0, 255)``) is refused: it has no one grey level.

    Raises
    ------
    CamrangeError
        A fill that is not numbers, has another count than 1 or ``C`` (but for the two
        spellings above), or holds a value the dtype cannot (NaN in an integer image,
        300 in uint8).

    Examples
    --------
    >>> _check_fill((1, 2, 3), np.zeros((2, 2, 3), np.uint8)).tolist()
    [1, 2, 3]
    >>> _check_fill((1, 2, 3, 0), np.zeros((2, 2, 3), np.uint8)).tolist()  # a cv2.Scalar
    [1, 2, 3]
    >>> _check_fill((128, 128, 128), np.zeros((2, 2), np.uint8)).tolist()  # grey as BGR
    [128]
    """
    channels = image.shape[2] if image.ndim == 3 else 1
    try:
        value = np.asarray(fill, dtype=np.float64)
    except (TypeError, ValueError):
        raise CamrangeError(f"fill must be a number or one number per channel, got {fill!r}") from None
    if value.ndim == 1 and value.size == 4 and channels == 1 and (value[1:] == 0).all():
        value = value[:1]  # cv2.Scalar(v) on a grey image: OpenCV reads its first slot
    if value.ndim == 1 and value.size == 4 and channels in (1, 3) and value[3] == 0:
        value = value[:3]  # cv2.Scalar(b, g, r): the 4th slot is padding
    if value.ndim == 1 and value.size == 3 and channels == 1:
        if not (value == value[0]).all():
            raise CamrangeError(
                f"fill {_shown(fill)} is a colour, but the image has one channel (grey): "
                "give one number (a grey written as (v, v, v) is taken as v)"
            )
        value = value[:1]
    if value.ndim > 1 or (value.ndim == 1 and value.size not in (1, channels)):
        got = f"{value.size} values" if value.ndim == 1 else f"shape {value.shape}"
        raise CamrangeError(
            f"fill must be one number or {channels} (one per channel), got {got}"
            + (
                " (a 4th value is taken only as 0, OpenCV's Scalar padding)"
                if value.size == 4 and channels in (1, 3)
                else ""
            )
        )
    return _fill_value(value, image.dtype, fill)


def _shown(fill: object) -> str:
    """*fill* as the user wrote it, numpy arrays as a tuple (``(1, 2, 3)``, not ``[1 2 3]``)."""
    if isinstance(fill, np.ndarray):
        return str(tuple(fill.tolist()))
    return repr(fill) if not isinstance(fill, list) else str(tuple(fill))


def _fill_value(value: np.ndarray, dtype: np.dtype, fill: object) -> np.ndarray:
    """*value* (*fill* as given) in *dtype*, refusing what it cannot hold (NaN in uint8, 300 in uint8)."""
    if np.issubdtype(dtype, np.integer) or dtype == np.bool_:
        info = np.iinfo(dtype) if dtype != np.bool_ else np.iinfo(np.uint8)
        if not np.isfinite(value).all() or (value < info.min).any() or (value > info.max).any():
            raise CamrangeError(f"fill {fill} does not fit a {dtype} image")
        return np.rint(value).astype(dtype)
    return value.astype(dtype)


def _build_maps(src: CameraModel, dst: CameraModel, rotation: np.ndarray, nearest: bool) -> SamplingMaps:
    mx, my = remap_maps(src, dst, rotation)
    valid = np.isfinite(mx) & np.isfinite(my)
    mx[~valid] = 0.0
    my[~valid] = 0.0
    border = cv2.BORDER_REPLICATE
    if isinstance(src, Equirectangular):
        border = cv2.BORDER_WRAP  # longitude wraps; the poles replicate (clamped rows)
        np.clip(my, 0.0, src.height - 1.0, out=my)
    elif callable(getattr(src, "clamp_samples", None)):  # e.g. a cube strip: never blend faces
        mx, my = src.clamp_samples(mx, my)  # type: ignore[attr-defined]
    map1: np.ndarray
    map2: np.ndarray | None
    if max(src.width, src.height) < _FIXED_POINT_LIMIT:
        map1, map2 = cv2.convertMaps(mx, my, cv2.CV_16SC2, nninterpolation=nearest)
    else:
        map1, map2 = mx, my
    invalid = np.flatnonzero(~valid)
    invalid = invalid.astype(np.int32) if valid.size < 2**31 else invalid
    for a in (map1, map2, invalid):
        if a is not None:
            a.setflags(write=False)
    return SamplingMaps(
        map1,
        map2,
        invalid,
        border,
        nearest,
        (int(src.width), int(src.height)),
        (int(dst.width), int(dst.height)),
    )


class _MapsCache:
    """A thread-safe LRU of :class:`SamplingMaps`, bounded by their total size in bytes."""

    def __init__(self, max_bytes: int) -> None:
        self.max_bytes = max_bytes
        self._items: OrderedDict[tuple, SamplingMaps] = OrderedDict()
        self._lock = threading.Lock()
        self.hits = 0
        self.misses = 0

    def get(self, key: tuple, build) -> SamplingMaps:
        with self._lock:
            if key in self._items:
                self.hits += 1
                self._items.move_to_end(key)
                return self._items[key]
            self.misses += 1
        maps = build()
        with self._lock:
            self._items[key] = maps
            while len(self._items) > 1 and sum(m.nbytes for m in self._items.values()) > self.max_bytes:
                self._items.popitem(last=False)
        return maps

    def clear(self) -> None:
        with self._lock:
            self._items.clear()
            self.hits = self.misses = 0

    def info(self) -> dict[str, int]:
        with self._lock:
            return {
                "hits": self.hits,
                "misses": self.misses,
                "entries": len(self._items),
                "bytes": sum(m.nbytes for m in self._items.values()),
                "max_bytes": self.max_bytes,
            }


_CACHE = _MapsCache(MAPS_CACHE_BYTES)


def sampling_maps(
    src: CameraModel,
    dst: CameraModel,
    rotation: np.ndarray | None = None,
    interpolation: Interpolation = "bilinear",
) -> SamplingMaps:
    """Cached :class:`SamplingMaps` from *src* to *dst* (see :func:`remap_maps`).

    The key is ``(src, dst, rotation, interpolation == "nearest")``: camera models
    are frozen dataclasses, so equal cameras share maps; bilinear and bicubic share
    one set of fixed-point maps. The cache keeps the most recently used maps up to
    :data:`MAPS_CACHE_BYTES`.
    """
    _check_interpolation(interpolation)
    r = _check_rotation(rotation)
    nearest = interpolation == "nearest"
    key = (src, dst, tuple(np.round(r, 12).ravel().tolist()), nearest)
    return _CACHE.get(key, lambda: _build_maps(src, dst, r, nearest))


def clear_maps_cache() -> None:
    """Drop every cached sampling map (and the cached pixel rays they were built from)."""
    _CACHE.clear()
    _all_dst_rays.cache_clear()


def maps_cache_info() -> dict[str, int]:
    """Cache statistics: ``hits``, ``misses``, ``entries``, ``bytes``, ``max_bytes``."""
    return _CACHE.info()


def remap(
    image: np.ndarray,
    src: CameraModel,
    dst: CameraModel,
    rotation: np.ndarray | None = None,
    *,
    interpolation: Interpolation = "bilinear",
    fill: float = 0,
    mask: bool = False,
) -> np.ndarray:
    """Resample an image taken by camera *src* into camera *dst*.

    Parameters
    ----------
    image : numpy.ndarray, shape (src.height, src.width) or (src.height, src.width, C)
    src, dst : camera model
    rotation : numpy.ndarray, shape (3, 3), optional
        Destination-frame rays to the source frame (see :func:`remap_maps`).
    interpolation : {"nearest", "bilinear", "bicubic"}
    fill : float or sequence of float
        Value where the source does not see the destination pixel's ray: one
        number, or one per channel of an ``(H, W, C)`` image.
    mask : bool
        The image is a label mask: sampled nearest whatever *interpolation* says.

    Returns
    -------
    numpy.ndarray, shape (dst.height, dst.width[, C]), the dtype of *image*

    Examples
    --------
    >>> pano = np.zeros((90, 180), np.uint8); pano[:, 90:] = 7  # longitudes >= 0 are labelled 7
    >>> from camrange.camera import pinhole_from_fov
    >>> face = remap(pano, Equirectangular(180, 90), pinhole_from_fov(90.0, None, 4, 4), mask=True)
    >>> face[0].tolist()
    [0, 0, 7, 7]
    """
    interpolation = "nearest" if mask else interpolation
    return sampling_maps(src, dst, rotation, interpolation).apply(image, interpolation, fill)


def valid_mask(src: CameraModel, dst: CameraModel, rotation: np.ndarray | None = None) -> np.ndarray:
    """Destination pixels whose ray the source sees, bool (dst.height, dst.width)."""
    return sampling_maps(src, dst, rotation, "bilinear").valid


# -- panoramas and cube maps -------------------------------------------------------------


def _equirect_of(image: np.ndarray, what: str = "panorama") -> Equirectangular:
    shape = np.shape(image)
    if len(shape) not in (2, 3):
        raise CamrangeError(f"{what}: expected an (H, 2H) or (H, 2H, C) image, got shape {shape}")
    if len(shape) == 3 and shape[2] == 0:
        raise CamrangeError(f"{what}: an image needs at least one channel, got shape {shape}")
    h, w = shape[:2]
    if h == 0:
        raise CamrangeError(f"{what}: an equirectangular image must be 2:1 and not empty, got {w}x{h}")
    if w != 2 * h:
        raise CamrangeError(f"{what}: an equirectangular image must be 2:1, got {w}x{h}")
    return Equirectangular(w, h)


def from_equirect(
    pano: np.ndarray,
    dst: CameraModel,
    yaw_deg: float = 0.0,
    pitch_deg: float = 0.0,
    roll_deg: float = 0.0,
    *,
    interpolation: Interpolation = "bilinear",
    fill: float = 0,
    mask: bool = False,
) -> np.ndarray:
    """A view (perspective, fisheye, cube strip, panorama) taken out of an equirectangular image.

    Parameters
    ----------
    pano : numpy.ndarray, shape (H, 2H) or (H, 2H, C)
    dst : camera model
        The view's camera, e.g. ``pinhole_from_fov(90, None, 1024, 1024)`` or
        ``Fisheye.from_fov("equidistant", 180, 1024, 1024)``.
    yaw_deg, pitch_deg, roll_deg : float
        Orientation of the view in the panorama (:func:`view_rotation`; pitch + down).
    interpolation, fill, mask
        As :func:`remap`.

    Returns
    -------
    numpy.ndarray, shape (dst.height, dst.width[, C])

    Raises
    ------
    CamrangeError
        The panorama is not an ``(H, 2H)`` or ``(H, 2H, C)`` image with ``C >= 1``,
        an angle is not finite, or *fill* is not one number or one per channel.
    """
    r = view_rotation(yaw_deg, pitch_deg, roll_deg)
    return remap(pano, _equirect_of(pano), dst, r, interpolation=interpolation, fill=fill, mask=mask)


def _check_size_wh(size_wh: Sequence[int], name: str = "size_wh") -> tuple[int, int]:
    """``(width, height)`` as two positive whole numbers of pixels, or :class:`CamrangeError`.

    Examples
    --------
    >>> _check_size_wh((256.0, 128))
    (256, 128)
    """
    try:
        values = list(size_wh)
    except TypeError:
        raise CamrangeError(f"{name} must be (width, height) in pixels, got {size_wh!r}") from None
    if len(values) != 2:
        raise CamrangeError(f"{name} must be two numbers (width, height), got {len(values)}: {size_wh!r}")
    for v in values:
        if not is_real_number(v) or not math.isfinite(v) or v != int(v) or v < 1:
            raise CamrangeError(f"{name} must be positive whole numbers of pixels, got {size_wh!r}")
    return int(values[0]), int(values[1])


def to_equirect(
    image: np.ndarray,
    src: CameraModel,
    size_wh: tuple[int, int] | None = None,
    yaw_deg: float = 0.0,
    pitch_deg: float = 0.0,
    roll_deg: float = 0.0,
    *,
    interpolation: Interpolation = "bilinear",
    fill: float = 0,
    mask: bool = False,
) -> np.ndarray:
    """An equirectangular panorama of what camera *src* sees (the rest is *fill*).

    Parameters
    ----------
    image : numpy.ndarray, shape (src.height, src.width[, C])
    src : camera model
    size_wh : (int, int), optional
        Panorama size, 2:1, in whole pixels; by default the height is ``round(pi * src.fx)`` (the
        source's resolution at its centre).
    yaw_deg, pitch_deg, roll_deg : float
        Orientation of the *src* camera in the panorama (:func:`view_rotation`).
    interpolation, fill, mask
        As :func:`remap`.

    Returns
    -------
    numpy.ndarray, shape (h, w[, C])
    """
    if size_wh is None:
        h = max(1, round(math.pi * src.fx))
        size_wh = (2 * h, h)
    w, h = _check_size_wh(size_wh)
    if w != 2 * h:
        raise CamrangeError(f"size_wh: an equirectangular image must be 2:1, got {w}x{h}")
    r = view_rotation(yaw_deg, pitch_deg, roll_deg).T
    return remap(image, src, Equirectangular(w, h), r, interpolation=interpolation, fill=fill, mask=mask)
