"""Multi-object tracking of boxes across video frames: Kalman filter + Hungarian matching.

A small SORT-style tracker (Bewley et al. 2016, "Simple Online and Realtime
Tracking"): each track is a constant-velocity Kalman filter on the box state
``(cx, cy, s, r)`` — centre (px), area (px^2) and aspect ratio — and detections
are matched to predicted tracks by maximising IoU with the Hungarian algorithm
(:func:`scipy.optimize.linear_sum_assignment`), per class. camrange ships its
own rather than a tracker library because the maintained ones pull in a
second OpenCV build (``opencv-python`` next to the headless one) or torch.

Tracks live ``max_age`` frames without a match (coasting on their prediction)
and are reported only after ``min_hits`` matches.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from camrange.errors import check_shape, is_real_number, plain_number, whole_number

__all__ = ["BoxTracker", "TrackState", "iou_matrix"]


def iou_matrix(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Pairwise intersection over union of boxes.

    Parameters
    ----------
    a : numpy.ndarray, shape (N, 4)
        Boxes ``xyxy`` (px).
    b : numpy.ndarray, shape (M, 4)

    Returns
    -------
    numpy.ndarray, shape (N, M)
        IoU in [0, 1]; 0 for degenerate or NaN boxes.

    Raises
    ------
    ValueError
        If *a* or *b* is not ``(N, 4)`` (a row of 8 values is not two boxes).

    Examples
    --------
    >>> iou_matrix(np.array([[0, 0, 2, 2.0]]), np.array([[1, 0, 3, 2.0]])).round(4).tolist()
    [[0.3333]]
    """
    a = _boxes("a", a)
    b = _boxes("b", b)
    if len(a) * len(b) <= _SMALL_PAIRS:
        small = _iou_small(a.tolist(), b.tolist())
        if small is not None:
            return np.array(small, dtype=np.float64).reshape(len(a), len(b))
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # non-finite boxes: IoU 0
        wh = np.minimum(a[:, None, 2:], b[None, :, 2:]) - np.maximum(a[:, None, :2], b[None, :, :2])
        np.clip(wh, 0, None, out=wh)
        inter = wh[..., 0] * wh[..., 1]
        size_a = np.clip(a[:, 2:] - a[:, :2], 0, None)
        size_b = np.clip(b[:, 2:] - b[:, :2], 0, None)
        union = (size_a[:, 0] * size_a[:, 1])[:, None] + (size_b[:, 0] * size_b[:, 1])[None, :] - inter
        iou = np.where(union > 0, inter / union, 0.0)
    iou[np.isnan(iou)] = 0.0
    return iou


def _boxes(name: str, xyxy: object) -> np.ndarray:
    """*xyxy* as float64 ``(N, 4)``, refused as the distance engine does (empty: ``(0, 4)``).

    A flat ``(4,)`` box is refused, as :func:`~camrange.distance.estimate_distances` and
    :class:`~camrange.detect.Detections` refuse it; the message says how to write one box.
    """
    boxes = np.asarray(xyxy, dtype=np.float64)
    if boxes.size == 0 and boxes.ndim <= 2:
        return boxes.reshape(0, 4)
    if boxes.shape == (4,):
        raise ValueError(f"{name}: expected shape (N, 4), got one flat box (4,): write [[x1, y1, x2, y2]]")
    if boxes.ndim != 2:
        raise ValueError(f"{name}: expected shape (N, 4), got {boxes.shape}")
    check_shape(name, boxes, (4,))
    return boxes


def _class_ids(class_id: object, n: int) -> np.ndarray:
    """*class_id* as int64 ``(n,)``: one integer per box, refusing NaN and fractions."""
    raw = np.asarray(class_id)
    if raw.dtype.kind not in "biuf":
        raise TypeError(f"class_id: expected integers, got an array of {raw.dtype}")
    flat = raw.reshape(-1)
    if flat.shape != (n,):
        raise ValueError(f"class_id: expected one per box, got {n} boxes and {flat.size} class ids")
    if raw.dtype.kind == "f":
        bad = ~np.isfinite(flat) | (flat % 1 != 0) | (np.abs(flat) > 2.0**62)
        if bad.any():
            raise ValueError(f"class_id: expected integers, got {flat[np.argmax(bad)]}")
    elif raw.dtype.kind == "u" and flat.size and flat.max() > 2**62:
        raise ValueError(f"class_id: expected integers of int64, got {flat.max()}")
    return flat.astype(np.int64)


#: Boxes with a coordinate beyond this many pixels from the origin are never tracked
#: (id 0, as a NaN box): no camera is that large (camrange's are at most 65536 px a side,
#: and the distance engine calls a box reaching 10 images past the border ``invalid_box``),
#: and the filter's area ``w * h`` and aspect ratio of a box near 1e300 px overflowed.
MAX_BOX_COORD_PX = 1e12

