"""The user-facing error type.

A :class:`CamrangeError` is a user's mistake (a bad camera file, a malformed
CSV, an unreadable image, an unknown model layout). The command-line interface
prints its message on one line and exits with code 2; the Python API lets it
propagate. It subclasses :class:`ValueError` so that library callers can catch
it as one.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from typing import TypeGuard

import numpy as np

__all__ = [
    "EXIT_USER_ERROR",
    "CamrangeError",
    "OptionalDependencyError",
    "check_shape",
    "class_name_list",
    "is_real_number",
    "parallel_arrays",
    "plain_number",
    "require",
    "whole_number",
]

EXIT_USER_ERROR = 2


class CamrangeError(ValueError):
    """A problem with the user's input, reported as one line and exit code 2."""


class OptionalDependencyError(CamrangeError, ImportError):
    """An optional dependency is missing; the message names the extra to install."""

    def __init__(self, package: str, extra: str, feature: str) -> None:
        super().__init__(f"{feature} needs the '{package}' package: pip install 'camrange[{extra}]'")


def require(module: str, extra: str, feature: str):
    """Import an optional dependency or raise :class:`OptionalDependencyError`.

    Parameters
    ----------
    module : str
        Module name to import, e.g. ``"matplotlib.pyplot"``.
    extra : str
        The camrange extra that installs it, e.g. ``"plot"``.
    feature : str
        What needs it, for the message.
    """
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise OptionalDependencyError(module.split(".")[0], extra, feature) from exc


def class_name_list(class_names: object, name: str = "class_names") -> list[str]:
    """The class names of a sequence as a list, refusing a single str.

    A str is a sequence of characters: ``list("person")`` would be six classes
    ``'p', 'e', ...``, so one name where one per box is expected is refused.

    Raises
    ------
    TypeError
        If *class_names* is a str or bytes, or not iterable.

    Examples
    --------
    >>> class_name_list(("person", "car"))
    ['person', 'car']
    >>> class_name_list("person")
    Traceback (most recent call last):
    ...
    TypeError: class_names: expected a sequence of class names, got a single str 'person' (write ['person'])
    """
    if isinstance(class_names, (str, bytes)):
        raise TypeError(
            f"{name}: expected a sequence of class names, got a single {type(class_names).__name__} "
            f"{class_names!r} (write [{class_names!r}])"
        )
    try:
        return list(class_names)  # type: ignore[call-overload]
    except TypeError:
        raise TypeError(
            f"{name}: expected a sequence of class names, got {type(class_names).__name__}"
        ) from None


def is_real_number(value: object) -> TypeGuard[float]:
    """Whether *value* is one real number: an int or float (numpy's too), not a bool, str or array.

    ``True`` is an ``int`` to Python, and ``"1.5"`` and ``np.array([1.5])`` are
    no numbers: each API check that takes a number asks this one question.

    Examples
    --------
    >>> [is_real_number(v) for v in (1, 2.5, np.float32(3), True, "1.5", np.array([1.5]), None)]
    [True, True, True, False, False, False, False]
    """
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def plain_number(value: object) -> object:
    """A 0-d numeric array (``np.array(0.3)``) as the Python number it holds; anything else as it is.

    For arguments that took such arrays before they were checked: stored as a
    number, it saves to JSON, hashes and cannot change under the object (an array
    kept would). Bool arrays stay arrays, refused as bools are.

    Examples
    --------
    >>> plain_number(np.array(0.3)), plain_number(np.array(3)), plain_number("3")
    (0.3, 3, '3')
    """
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
        return value.item()
    return value


