"""Self-calibration of the pitch (and roll, height) while measuring: ``camrange measure --selfcal``.

A phone on a chest strap or a camera on a robot is rarely at the pitch its
camera file says, and a walker's camera nods with every step. The ground-plane
model is the sensitive one: at 1.2 m, a pitch 1 degree off moves a person at
10 m by about 1.3 m. :class:`RunningSelfCal` fits the pitch (and optionally
the roll and height) of each frame to its boxes of classes with a height prior
(:func:`camrange.distance.estimate_pitch`: the pitch that makes the
ground-plane and size estimates agree; fewer parameters where the boxes are
too few, :func:`camrange.distance.estimate_pose`), pooling the boxes of the last
``n_frames`` frames: 1 follows a nodding camera frame by frame, more steadies
the fit of a fixed but unknown mount. Each fit starts from the camera file's
pose. A frame whose boxes cannot be fitted (none whole of a known class) keeps
the last fitted pose, or the file's before any fit.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from camrange.camera import Camera
from camrange.detect import Detections
from camrange.distance import SELFCAL_ROLLS, SelfCal, SelfCalRoll, estimate_pose, selfcal_fits
from camrange.distance.tilt import MAX_TILT_DEG

__all__ = ["RunningSelfCal", "selfcal_warnings"]


class RunningSelfCal:
    """The camera of each frame, its pose fitted to the boxes of the last frames.

    Parameters
    ----------
    selfcal : {"pitch", "pitch_height", "pitch_roll", "pitch_roll_height"}
        What to fit (the height needs boxes at several distances, the roll
        boxes left and right of the image centre).
    n_frames : int
        Frames whose boxes are pooled (this one included), >= 1.
    selfcal_roll : {"ground", "camera"}
        What a fitted roll is (:data:`~camrange.distance.SELFCAL_ROLLS`): a tilt of the
        ground (the objects keep the file's roll) or the camera's own (it turns them).

    Attributes
    ----------
    camera : Camera or None
        The camera the last frame got (None before the first frame).
    upright_roll_deg : float or None
        The roll that turns upright objects in the last frame (the engine's
        ``upright_roll_deg``): the file's, or the fitted one with
        ``selfcal_roll="camera"``; None before the first frame.
    n_fitted : int
        Frames whose pose was fitted (the others kept the last fit).
    n_reduced : int
        Of those, the frames whose boxes allowed fewer parameters than asked
        (:func:`~camrange.distance.estimate_pose`: roll dropped, then height).
    n_at_bound : int
        Of those, the frames whose fit ended on a bound of the search
        (:attr:`~camrange.distance.SelfCalResult.at_bound`).
    n_beyond_tilt : int
        With ``selfcal_roll="camera"``, the frames whose fitted roll is at or beyond
        :data:`~camrange.distance.tilt.MAX_TILT_DEG`, where the boxes are no longer
        read as turned objects.
    stats : dict of str to [float, float, float]
        Sum, min and max of each fitted pose value (``pitch_deg``, ``roll_deg``,
        ``camera_height_m``, the rows' names) over the fitted frames, for the run's
        summary.
    """

    def __init__(self, selfcal: SelfCal, n_frames: int = 1, selfcal_roll: SelfCalRoll = "ground") -> None:
        selfcal_fits(selfcal)  # ValueError for "none" or an unknown choice
        if selfcal_roll not in SELFCAL_ROLLS:
            raise ValueError(f"selfcal_roll must be one of {', '.join(SELFCAL_ROLLS)}, got {selfcal_roll!r}")
        self.selfcal = selfcal
        self.selfcal_roll: SelfCalRoll = selfcal_roll
        self._last_upright: float | None = None
        self.upright_roll_deg: float | None = None
        if n_frames < 1:
            raise ValueError(f"n_frames must be >= 1, got {n_frames}")
        self._window: deque[tuple[np.ndarray, list[str]]] = deque(maxlen=int(n_frames))
        self._last: Camera | None = None
        self.camera: Camera | None = None
        self.n_fitted = 0
        self.n_reduced = 0
        self.n_at_bound = 0
        self.n_beyond_tilt = 0
        self.stats = {key: [0.0, math.inf, -math.inf] for key in _POSE_KEYS}

    def __call__(self, camera: Camera, detections: Detections) -> Camera:
        """The camera to measure this frame with: *camera* (the file's) with the fitted pose.

        Parameters
        ----------
        camera : Camera
            The camera file's, for this frame size; the fit starts from its pose.
        detections : Detections
            This frame's boxes (after any class filter).
        """
        self._window.append((detections.xyxy, list(detections.class_name)))
        xyxy = np.concatenate([w[0] for w in self._window]).reshape(-1, 4)
        names = [n for w in self._window for n in w[1]]
        fit = estimate_pose(camera, xyxy, names, self.selfcal, self.selfcal_roll)
        if fit is None:  # no whole box of a known class in the window
            self.camera = self._last if self._last is not None else camera
            self.upright_roll_deg = self._last_upright if self._last is not None else camera.pose.roll_deg
            return self.camera
        fitted = fit[0].camera
        self.n_reduced += fit[1]
        self._last = self.camera = fitted
        self._last_upright = self.upright_roll_deg = fit[0].upright_roll_deg
        self.n_fitted += 1
        self.n_at_bound += bool(fit[0].at_bound)
        # at the reading limit too: beyond it the boxes stop changing with the roll, and fits stop there
        self.n_beyond_tilt += self.selfcal_roll == "camera" and abs(fit[0].roll_deg) >= MAX_TILT_DEG - 1e-3
        pose = fitted.pose
        for key, value in zip(_POSE_KEYS, (pose.pitch_deg, pose.roll_deg, pose.height_m), strict=True):
            stat = self.stats[key]
            stat[0] += value
            stat[1] = min(stat[1], value)
            stat[2] = max(stat[2], value)
        return fitted

    def summary(self) -> dict[str, float | int]:
        """``n_frames_fitted``, ``n_frames_reduced``, and the mean, min and max of the fitted pose.

        ``pitch_deg_mean``, ``pitch_deg_min``, ``pitch_deg_max``, the same for ``roll_deg``
        and ``camera_height_m`` (the file's value where it was not fitted); NaN if no
        frame was fitted.
        """
        return self.summary_of([self])

    @staticmethod
    def summary_of(fits: list[RunningSelfCal]) -> dict[str, float | int]:
        """:meth:`summary` over several (a folder's frame sizes, one each)."""
        n = sum(f.n_fitted for f in fits)
        doc: dict[str, float | int] = {
            "n_frames_fitted": n,
            "n_frames_reduced": sum(f.n_reduced for f in fits),
            "n_frames_at_bound": sum(f.n_at_bound for f in fits),
            "n_frames_beyond_tilt": sum(f.n_beyond_tilt for f in fits),
        }
        for key in _POSE_KEYS:
            doc[f"{key}_mean"] = sum(f.stats[key][0] for f in fits) / n if n else math.nan
            doc[f"{key}_min"] = min(f.stats[key][1] for f in fits) if n else math.nan
            doc[f"{key}_max"] = max(f.stats[key][2] for f in fits) if n else math.nan
        return doc


def selfcal_warnings(summary: dict[str, float | int]) -> list[str]:
    """Lines to show at the end of a run whose fits ended on a bound or beyond the turned-box reading.

    Parameters
    ----------
    summary : dict
        :meth:`RunningSelfCal.summary_of`'s.

    Examples
    --------
    >>> selfcal_warnings({"n_frames_fitted": 4, "n_frames_at_bound": 1, "n_frames_beyond_tilt": 0})[0][:60]
    'self-calibration: the fit ended on a bound of its search in '
    """
    n, lines = summary["n_frames_fitted"], []
    if summary.get("n_frames_at_bound"):
        lines.append(
            f"self-calibration: the fit ended on a bound of its search in {summary['n_frames_at_bound']} of "
            f"{n} frame(s) (pitch +-89 deg, roll +-45 deg, height 0.05-100 m): the boxes pull the pose "
            "further than a camera goes; check the camera file and the classes"
        )
    if summary.get("n_frames_beyond_tilt"):
        lines.append(
            f"self-calibration: the fitted roll is at or beyond {MAX_TILT_DEG:g} deg in "
            f"{summary['n_frames_beyond_tilt']} of {n} frame(s), where a box no longer tells an upright "
            "object's top and bottom: their distances are unreliable"
        )
    return lines


#: The fitted pose's values summarised, named as the rows name them.
_POSE_KEYS = ("pitch_deg", "roll_deg", "camera_height_m")
