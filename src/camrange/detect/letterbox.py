"""Letterbox pre-processing: fit an image into the network input, keep its aspect ratio.

The image is resized by one factor so that it fits the input, centred, and
the borders are filled with grey (Ultralytics uses 114, Darknet 0.5 * 255).
The network sees NCHW float32 in one of two :data:`INPUT_FORMATS`: ``"rgb01"``
(RGB in [0, 1], what YOLO exports expect) or ``"bgr255"`` (BGR in [0, 255], as
OpenCV decodes it; camrange's Darknet converter folds the channel swap and the
1/255 into the first convolution, which saves the pipeline a pass over the
blob). :class:`Letterbox` remembers the mapping so boxes found in input pixels
go back to image pixels.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, get_args

import cv2
import numpy as np

from camrange.errors import check_shape

__all__ = ["INPUT_FORMATS", "InputFormat", "Letterbox", "aspect_input_size", "letterbox"]

InputFormat = Literal["rgb01", "bgr255"]
#: Pixel formats of a network input: RGB scaled to [0, 1], or BGR in [0, 255].
INPUT_FORMATS: tuple[str, ...] = get_args(InputFormat)


@dataclass(frozen=True)
class Letterbox:
    """The map from image pixels to network-input pixels: ``u_in = u * scale + pad``.

    Parameters
    ----------
    scale_xy : (float, float)
        Input pixels per image pixel along x and y (equal up to rounding of the
        resized size).
    pad_xy_px : (int, int)
        Left and top border, input pixels.
    image_size_wh : (int, int)
        Original image width and height, pixels.
    input_size_wh : (int, int)
        Network input width and height, pixels.
    """

    scale_xy: tuple[float, float]
    pad_xy_px: tuple[int, int]
    image_size_wh: tuple[int, int]
    input_size_wh: tuple[int, int]

    def to_image(self, xyxy_input: np.ndarray, clip: bool = True) -> np.ndarray:
        """Map boxes from input pixels to image pixels.

        Parameters
        ----------
        xyxy_input : numpy.ndarray, shape (N, 4)
            Boxes in network-input pixels.
        clip : bool
            Clip to the image, ``[0, width] x [0, height]``.

        Returns
        -------
        numpy.ndarray, shape (N, 4), float64
            Boxes in image pixels.

        Examples
        --------
        A 640x480 image in a 416x416 input: scale 0.65, 52 px border above.

        >>> lb = Letterbox((0.65, 0.65), (0, 52), (640, 480), (416, 416))
        >>> lb.to_image(np.array([[0.0, 52.0, 65.0, 117.0]])).tolist()
        [[0.0, 0.0, 100.0, 100.0]]
        """
        xyxy = np.asarray(xyxy_input, np.float64)
        check_shape("xyxy_input", xyxy, (None, 4))
        if clip and len(xyxy) <= _SMALL_BOXES:
            small = self._to_image_small(xyxy.tolist())
            if small is not None:
                return np.array(small, np.float64).reshape(-1, 4)
        scale = np.array(self.scale_xy * 2)
        pad = np.array(self.pad_xy_px * 2, np.float64)
        out = (xyxy - pad) / scale
        if clip:
            w, h = self.image_size_wh
            out = np.clip(out, 0.0, np.array([w, h, w, h], np.float64))
        return out

    def _to_image_small(self, boxes: list[list[float]]) -> list[list[float]] | None:
        """:meth:`to_image` (clipped) of finite boxes on floats, same operations; None if not finite."""
        if not all(math.isfinite(v) for box in boxes for v in box):
            return None
        (sx, sy), (px, py), (w, h) = self.scale_xy, self.pad_xy_px, self.image_size_wh
        # max(0.0, v) first: np.clip turns -0.0 into 0.0, as this does
        return [
            [
                min(max(0.0, (x1 - px) / sx), w),
                min(max(0.0, (y1 - py) / sy), h),
                min(max(0.0, (x2 - px) / sx), w),
                min(max(0.0, (y2 - py) / sy), h),
            ]
            for x1, y1, x2, y2 in boxes
        ]


#: Up to this many boxes, :meth:`Letterbox.to_image` maps them on Python floats (a video
#: frame's few detections): right after an inference its eight numpy calls cost 0.17 ms,
#: the float loop 0.06 ms.
_SMALL_BOXES = 8


def aspect_input_size(
    image_wh: tuple[int, int], nominal_wh: tuple[int, int], stride: int = 32
) -> tuple[int, int]:
    """A network input of the image's aspect ratio and about the nominal input's pixel count.

    For a model whose input height and width are free: a 1242x375 KITTI frame
    letterboxed into 416x416 is 416x126 of image and 290 rows of border; at
    736x224, about the same compute, it is 736x222 of image, 1.8x the resolution.

    Parameters
    ----------
    image_wh : (int, int)
        Frame width and height, pixels.
    nominal_wh : (int, int)
        The model's own input size (its pixel budget), pixels.
    stride : int
        Both sides are multiples of it (YOLO's 32), at least one stride.

    Returns
    -------
    (int, int)
        Input width and height: ``w * h`` within a stride's rounding of
        ``nominal_w * nominal_h``, ``w / h`` the nearest the stride allows to the
        image's.

    Examples
    --------
    >>> aspect_input_size((1242, 375), (416, 416)), aspect_input_size((640, 480), (416, 416))
    ((736, 224), (480, 352))
    >>> aspect_input_size((1000, 1000), (416, 416))
    (416, 416)
    """
    w, h = (int(v) for v in image_wh)
    if w <= 0 or h <= 0:
        raise ValueError(f"image_wh must be positive, got {image_wh}")
    area = float(nominal_wh[0]) * float(nominal_wh[1])
    aspect = w / h
    in_h = max(stride, stride * round(min(math.sqrt(area / aspect), area / stride) / stride))
    in_w = max(stride, stride * round(min(in_h * aspect, area / in_h) / stride))  # the budget caps it
    return in_w, in_h


def letterbox(
    image_bgr: np.ndarray,
    input_size_wh: tuple[int, int],
    pad_value: int = 114,
    out: np.ndarray | None = None,
    input_format: InputFormat = "rgb01",
    fill_border: bool = True,
) -> tuple[np.ndarray, Letterbox]:
    """Resize *image_bgr* into the network input with borders; return the blob and the map.

    Parameters
    ----------
    image_bgr : numpy.ndarray, shape (H, W, 3) or (H, W), uint8
        OpenCV image (BGR; grey and BGRA are converted). Not modified.
    input_size_wh : (int, int)
        Network input width and height, pixels.
    pad_value : int
        Grey level of the border, 0-255.
    out : numpy.ndarray, shape (1, 3, input_h, input_w), float32, optional
        C-contiguous buffer to write the blob into (and return), so that a video
        loop does not allocate 2 MB per frame; a new array when omitted.
    input_format : {"rgb01", "bgr255"}
        RGB in [0, 1] (YOLO exports), or BGR in [0, 255] (models whose first
        layer does the swap and the scaling, as the converter writes them).
    fill_border : bool
        Write the borders. ``False`` leaves them as they are in *out*: for a
        buffer that already holds this geometry's borders (a video loop, whose
        frames share one size), which saves a quarter of the blob's writes.

    Returns
    -------
    blob : numpy.ndarray, shape (1, 3, input_h, input_w), float32
        In *input_format*.
    transform : Letterbox
        The map back to image pixels.

    Notes
    -----
    The image is resized in ``uint8`` (bilinear) and cast into the blob's
    channel planes in one pass (``"rgb01"``: channels reversed, then scaled by
    1/255 in place), the borders filled with ``pad_value`` (``/ 255``): the
    same values as ``cv2.dnn.blobFromImage`` on a padded canvas (within 1
    float32 ulp) at a quarter of its time.

    Examples
    --------
    >>> blob, lb = letterbox(np.zeros((480, 640, 3), np.uint8), (416, 416))
    >>> blob.shape, lb.pad_xy_px
    ((1, 3, 416, 416), (0, 52))
    """
    image = np.asarray(image_bgr)
    if image.dtype != np.uint8:
        raise ValueError(f"image_bgr: expected dtype uint8, got {image.dtype}")
    if image.ndim == 2:
        image = cv2.cvtColor(image, cv2.COLOR_GRAY2BGR)
    elif image.ndim == 3 and image.shape[2] == 4:
        image = cv2.cvtColor(image, cv2.COLOR_BGRA2BGR)
    if image.ndim != 3 or image.shape[2] != 3 or image.shape[0] == 0 or image.shape[1] == 0:
        raise ValueError(f"image_bgr: expected shape (H, W, 3), got {np.shape(image_bgr)}")
    if input_format not in INPUT_FORMATS:
        raise ValueError(f"input_format: expected one of {INPUT_FORMATS}, got {input_format!r}")
    h, w = image.shape[:2]
    in_w, in_h = (int(v) for v in input_size_wh)
    scale = min(in_w / w, in_h / h)
    new_w, new_h = max(1, round(w * scale)), max(1, round(h * scale))
    left, top = (in_w - new_w) // 2, (in_h - new_h) // 2
    if out is None:
        blob = np.empty((1, 3, in_h, in_w), np.float32)
    else:
        blob = out
        if blob.shape != (1, 3, in_h, in_w) or blob.dtype != np.float32 or not blob.flags.c_contiguous:
            raise ValueError(
                f"out: expected a C-contiguous float32 array of shape (1, 3, {in_h}, {in_w}), "
                f"got {blob.dtype} {blob.shape}"
            )
    unit = input_format == "rgb01"
    if fill_border or out is None:
        pad = np.float32(pad_value / 255.0 if unit else pad_value)
        blob[:, :, :top] = pad
        blob[:, :, top + new_h :] = pad
        blob[:, :, top : top + new_h, :left] = pad
        blob[:, :, top : top + new_h, left + new_w :] = pad
    if (new_w, new_h) == (w, h):
        resized = image
    else:
        resized = cv2.resize(image, (new_w, new_h), interpolation=cv2.INTER_LINEAR)
    inside = blob[0, :, top : top + new_h, left : left + new_w]
    # one cast pass HWC -> CHW (cheaper right after an inference than a split and
    # three plane copies); rgb01 reverses the channels and scales in place
    np.copyto(inside, (resized[:, :, ::-1] if unit else resized).transpose(2, 0, 1), casting="unsafe")
    if unit:
        np.multiply(inside, _INV_255, out=inside)
    transform = Letterbox((new_w / w, new_h / h), (left, top), (w, h), (in_w, in_h))
    return blob, transform


_INV_255 = np.float32(1.0 / 255.0)