#: Up to this many pairs, :func:`iou_matrix` loops over Python floats (a video frame's few
#: boxes and tracks): ten numpy calls cost more than the arithmetic.
_SMALL_PAIRS = 16


def _iou_small(a: list[list[float]], b: list[list[float]]) -> list[list[float]] | None:
    """:func:`iou_matrix` of finite boxes on floats, same operations; None if a box is not finite."""
    if not all(math.isfinite(v) for box in (*a, *b) for v in box):
        return None
    areas_b = [max(x2 - x1, 0.0) * max(y2 - y1, 0.0) for x1, y1, x2, y2 in b]
    out = []
    for ax1, ay1, ax2, ay2 in a:
        area_a = max(ax2 - ax1, 0.0) * max(ay2 - ay1, 0.0)
        row = []
        for (bx1, by1, bx2, by2), area_b in zip(b, areas_b, strict=True):
            inter = max(min(ax2, bx2) - max(ax1, bx1), 0.0) * max(min(ay2, by2) - max(ay1, by1), 0.0)
            union = area_a + area_b - inter
            row.append(inter / union if union > 0 else 0.0)
        out.append(row)
    return out


def _to_z(box: np.ndarray) -> np.ndarray:
    w, h = box[2] - box[0], box[3] - box[1]
    return np.array([box[0] + w / 2, box[1] + h / 2, w * h, w / max(h, 1e-9)])


def _to_box(x: np.ndarray) -> np.ndarray:
    s, r = max(x[2], 1e-9), max(x[3], 1e-9)
    w = np.sqrt(s * r)
    h = s / w
    return np.array([x[0] - w / 2, x[1] - h / 2, x[0] + w / 2, x[1] + h / 2])


def _assign(iou: np.ndarray, threshold: float) -> tuple[np.ndarray, np.ndarray]:
    """The maximum-IoU assignment (rows, columns) of detections to tracks.

    When every detection overlaps at most one track and every track at most one
    detection (separate objects: most frames), those pairs are the optimal
    assignment and the Hungarian algorithm is not needed; the pairs it would add
    have IoU 0 and fall under any positive *threshold*.
    """
    overlap = iou > 0
    if threshold > 0 and overlap.sum(axis=0).max() <= 1 and overlap.sum(axis=1).max() <= 1:
        rows, cols = np.nonzero(overlap)
        return rows, cols
    from scipy.optimize import linear_sum_assignment  # lazy: keeps CLI start-up fast

    return linear_sum_assignment(-iou)


# constant-velocity model on (cx, cy, s) with r constant (SORT's choice)
_F = np.eye(7)
_F[0, 4] = _F[1, 5] = _F[2, 6] = 1.0
_R = np.diag([1.0, 1.0, 10.0, 0.01])
_Q = np.diag([1.0, 1.0, 1.0, 1e-4, 0.01, 0.01, 1e-4])
_P0 = np.diag([10.0, 10.0, 10.0, 10.0, 1e4, 1e4, 1e4])


@dataclass
class TrackState:
    """One track's filter and bookkeeping (mutable: it is the tracker's working state)."""

    track_id: int
    class_id: int
    x: np.ndarray
    p: np.ndarray
    hits: int = 1
    age: int = 0
    misses: int = 0

    @property
    def box(self) -> np.ndarray:
        """Current box estimate ``xyxy`` (px)."""
        return _to_box(self.x)

    def predict(self) -> None:
        """Advance one frame."""
        if self.x[2] + self.x[6] <= 0:
            self.x[6] = 0.0
        self.x = _F @ self.x
        self.p = _F @ self.p @ _F.T + _Q
        self.age += 1
        self.misses += 1

    def update(self, box: np.ndarray) -> None:
        """Correct with a matched detection box ``xyxy``."""
        # H = [I 0] picks the first four state components: H x = x[:4], H P = P[:4]
        y = _to_z(box) - self.x[:4]
        s = self.p[:4, :4] + _R
        d = np.diagonal(s)
        if np.count_nonzero(s) == np.count_nonzero(d) == 4:
            # S is diagonal: F, Q, R and P0 never couple (cx, vx), (cy, vy), (s, vs) and r,
            # so P keeps that block structure; dividing skips np.linalg.solve's wrapper
            # (about 50 us right after an inference, for the same K to an ulp)
            k = (self.p[:4] / d[:, None]).T
        else:  # a state given from outside, with its own covariance
            k = np.linalg.solve(s, self.p[:4]).T  # P H^T S^-1, with S and P symmetric
        self.x = self.x + k @ y
        self.p = self.p - k @ self.p[:4]  # (I - K H) P
        self.hits += 1
        self.misses = 0


