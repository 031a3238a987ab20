"""Boxes with class and distance drawn on an image, coloured by distance band.

Drawing never changes the caller's array: every function returns a new image.
Boxes use the :class:`~camrange.detect.detections.Detections` convention
(origin at the top-left corner of the top-left pixel).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np
from numpy.typing import ArrayLike

from camrange.errors import is_real_number, plain_number, whole_number

__all__ = ["BAND_COLORS_BGR", "DISTANCE_BANDS_M", "annotate", "band_color", "distance_label"]

#: Upper limits (m) of the distance bands: < 2.5 m, 2.5-5, 5-10, 10-20, >= 20 m.
DISTANCE_BANDS_M: tuple[float, ...] = (2.5, 5.0, 10.0, 20.0)

#: One colour per band (BGR), near = red to far = blue, then grey for "no distance".
BAND_COLORS_BGR: tuple[tuple[int, int, int], ...] = (
    (0, 0, 255),  # < 2.5 m: red
    (0, 140, 255),  # 2.5-5 m: orange
    (0, 220, 255),  # 5-10 m: yellow
    (0, 200, 0),  # 10-20 m: green
    (255, 120, 0),  # >= 20 m: blue
)
_NO_DISTANCE = (160, 160, 160)


def band_color(distance_m: float, bands_m: Sequence[float] = DISTANCE_BANDS_M) -> tuple[int, int, int]:
    """BGR colour of the band that *distance_m* falls in; grey for NaN.

    Examples
    --------
    >>> band_color(7.0), band_color(float("nan"))
    ((0, 220, 255), (160, 160, 160))
    """
    if not np.isfinite(distance_m):
        return _NO_DISTANCE
    index = int(np.searchsorted(np.asarray(bands_m), distance_m, side="right"))
    return BAND_COLORS_BGR[min(index, len(BAND_COLORS_BGR) - 1)]


def distance_label(class_name: str, distance_m: float, sigma_m: float = float("nan")) -> str:
    """``"person 7.4+-0.2 m"`` (decimetres below 100 m); ``"person ?"`` without a distance.

    Examples
    --------
    >>> distance_label("fence", 4.256, 0.0831), distance_label("car", 123.4)
    ('fence 4.3+-0.1 m', 'car 123 m')
    """
    if not np.isfinite(distance_m):
        return f"{class_name} ?"
    digits = 1 if distance_m < 100 else 0
    if np.isfinite(sigma_m):
        return f"{class_name} {distance_m:.{digits}f}+-{sigma_m:.{digits}f} m"
    return f"{class_name} {distance_m:.{digits}f} m"


def _boxes(xyxy: ArrayLike) -> np.ndarray:
    """*xyxy* as float64 ``(N, 4)``, refused as the distance engine and the tracker refuse it."""
    boxes = np.asarray(xyxy, dtype=np.float64)
    if boxes.size == 0 and boxes.ndim <= 2:
        return boxes.reshape(0, 4)
    if boxes.shape == (4,):
        raise ValueError("xyxy: expected shape (N, 4), got one flat box (4,): write [[x1, y1, x2, y2]]")
    if boxes.ndim != 2:
        raise ValueError(f"xyxy: expected shape (N, 4), got {boxes.shape}")
    if boxes.shape[1] != 4:  # a row of 8 values is not two boxes
        raise ValueError(f"xyxy: expected shape (N, 4), got {boxes.shape}")
    return boxes


def annotate(
    image: np.ndarray,
    xyxy: ArrayLike,
    class_names: Sequence[str],
    distance_m: ArrayLike | None = None,
    sigma_m: ArrayLike | None = None,
    *,
    bands_m: Sequence[float] = DISTANCE_BANDS_M,
    thickness: int = 2,
    font_scale: float | None = None,
) -> np.ndarray:
    """Draw boxes labelled with class and distance +- sigma on a copy of *image*.

    Parameters
    ----------
    image : numpy.ndarray, shape (H, W, 3) or (H, W), uint8
        BGR (or grey) image; not modified.
    xyxy : array_like, shape (N, 4)
        Boxes (px); rows with NaN are skipped.
    class_names : sequence of str, length N
        Class of each box.
    distance_m, sigma_m : array_like, shape (N,), optional
        Distance and its one-sigma error (m); without them boxes are grey and
        labelled with the class only.
    bands_m : sequence of float
        Band limits for the colours (:data:`DISTANCE_BANDS_M`).
    thickness : int
        Line width (px), a whole number from 1 to 1000 (``2.0`` is 2), or -1 for
        filled boxes (OpenCV's ``cv2.FILLED``).
    font_scale : float, optional
        Text size, > 0; by default scaled with the image height.

    Returns
    -------
    numpy.ndarray, shape (H, W, 3), uint8
        A new BGR image.

    Raises
    ------
    ValueError
        On mismatched lengths, boxes not ``(N, 4)`` (a flat ``(4,)`` box or a row of 8
        values, as :func:`~camrange.distance.estimate_distances` refuses them), a
        *thickness* not a whole number from 1 to 1000 (or -1) or a *font_scale* not > 0.
    TypeError
        If *thickness* or *font_scale* is not a number (a str, a bool).

    Examples
    --------
    >>> img = np.zeros((100, 100, 3), np.uint8)
    >>> out = annotate(img, [[10, 10, 50, 90]], ["person"], [4.0], [0.1])
    >>> int(img.sum()), tuple(int(c) for c in out[50, 10])  # input untouched; orange band
    (0, (0, 140, 255))
    """
    thickness = plain_number(thickness)  # type: ignore[assignment]
    if is_real_number(thickness) and thickness == -1:  # OpenCV's filled box (cv2.FILLED); -1.0 too
        thickness = -1
    else:
        thickness = whole_number("thickness", thickness, 1, 1000, " of pixels")
    if font_scale is not None:
        if not is_real_number(font_scale):
            raise TypeError(
                f"font_scale must be a number > 0, got {type(font_scale).__name__} {font_scale!r}"
            )
        if not (math.isfinite(font_scale) and font_scale > 0):
            raise ValueError(f"font_scale must be a finite number > 0, got {font_scale!r}")
        font_scale = float(font_scale)
    img = np.asarray(image)
    boxes = _boxes(xyxy)
    out = cv2.cvtColor(img, cv2.COLOR_GRAY2BGR) if img.ndim == 2 else img.copy()
    n = boxes.shape[0]
    names = list(class_names)
    dist = np.full(n, np.nan) if distance_m is None else np.asarray(distance_m, dtype=np.float64).reshape(-1)
    sig = np.full(n, np.nan) if sigma_m is None else np.asarray(sigma_m, dtype=np.float64).reshape(-1)
    if len(names) != n or dist.shape != (n,) or sig.shape != (n,):
        raise ValueError(
            f"annotate: {n} boxes need as many class names, distances and sigmas, "
            f"got {len(names)}, {dist.shape[0]}, {sig.shape[0]}"
        )
    scale = font_scale if font_scale is not None else max(0.35, out.shape[0] / 1000.0)
    font = cv2.FONT_HERSHEY_SIMPLEX
    # far boxes first, so that near labels end up on top
    order = np.argsort(-np.nan_to_num(dist, nan=np.inf), kind="stable")
    placed: list[tuple[int, int, int, int]] = []
    for i in order:
        if not np.isfinite(boxes[i]).all():
            continue
        colour = band_color(float(dist[i]), bands_m)
        x1, y1 = round(boxes[i, 0]), round(boxes[i, 1])
        x2, y2 = round(boxes[i, 2]) - 1, round(boxes[i, 3]) - 1  # last pixel inside the box
        cv2.rectangle(out, (x1, y1), (x2, y2), colour, thickness)
        text = distance_label(names[i], float(dist[i]), float(sig[i]))
        (tw, th), base = cv2.getTextSize(text, font, scale, 1)
        tx = min(max(x1, 0), max(out.shape[1] - tw - 2, 0))
        # above the box, moved up past labels already placed; below it if the top is reached
        ty = y1 - 3
        for _ in range(len(placed) + 1):
            rect = (tx, ty - th - 2, tx + tw + 2, ty + base)
            clash = [
                p for p in placed if rect[0] < p[2] and p[0] < rect[2] and rect[1] < p[3] and p[1] < rect[3]
            ]
            if not clash:
                break
            ty = min(p[1] for p in clash) - base - 1
        if ty - th - 2 < 0:
            ty = min(y2 + th + 3, out.shape[0] - base - 1)
        placed.append((tx, ty - th - 2, tx + tw + 2, ty + base))
        cv2.rectangle(out, (tx, ty - th - 2), (tx + tw + 2, ty + base), colour, -1)
        cv2.putText(out, text, (tx + 1, ty), font, scale, (0, 0, 0), 1, cv2.LINE_AA)
    return out
