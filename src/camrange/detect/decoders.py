"""Decoders of YOLO output tensors into candidate boxes, one function per layout.

Every decoder returns the same three things, before thresholds and NMS:
``xywh`` (centre x, centre y, width, height in network-input pixels),
``objectness`` (or ``None`` for anchor-free heads) and ``class_score``, so that
the confidence of class ``k`` is ``objectness * class_score[:, k]``.

Layouts (``N`` boxes, ``C`` classes):

``"yolov5"``
    ``(1, N, 5 + C)``: ``cx, cy, w, h`` in input pixels, objectness, class
    probabilities, all already activated. YOLOv5/v7 exports and the output of
    camrange's Darknet converter (:mod:`camrange.detect.darknet`).
``"yolov8"``
    ``(1, 4 + C, N)``: ``cx, cy, w, h`` in input pixels then class
    probabilities, no objectness (YOLOv8, YOLOv11, anchor-free).
``"darknet"``
    One raw convolution output per detection head, ``(1, A * (5 + C), H, W)``,
    decoded as Darknet's ``[yolo]`` layer (``get_yolo_box`` in
    ``src/yolo_layer.c``): ``x = (cx + s * sigmoid(tx) - (s - 1) / 2) * stride``,
    ``w = anchor_w * exp(tw)``, objectness and class scores through a
    sigmoid (``s`` is ``scale_x_y``).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from camrange.errors import CamrangeError

__all__ = [
    "YOLOV3_ANCHORS_WH",
    "YOLOV3_TINY_ANCHORS_WH",
    "decode_darknet",
    "decode_yolov5",
    "decode_yolov8",
    "default_anchors",
    "yolov5_candidates",
]

#: YOLOv3 / YOLOv4 COCO anchors (w, h) in input pixels of a 416 network, fine head first.
YOLOV3_ANCHORS_WH: tuple[tuple[float, float], ...] = (
    (10, 13), (16, 30), (33, 23), (30, 61), (62, 45), (59, 119), (116, 90), (156, 198), (373, 326),
)  # fmt: skip
#: YOLOv3-tiny / YOLOv4-tiny anchors (w, h), fine head first.
YOLOV3_TINY_ANCHORS_WH: tuple[tuple[float, float], ...] = (
    (10, 14), (23, 27), (37, 58), (81, 82), (135, 169), (344, 319),
)  # fmt: skip

Decoded = tuple[np.ndarray, np.ndarray | None, np.ndarray]


def _sigmoid(x: np.ndarray) -> np.ndarray:
    return 0.5 * (1.0 + np.tanh(0.5 * x))  # overflow-free logistic


def decode_yolov5(output: np.ndarray) -> Decoded:
    """Decode a ``(1, N, 5 + C)`` output (boxes already in input pixels).

    Returns
    -------
    xywh : numpy.ndarray, shape (N, 4), float32, input pixels
    objectness : numpy.ndarray, shape (N,)
    class_score : numpy.ndarray, shape (N, C)
    """
    out = _yolov5_rows(output)
    return out[:, :4], out[:, 4], out[:, 5:]


def yolov5_candidates(output: np.ndarray, min_objectness: float) -> Decoded:
    """:func:`decode_yolov5` of the rows whose objectness reaches *min_objectness* only.

    The candidate rows (a few of thousands) are gathered whole before any column
    is read: on an output onnxruntime has just written, the strided column
    gathers of a boolean mask cost more than the rest of the decoding.

    Returns
    -------
    xywh : numpy.ndarray, shape (K, 4), input pixels
    objectness : numpy.ndarray, shape (K,)
    class_score : numpy.ndarray, shape (K, C)
    """
    out = _yolov5_rows(output)
    rows = out[np.flatnonzero(out[:, 4] >= min_objectness)]
    return rows[:, :4], rows[:, 4], rows[:, 5:]


def _yolov5_rows(output: np.ndarray) -> np.ndarray:
    out = np.asarray(output)
    if out.ndim == 3:
        out = out[0]
    if out.ndim != 2 or out.shape[1] < 6:
        raise CamrangeError(f"yolov5 layout: expected (1, N, 5 + C), got {np.shape(output)}")
    return out


def decode_yolov8(output: np.ndarray) -> Decoded:
    """Decode a ``(1, 4 + C, N)`` anchor-free output (YOLOv8 / YOLOv11).

    Returns
    -------
    xywh : numpy.ndarray, shape (N, 4), input pixels
    objectness : None
    class_score : numpy.ndarray, shape (N, C)
    """
    out = np.asarray(output)
    if out.ndim == 3:
        out = out[0]
    if out.ndim != 2 or out.shape[0] < 5:
        raise CamrangeError(f"yolov8 layout: expected (1, 4 + C, N), got {np.shape(output)}")
    out = out.T
    return out[:, :4], None, out[:, 4:]


def default_anchors(num_heads: int) -> list[list[tuple[float, float]]]:
    """Default anchors per head, **in the order of grid size, finest first**.

    Three heads get the YOLOv3/v4 anchors, two the tiny ones, three per head.

    Raises
    ------
    CamrangeError
        For another number of heads (anchors must then be given).
    """
    table = {3: YOLOV3_ANCHORS_WH, 2: YOLOV3_TINY_ANCHORS_WH}
    if num_heads not in table:
        raise CamrangeError(f"no default anchors for {num_heads} raw YOLO heads; pass anchors explicitly")
    anchors = list(table[num_heads])
    return [anchors[3 * i : 3 * i + 3] for i in range(num_heads)]


def decode_darknet(
    heads: Sequence[np.ndarray],
    input_size_wh: tuple[int, int],
    anchors_wh: Sequence[Sequence[tuple[float, float]]] | None = None,
    scale_x_y: Sequence[float] | None = None,
) -> Decoded:
    """Decode raw Darknet ``[yolo]`` head outputs.

    Parameters
    ----------
    heads : sequence of numpy.ndarray, each shape (1, A * (5 + C), H, W)
        Raw (not activated) convolution outputs, in any order.
    input_size_wh : (int, int)
        Network input width and height, pixels; ``stride = input / grid``.
    anchors_wh : sequence of sequence of (float, float), optional
        Anchors (w, h) in input pixels for each head, **in the order of**
        *heads*. By default :func:`default_anchors`, given to the heads from
        the finest grid to the coarsest.
    scale_x_y : sequence of float, optional
        Darknet's ``scale_x_y`` per head (1 for YOLOv3, 1.05-1.2 for YOLOv4).

    Returns
    -------
    xywh : numpy.ndarray, shape (N, 4), input pixels
        ``N = sum(A * H * W)``, ordered head by head, then anchor, row, column.
    objectness : numpy.ndarray, shape (N,)
    class_score : numpy.ndarray, shape (N, C)

    Examples
    --------
    All-zero logits on a 1x1 grid of a 32x32 input: the box sits at the cell
    centre (16, 16) with the anchor's size, objectness 0.5.

    >>> xywh, obj, cls = decode_darknet([np.zeros((1, 6, 1, 1))], (32, 32), [[(10, 14)]])
    >>> xywh.tolist(), obj.tolist()
    ([[16.0, 16.0, 10.0, 14.0]], [0.5])
    """
    if anchors_wh is None:
        finest_first = sorted(range(len(heads)), key=lambda i: -heads[i].shape[-1])
        defaults = default_anchors(len(heads))
        anchors_wh = [defaults[0]] * len(heads)
        for rank, i in enumerate(finest_first):
            anchors_wh[i] = defaults[rank]
    if len(anchors_wh) != len(heads):
        raise CamrangeError(f"{len(heads)} YOLO heads but anchors for {len(anchors_wh)}")
    scales = [1.0] * len(heads) if scale_x_y is None else [float(s) for s in scale_x_y]
    in_w, in_h = input_size_wh
    boxes, objs, classes = [], [], []
    for head, anchors, s in zip(heads, anchors_wh, scales, strict=True):
        if head.ndim != 4 or head.shape[0] != 1:
            raise CamrangeError(f"darknet layout: expected heads (1, A*(5+C), H, W), got {head.shape}")
        a = len(anchors)
        _, ch, h, w = head.shape
        if ch % a or ch // a < 6:
            raise CamrangeError(f"darknet head {head.shape}: channels not a multiple of {a} x (5 + C)")
        t = head.reshape(a, ch // a, h, w).transpose(0, 2, 3, 1).astype(np.float64)  # (A, H, W, 5+C)
        gy, gx = np.mgrid[0:h, 0:w]
        anchor = np.asarray(anchors, np.float64).reshape(a, 1, 1, 2)
        xy = (s * _sigmoid(t[..., :2]) - 0.5 * (s - 1.0) + np.stack([gx, gy], -1)) * (
            in_w / w,
            in_h / h,
        )
        wh = np.exp(np.minimum(t[..., 2:4], 50.0)) * anchor
        boxes.append(np.concatenate([xy, wh], -1).reshape(-1, 4))
        objs.append(_sigmoid(t[..., 4]).reshape(-1))
        classes.append(_sigmoid(t[..., 5:]).reshape(a * h * w, -1))
    return np.concatenate(boxes), np.concatenate(objs), np.concatenate(classes)