class BoxTracker:
    """SORT-style tracker; call :meth:`update` once per frame.

    Parameters
    ----------
    iou_threshold : float
        Minimum IoU between a detection and a predicted track to match them.
    max_age : int
        Frames a track survives without a match, >= 0 (``3.0`` is 3, as class ids take ``2.0``).
    min_hits : int
        Matches before a track is confirmed (reported with an id), >= 0.

    Raises
    ------
    ValueError
        If *iou_threshold* is outside ``[0, 1]`` (or NaN), or *max_age* or *min_hits*
        is not a whole number >= 0 (an int, or a float holding one: ``3.0``).
    TypeError
        If *iou_threshold*, *max_age* or *min_hits* is not a number (a str, a bool).

    Examples
    --------
    >>> tracker = BoxTracker()
    >>> tracker.update(np.array([[10, 10, 20, 30.0]]), np.array([0])).tolist()
    [1]
    >>> tracker.update(np.array([[11, 10, 21, 30.0]]), np.array([0])).tolist()
    [1]
    """

    def __init__(self, iou_threshold: float = 0.3, max_age: int = 5, min_hits: int = 1) -> None:
        iou_threshold = plain_number(iou_threshold)  # type: ignore[assignment]  # np.array(0.3) too
        if not is_real_number(iou_threshold):
            raise TypeError(
                "iou_threshold must be a number in [0, 1], "
                f"got {type(iou_threshold).__name__} {iou_threshold!r}"
            )
        if not 0.0 <= iou_threshold <= 1.0:
            raise ValueError(f"iou_threshold must be in [0, 1], got {iou_threshold}")
        self.iou_threshold = float(iou_threshold)
        self.max_age = whole_number("max_age", max_age, 0)
        self.min_hits = whole_number("min_hits", min_hits, 0)
        self.tracks: list[TrackState] = []
        self._next_id = 1

    def update(self, xyxy: np.ndarray, class_id: np.ndarray) -> np.ndarray:
        """Match this frame's detections to tracks.

        Parameters
        ----------
        xyxy : numpy.ndarray, shape (N, 4)
            Detection boxes (px); rows with NaN or inf, without a positive width and height,
            or with a coordinate beyond :data:`MAX_BOX_COORD_PX` are never tracked (id 0).
        class_id : numpy.ndarray, shape (N,)
            Integer class of each box (floats only with integer values); detections
            only match tracks of the same class.

        Returns
        -------
        numpy.ndarray, shape (N,), int64
            Track id per detection (0 while a track is unconfirmed or for an invalid box).

        Raises
        ------
        ValueError
            If *xyxy* is not ``(N, 4)``, or *class_id* is not N integers.
        TypeError
            If *class_id* is not numeric.
        """
        xyxy = _boxes("xyxy", xyxy)
        class_id = _class_ids(class_id, len(xyxy))
        for track in self.tracks:
            track.predict()
        ids = np.zeros(len(xyxy), dtype=np.int64)
        # NaN fails the comparison too
        valid = (
            (np.abs(xyxy) <= MAX_BOX_COORD_PX).all(axis=1)
            & (xyxy[:, 2] > xyxy[:, 0])
            & (xyxy[:, 3] > xyxy[:, 1])
        )
        matched_det = np.zeros(len(xyxy), dtype=bool)
        if self.tracks and valid.any():
            predicted = np.array([t.box for t in self.tracks])
            iou = iou_matrix(xyxy, predicted)
            same_class = class_id[:, None] == np.array([t.class_id for t in self.tracks])[None, :]
            iou = np.where(same_class & valid[:, None], iou, 0.0)
            rows, cols = _assign(iou, self.iou_threshold)
            for r, c in zip(rows, cols, strict=True):
                if iou[r, c] >= self.iou_threshold:
                    track = self.tracks[c]
                    track.update(xyxy[r])
                    matched_det[r] = True
                    ids[r] = track.track_id if track.hits >= self.min_hits else 0
        for i in np.flatnonzero(valid & ~matched_det):
            z = _to_z(xyxy[i])
            track = TrackState(self._next_id, int(class_id[i]), np.r_[z, 0.0, 0.0, 0.0], _P0.copy(), misses=0)
            self._next_id += 1
            self.tracks.append(track)
            if track.hits >= self.min_hits:
                ids[i] = track.track_id
        self.tracks = [t for t in self.tracks if t.misses <= self.max_age]
        return ids

    def lost_tracks(self) -> list[TrackState]:
        """Tracks not matched in the latest frame but still alive (coasting)."""
        return [t for t in self.tracks if t.misses > 0]
