"""Small vectorised helpers shared by the camera models."""

from __future__ import annotations

import numpy as np

from camrange.errors import check_shape, is_real_number, whole_number

__all__ = [
    "as_points",
    "check_finite",
    "check_focal_lengths",
    "check_image_size",
    "check_number",
    "check_principal_point",
    "normalize",
    "principal_point_outside",
    "propagate_nan",
    "propagate_nonfinite",
    "rays_from_angles",
    "stack_last",
    "whole_pixels",
]


def as_points(name: str, array: np.ndarray | list | tuple, dim: int) -> np.ndarray:
    """Return *array* as float64 with a trailing axis of length *dim* (shape-checked)."""
    out = np.asarray(array, dtype=np.float64)
    check_shape(name, out, (dim,))
    return out


def normalize(vectors: np.ndarray) -> np.ndarray:
    """Unit vectors along the last axis; zero vectors and any with a NaN or infinite entry become NaN.

    Vectors whose squared length exceeds the float range (a pixel 1e300 px off
    the axis) are scaled down first, so they still give unit vectors.

    Examples
    --------
    >>> normalize(np.array([[1e300, 0.0, 1.0], [np.inf, 0.0, 1.0]])).tolist()
    [[1.0, 0.0, 1e-300], [nan, nan, nan]]
    """
    with np.errstate(over="ignore"):
        norm = np.linalg.norm(vectors, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        huge = np.isinf(norm)
        if huge.any():  # the sum of squares overflowed (or an entry is inf: inf / inf gives NaN)
            vectors = vectors / np.where(huge, np.abs(vectors).max(axis=-1, keepdims=True), 1.0)
            norm = np.linalg.norm(vectors, axis=-1, keepdims=True)
        return np.where(norm > 0, vectors / norm, np.nan)


def stack_last(first: np.ndarray, *columns: np.ndarray | float) -> np.ndarray:
    """``np.stack((first, *columns), axis=-1)`` in float64; *first* sets the shape, scalars broadcast.

    Written into one preallocated array: the distance engine stacks a few
    coordinates of 1-3 boxes per frame, where ``np.stack``'s generality costs more
    than the copy.

    Examples
    --------
    >>> stack_last(np.array([1.0, 2.0]), np.array([3.0, 4.0]), 1.0).tolist()
    [[1.0, 3.0, 1.0], [2.0, 4.0, 1.0]]
    """
    out = np.empty((*np.shape(first), 1 + len(columns)))
    out[..., 0] = first
    for i, column in enumerate(columns, 1):
        out[..., i] = column
    return out


def rays_from_angles(theta: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Unit rays from off-axis angle *theta* and image-plane azimuth *phi* (radians).

    ``phi`` is measured in the image plane from +x (right) towards +y (down).
    """
    s = np.sin(theta)
    return np.stack([s * np.cos(phi), s * np.sin(phi), np.cos(theta)], axis=-1)


def propagate_nan(inputs: np.ndarray, outputs: np.ndarray) -> np.ndarray:
    """Set whole output rows to NaN where any input coordinate is NaN (in place; returns it)."""
    bad = np.isnan(inputs).any(axis=-1)
    if bad.any():
        outputs[bad] = np.nan
    return outputs


def propagate_nonfinite(inputs: np.ndarray, outputs: np.ndarray) -> np.ndarray:
    """Set whole output rows to NaN where any input coordinate is NaN or infinite (in place; returns it).

    For pixels: no ray passes through a pixel at infinity (a point at infinity
    still has a direction, so :meth:`project` uses :func:`propagate_nan`).
    """
    bad = ~np.isfinite(inputs).all(axis=-1)
    if bad.any():
        outputs[bad] = np.nan
    return outputs


def check_number(name: str, value: object, unit: str = "") -> None:
    """Raise ``TypeError`` naming *name* unless *value* is a real number (not a bool, string or array).

    Examples
    --------
    >>> check_number("height_m", 1.5)
    >>> check_number("height_m", "1.5", "m")
    Traceback (most recent call last):
    ...
    TypeError: height_m must be a number (m), got str '1.5'
    """
    if not is_real_number(value):
        what = f" ({unit})" if unit else ""
        raise TypeError(f"{name} must be a number{what}, got {type(value).__name__} {value!r}")


def whole_pixels(name: str, value: object, minimum: int = 1) -> int:
    """*value* as an ``int`` number of pixels, or ``ValueError``/``TypeError`` naming *name*.

    A whole number ``>= minimum`` and at most :data:`MAX_IMAGE_SIDE_PX`; a float
    holding one (``640.0``) gives the ``int``; a bool, a string or an array is a
    ``TypeError``.

    Examples
    --------
    >>> whole_pixels("width", 640.0)
    640
    >>> whole_pixels("width", float("nan"))
    Traceback (most recent call last):
    ...
    ValueError: width must be a positive whole number of pixels, got nan
    """
    number = whole_number(name, value, minimum, unit=" of pixels")  # an int: exact, any size
    if number > MAX_IMAGE_SIDE_PX:
        raise ValueError(f"{name} must be at most {MAX_IMAGE_SIDE_PX} px, got {number}")
    return number


#: Focal lengths (px) a camera may have: beyond them no lens and sensor exist, and the
#: projections lose their precision (a Kannala-Brandt k1 of 1e300 derived 1e-298 px).
FOCAL_RANGE_PX = (1e-3, 1e9)

#: The largest image side (px) of a camera: 2^16 (a side of 2^40 asked numpy for 8 TiB).
MAX_IMAGE_SIDE_PX = 65536


def check_focal_lengths(model: object, names: tuple[str, ...] = ("fx", "fy")) -> None:
    """Raise ``ValueError`` naming the first of *names* not a focal length in :data:`FOCAL_RANGE_PX` (px)."""
    lo, hi = FOCAL_RANGE_PX
    for name in names:
        value = getattr(model, name)
        check_number(name, value, "px")
        if not np.isfinite(value) or value <= 0:
            raise ValueError(f"{name} must be a positive focal length in pixels, got {value}")
        if not lo <= value <= hi:
            raise ValueError(f"{name} must be a focal length from {lo:g} to {hi:g} px, got {value:g}")


def check_image_size(model: object, minimum: int = 1) -> None:
    """Raise unless ``width`` and ``height`` are whole numbers of pixels >= *minimum* (:func:`whole_pixels`).

    At most :data:`MAX_IMAGE_SIDE_PX` a side. A frozen dataclass *model* gets
    them as ``int`` (``640.0`` and ``np.int64(640)`` become ``640``).
    """
    for name in ("width", "height"):
        value = getattr(model, name)
        side = whole_pixels(name, value, minimum)
        if type(value) is not int:
            object.__setattr__(model, name, side)


def check_finite(model: object, names: tuple[str, ...]) -> None:
    """Raise ``ValueError`` naming the first of *names* that is not a finite number (NaN, inf)."""
    for name in names:
        value = getattr(model, name)
        check_number(name, value)
        if not np.isfinite(value):
            raise ValueError(f"{name} must be finite, got {value}")


def check_principal_point(model: object) -> None:
    """Raise ``ValueError`` unless ``cx, cy`` lie no farther outside the image than its own size.

    The image spans ``[-0.5, width - 0.5]``; ``cx`` may range over
    ``[-width - 0.5, 2 * width - 0.5]`` (likewise ``cy`` with ``height``). A
    crop of a larger frame may hold its principal point outside itself, but one
    farther out than that is a unit or typing mistake (``cx 1e9`` put every
    pixel 90 degrees off the axis and ground distances at millions of metres).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> check_principal_point(SimpleNamespace(cx=-600.0, cy=239.5, width=640, height=480))
    >>> check_principal_point(SimpleNamespace(cx=1e9, cy=239.5, width=640, height=480))
    Traceback (most recent call last):
    ...
    ValueError: cx must be from -640.5 to 1279.5 px (no farther outside the image than its ...), got 1e+09
    """
    for name, side in (("cx", "width"), ("cy", "height")):
        value, size = getattr(model, name), getattr(model, side)
        low, high = -size - 0.5, 2 * size - 0.5
        if not low <= value <= high:
            raise ValueError(
                f"{name} must be from {low:g} to {high:g} px "
                f"(no farther outside the image than its {side}, {size} px), got {value:g}"
            )


def principal_point_outside(model: object) -> tuple[str, ...]:
    """Which of ``cx, cy`` lie outside the image ``[-0.5, size - 0.5]`` (px); none for a centred model.

    Allowed (:func:`check_principal_point` bounds them), as a crop's may, but
    more often intrinsics for another resolution (``cx 960`` of a 1920x1080
    calibration on a 640x480 image): the CLI warns.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> principal_point_outside(SimpleNamespace(cx=960.0, cy=540.0, width=640, height=480))
    ('cx', 'cy')
    >>> principal_point_outside(SimpleNamespace(cx=639.5, cy=-0.5, width=640, height=480))
    ()
    """
    outside = []
    for name, side in (("cx", "width"), ("cy", "height")):
        value = getattr(model, name, None)
        if value is not None and not -0.5 <= value <= getattr(model, side) - 0.5:
            outside.append(name)
    return tuple(outside)