def whole_number(name: str, value: object, minimum: int, maximum: int | None = None, unit: str = "") -> int:
    """*value* as an ``int``: an integer, or a float holding one (``3.0``), as class ids are read.

    A bool, a str or an array is a ``TypeError``; a fraction, NaN or a number outside
    ``[minimum, maximum]`` a ``ValueError``; each names *name* and the range (*unit*,
    such as ``" of pixels"``, follows "a whole number" in the message). The one
    check of counts and pixel sizes: the tracker's, annotate's, the cameras' image
    sizes (:func:`camrange.camera._math.whole_pixels`) and the cube faces'.

    Examples
    --------
    >>> whole_number("max_age", 3.0, 0)
    3
    >>> whole_number("thickness", 2.5, 1, 1000, " of pixels")
    Traceback (most recent call last):
    ...
    ValueError: thickness must be a whole number of pixels from 1 to 1000, got 2.5
    >>> whole_number("width", "640", 1, unit=" of pixels")
    Traceback (most recent call last):
    ...
    TypeError: width must be a positive whole number of pixels, got str '640'
    """
    value = plain_number(value)  # np.array(3): a number, as before the check
    if maximum is not None:
        wanted = f"a whole number{unit} from {minimum} to {maximum}"
    else:
        wanted = f"a positive whole number{unit}" if minimum == 1 else f"a whole number{unit} >= {minimum}"
    if not is_real_number(value):
        raise TypeError(f"{name} must be {wanted}, got {type(value).__name__} {value!r}")
    whole = isinstance(value, numbers.Integral) or (math.isfinite(value) and float(value).is_integer())
    if not whole or value < minimum or (maximum is not None and value > maximum):
        raise ValueError(f"{name} must be {wanted}, got {value}")  # np.float64(2.5) said as 2.5
    return int(value)


def check_shape(name: str, array: np.ndarray, shape: Sequence[int | None]) -> None:
    """Raise ``ValueError`` naming *name* unless the trailing axes of *array* match *shape*.

    Parameters
    ----------
    name : str
        Parameter name, for the message.
    array : numpy.ndarray
        The array to check.
    shape : sequence of int or None
        Expected trailing shape; ``None`` matches any length.

    Examples
    --------
    >>> check_shape("xyxy", np.zeros((3, 4)), (None, 4))
    >>> check_shape("xyxy", np.zeros((3, 5)), (None, 4))
    Traceback (most recent call last):
    ...
    ValueError: xyxy: expected shape (..., N, 4), got (3, 5)
    """
    tail = tuple(array.shape[len(array.shape) - len(shape) :]) if array.ndim >= len(shape) else ()
    ok = len(tail) == len(shape) and all(e is None or e == a for e, a in zip(shape, tail, strict=True))
    if not ok:
        raise ValueError(
            f"{name}: expected shape (..., {', '.join('N' if s is None else str(s) for s in shape)}), "
            f"got {array.shape}"  # a free axis is N (it printed "None")
        )


def parallel_arrays(**arrays: object) -> tuple[np.ndarray, ...]:
    """Float64 ``(N,)`` arrays of one length ``N >= 1`` (scalars become length 1), in order.

    Raises ``ValueError`` naming every argument and the shapes found otherwise.

    Examples
    --------
    >>> [a.tolist() for a in parallel_arrays(distance_m=[1, 2], height_px=[10, 20])]
    [[1.0, 2.0], [10.0, 20.0]]
    >>> parallel_arrays(a=[1, 2], b=[1])
    Traceback (most recent call last):
    ...
    ValueError: a and b must be (N,) arrays of one length N >= 1, got (2,) and (1,)
    """
    out = tuple(np.atleast_1d(np.asarray(a, dtype=np.float64)) for a in arrays.values())
    if len({a.shape for a in out}) != 1 or out[0].ndim != 1 or out[0].size == 0:
        names = list(arrays)
        joined = ", ".join(names[:-1]) + " and " + names[-1] if len(names) > 1 else names[0]
        shapes = ", ".join(str(a.shape) for a in out[:-1]) + " and " + str(out[-1].shape)
        raise ValueError(f"{joined} must be (N,) arrays of one length N >= 1, got {shapes}")
    return out
