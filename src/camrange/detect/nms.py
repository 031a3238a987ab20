"""Box overlap and class-aware non-maximum suppression.

Greedy NMS as in Darknet and Ultralytics: sort by score, keep the best box,
drop the boxes of the same class whose IoU with it exceeds the threshold,
repeat. OpenCV's ``cv2.dnn.NMSBoxesBatched`` does this in C++ when present;
:func:`nms_numpy` is the vectorised fallback and the reference in the tests.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np

from camrange.errors import check_shape

__all__ = ["NMS_BACKENDS", "box_iou", "nms", "nms_numpy"]

NmsBackend = Literal["auto", "opencv", "numpy"]
NMS_BACKENDS: tuple[str, ...] = ("auto", "opencv", "numpy")


def box_iou(a_xyxy: np.ndarray, b_xyxy: np.ndarray) -> np.ndarray:
    """Intersection over union of every pair of boxes.

    Parameters
    ----------
    a_xyxy : numpy.ndarray, shape (N, 4), pixels
    b_xyxy : numpy.ndarray, shape (M, 4), pixels

    Returns
    -------
    numpy.ndarray, shape (N, M), float64
        IoU in [0, 1]; 0 where the union is empty (degenerate boxes), NaN for NaN boxes.

    Examples
    --------
    Two 2x2 squares overlapping in a 1x2 strip: 2 / (4 + 4 - 2) = 1/3.

    >>> box_iou(np.array([[0, 0, 2, 2]]), np.array([[1, 0, 3, 2]])).round(4).tolist()
    [[0.3333]]
    """
    a = np.asarray(a_xyxy, dtype=np.float64)
    b = np.asarray(b_xyxy, dtype=np.float64)
    check_shape("a_xyxy", a, (None, 4))
    check_shape("b_xyxy", b, (None, 4))
    lt = np.maximum(a[:, None, :2], b[None, :, :2])
    rb = np.minimum(a[:, None, 2:], b[None, :, 2:])
    inter = np.prod(np.clip(rb - lt, 0.0, None), axis=2)
    area_a = np.prod(np.clip(a[:, 2:] - a[:, :2], 0.0, None), axis=1)
    area_b = np.prod(np.clip(b[:, 2:] - b[:, :2], 0.0, None), axis=1)
    union = area_a[:, None] + area_b[None, :] - inter
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(union > 0, inter / np.where(union > 0, union, 1.0), 0.0)


def nms_numpy(
    xyxy: np.ndarray,
    score: np.ndarray,
    class_id: np.ndarray,
    iou_threshold: float,
    max_detections: int | None = None,
) -> np.ndarray:
    """Class-aware greedy NMS in numpy; see :func:`nms`."""
    n = len(score)
    if n == 0:
        return np.zeros(0, np.int64)
    boxes = np.asarray(xyxy, np.float64)
    # Shift each class to its own region of the plane so boxes of different
    # classes never overlap: one NMS pass then acts per class.
    span = float(np.abs(boxes).max()) * 2.0 + 1.0
    shifted = boxes + (np.asarray(class_id, np.float64) * span)[:, None]
    order = np.argsort(-np.asarray(score, np.float64), kind="stable")
    keep: list[int] = []
    limit = n if max_detections is None else max_detections
    while order.size and len(keep) < limit:
        best = int(order[0])
        keep.append(best)
        if order.size == 1:
            break
        iou = box_iou(shifted[best : best + 1], shifted[order[1:]])[0]
        order = order[1:][iou <= iou_threshold]
    return np.array(keep, dtype=np.int64)


def nms(
    xyxy: np.ndarray,
    score: np.ndarray,
    class_id: np.ndarray,
    iou_threshold: float = 0.45,
    max_detections: int | None = 300,
    backend: NmsBackend = "auto",
) -> np.ndarray:
    """Class-aware non-maximum suppression.

    Parameters
    ----------
    xyxy : numpy.ndarray, shape (N, 4), pixels
        Finite candidate boxes.
    score : numpy.ndarray, shape (N,)
        Confidence of each box.
    class_id : numpy.ndarray, shape (N,), int
        Boxes only suppress boxes of the same class.
    iou_threshold : float
        A box is dropped when its IoU with a kept box of its class exceeds this.
    max_detections : int or None
        Keep at most this many boxes (the highest scores).
    backend : {"auto", "opencv", "numpy"}
        ``"auto"`` uses ``cv2.dnn.NMSBoxesBatched`` when OpenCV has it.

    Returns
    -------
    numpy.ndarray, shape (K,), int64
        Indices of the kept boxes, highest score first.

    Examples
    --------
    >>> boxes = np.array([[0, 0, 10, 10], [1, 1, 10, 10], [0, 0, 10, 10]], float)
    >>> nms(boxes, np.array([0.5, 0.9, 0.8]), np.array([0, 0, 1])).tolist()
    [1, 2]
    """
    xyxy = np.asarray(xyxy, np.float64)
    check_shape("xyxy", xyxy, (None, 4))
    score = np.asarray(score)
    class_id = np.asarray(class_id)
    if len(score) <= 1:  # nothing to suppress
        return np.zeros(len(score), np.int64)
    use_cv = backend == "opencv" or (backend == "auto" and _has_batched_nms())
    if not use_cv:
        return nms_numpy(xyxy, score, class_id, iou_threshold, max_detections)
    import cv2

    xywh = np.concatenate([xyxy[:, :2], xyxy[:, 2:] - xyxy[:, :2]], axis=1)
    batched: Any = cv2.dnn.NMSBoxesBatched  # stubs want sequences; arrays are accepted
    keep = batched(
        xywh,
        score.astype(np.float32),
        class_id.astype(np.int32),
        -1.0,
        float(iou_threshold),
        top_k=0 if max_detections is None else int(max_detections),
    )
    return np.asarray(keep, dtype=np.int64).reshape(-1)


def _has_batched_nms() -> bool:
    try:
        import cv2
    except ImportError:  # pragma: no cover - opencv is a core dependency
        return False
    return hasattr(cv2, "dnn") and hasattr(cv2.dnn, "NMSBoxesBatched")
