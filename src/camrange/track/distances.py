"""Tracked distances for video: tracker + per-track distance filters + blind-area memory.

:class:`TrackedDistances` joins :class:`~camrange.track.tracker.BoxTracker`
and one :class:`~camrange.track.smoothing.DistanceFilter` per track. Objects
that disappear while nearer than ``keep_within_m`` (by default 1.5 x the
camera's blind area: they walked or drove into the part of the ground the
camera cannot see, the navigation-aid paper's section 5 suggestion) are kept
for ``keep_frames`` frames on their filter's prediction and reported with
status ``"kept"``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from camrange.track.smoothing import DistanceFilter, SmoothedDistance
from camrange.track.tracker import BoxTracker

__all__ = ["KeptObject", "TrackedDistances"]


@dataclass(frozen=True)
class KeptObject:
    """An object no longer visible, remembered from earlier frames."""

    track_id: int
    class_id: int
    frames_missing: int
    state: SmoothedDistance


class TrackedDistances:
    """Per-frame update of tracks and their smoothed distances.

    Parameters
    ----------
    blind_area_m : float
        The camera's blind area (m), ``Camera.blind_area_m()``; NaN disables keeping.
    keep_frames : int
        How long a vanished near object is remembered.
    keep_within_m : float, optional
        Distance under which a vanished object is kept (default 1.5 x blind area).
    tracker : BoxTracker, optional
        A configured tracker (default :class:`BoxTracker()`).
    """

    def __init__(
        self,
        blind_area_m: float,
        keep_frames: int = 30,
        keep_within_m: float | None = None,
        tracker: BoxTracker | None = None,
        accel_sigma_m_s2: float = 1.0,
    ) -> None:
        self.tracker = tracker or BoxTracker()
        self.keep_frames = keep_frames
        self.keep_within_m = 1.5 * blind_area_m if keep_within_m is None else keep_within_m
        self.accel_sigma_m_s2 = accel_sigma_m_s2
        self.filters: dict[int, DistanceFilter] = {}
        self.classes: dict[int, int] = {}
        self.kept: dict[int, int] = {}  # track id -> frames missing
        self._last_time: float | None = None

    def update(
        self,
        time_s: float,
        xyxy: np.ndarray,
        class_id: np.ndarray,
        distance_m: np.ndarray,
        sigma_m: np.ndarray,
    ) -> tuple[np.ndarray, list[SmoothedDistance], list[KeptObject]]:
        """Advance to the frame at *time_s* with its detections and per-box distances.

        Parameters
        ----------
        time_s : float
            Frame time (s); frames must come in order.
        xyxy : numpy.ndarray, shape (N, 4)
        class_id : numpy.ndarray, shape (N,)
        distance_m, sigma_m : numpy.ndarray, shape (N,)
            The distance engine's per-box estimate and sigma (NaN allowed).

        Returns
        -------
        track_id : numpy.ndarray, shape (N,)
            0 for boxes without a confirmed track.
        smoothed : list of SmoothedDistance, length N
        kept : list of KeptObject
            Objects remembered although not detected in this frame.
        """
        dt = 0.0 if self._last_time is None else max(time_s - self._last_time, 1e-6)
        self._last_time = time_s
        ids = self.tracker.update(xyxy, class_id)
        smoothed: list[SmoothedDistance] = []
        seen = set()
        for i, tid in enumerate(ids.tolist()):
            if tid == 0:
                smoothed.append(SmoothedDistance(math.nan, math.nan, math.nan, math.nan))
                continue
            seen.add(tid)
            f = self.filters.get(tid)
            if f is None:  # not setdefault: that would build a filter for every box of every frame
                f = self.filters[tid] = DistanceFilter(self.accel_sigma_m_s2)
            self.classes[tid] = int(class_id[i])
            smoothed.append(f.update(float(distance_m[i]), float(sigma_m[i]), dt))
            self.kept.pop(tid, None)
        kept: list[KeptObject] = []
        for tid in list(self.filters):
            if tid in seen:
                continue
            f = self.filters[tid]
            f.predict(dt)
            last = f.state()
            missing = self.kept.get(tid, 0) + 1
            near = math.isfinite(last.distance_m) and last.distance_m < self.keep_within_m
            if near and missing <= self.keep_frames and last.distance_m > 0:
                self.kept[tid] = missing
                kept.append(KeptObject(tid, self.classes.get(tid, -1), missing, last))
            elif tid not in {t.track_id for t in self.tracker.tracks}:
                del self.filters[tid]
                self.kept.pop(tid, None)
        return ids, smoothed, kept
