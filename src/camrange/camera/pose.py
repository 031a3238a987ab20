"""Camera pose above a flat ground plane, kept apart from the intrinsics.

Ground frame: x right, y forward, z up, origin on the ground directly below the
camera centre, which sits at ``(0, 0, height_m)``. The camera frame is x right,
y down, z forward. Angles are degrees in the fields (the edge of the API) and
radians in every computation:

* ``pitch_deg`` > 0 tilts the optical axis **down** (the paper's delta, eq. 7-10);
* ``roll_deg`` > 0 turns the camera about its optical axis so its right side goes down;
* ``yaw_deg`` > 0 turns the camera to the right about the vertical.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from camrange.camera._math import check_number

__all__ = ["GROUND_SLOPE_DEG", "MAX_HEIGHT_M", "Pose", "PoseUncertainty"]

#: The highest camera a pose holds (m): a mast, a roof, a drone, an aerial survey. Beyond,
#: ground distances are hundreds of km (10 km at 1 deg below the horizon is 573 km away)
#: and a value such as 1e300 is a typo: ``camrange range`` printed limits of 300 digits.
MAX_HEIGHT_M = 10_000.0

# camera axes expressed in the ground frame for a level camera
_LEVEL = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


@dataclass(frozen=True)
class Pose:
    """Height and orientation of a camera above the ground.

    Parameters
    ----------
    height_m : float
        Camera centre above the ground (m), > 0 and at most :data:`MAX_HEIGHT_M`.
    pitch_deg : float
        Downward tilt of the optical axis (deg), in [-90, 90].
    roll_deg : float
        Roll about the optical axis (deg), in [-90, 90]; + right side down.
    yaw_deg : float
        Heading (deg), + to the right.

    Raises
    ------
    TypeError
        A field that is no real number (a string, a bool, an array), naming it.
    ValueError
        A value out of its range, naming it.

    Examples
    --------
    >>> (Pose(1.2, pitch_deg=90).rotation @ np.array([0.0, 0.0, 1.0])).round(12).tolist()  # axis down
    [0.0, 0.0, -1.0]
    """

    height_m: float
    pitch_deg: float = 0.0
    roll_deg: float = 0.0
    yaw_deg: float = 0.0

    def __post_init__(self) -> None:
        for name, unit in (("height_m", "m"), ("pitch_deg", "deg"), ("roll_deg", "deg"), ("yaw_deg", "deg")):
            check_number(name, getattr(self, name), unit)  # "1.5", True, np.array([1.5]): TypeError
        if not np.isfinite(self.height_m) or self.height_m <= 0:
            raise ValueError(f"height_m must be a positive height in metres, got {self.height_m}")
        if self.height_m > MAX_HEIGHT_M:
            raise ValueError(f"height_m must be at most {MAX_HEIGHT_M:g} m, got {self.height_m:g}")
        for name in ("pitch_deg", "roll_deg"):
            value = getattr(self, name)
            if not np.isfinite(value) or abs(value) > 90.0:
                raise ValueError(f"{name} must be within +-90 degrees, got {value}")
        if not np.isfinite(self.yaw_deg):
            raise ValueError(f"yaw_deg must be finite, got {self.yaw_deg}")

    @property
    def pitch(self) -> float:
        """Pitch (rad), + down."""
        return math.radians(self.pitch_deg)

    @property
    def roll(self) -> float:
        """Roll (rad), + right side down."""
        return math.radians(self.roll_deg)

    @property
    def yaw(self) -> float:
        """Yaw (rad), + right."""
        return math.radians(self.yaw_deg)

    @property
    def rotation(self) -> np.ndarray:
        """3x3 rotation taking camera-frame vectors to the ground frame."""
        return rotation_ground_from_camera(self.pitch, self.roll, self.yaw)

    @property
    def center_m(self) -> np.ndarray:
        """Camera centre in the ground frame (m)."""
        return np.array([0.0, 0.0, self.height_m])

    def replace(self, **changes: float) -> Pose:
        """A copy with some fields changed."""
        from dataclasses import replace

        return replace(self, **changes)


def rotation_ground_from_camera(pitch: float, roll: float, yaw: float = 0.0) -> np.ndarray:
    """Rotation matrix camera -> ground frame from pitch, roll, yaw (rad); see module docs.

    The result is cached per angle triple and read-only (the distance engine asks
    for the same few poses for every frame); copy it to modify it.
    """
    return _rotation(float(pitch), float(roll), float(yaw))


@functools.lru_cache(maxsize=256)
def _rotation(pitch: float, roll: float, yaw: float) -> np.ndarray:
    cp, sp = math.cos(pitch), math.sin(pitch)
    cr, sr = math.cos(roll), math.sin(roll)
    cy, sy = math.cos(yaw), math.sin(yaw)
    r_pitch = np.array([[1.0, 0.0, 0.0], [0.0, cp, sp], [0.0, -sp, cp]])
    r_roll = np.array([[cr, -sr, 0.0], [sr, cr, 0.0], [0.0, 0.0, 1.0]])
    r_yaw = np.array([[cy, sy, 0.0], [-sy, cy, 0.0], [0.0, 0.0, 1.0]])
    out = r_yaw @ _LEVEL @ r_pitch @ r_roll
    out.flags.writeable = False
    return out


#: Default one-sigma angle (deg) between the ground under an object and the plane of
#: the camera's pose (road grade and its changes, cross-fall, kerbs, the carrier's own
#: pitching); see :mod:`camrange.distance.estimate`.
GROUND_SLOPE_DEG = 1.5


@dataclass(frozen=True)
class PoseUncertainty:
    """One-sigma uncertainties used by the distance engine's error propagation.

    Parameters
    ----------
    height_m : float
        Camera height uncertainty (m).
    pitch_deg : float
        Pitch uncertainty (deg).
    box_px : float
        Box-edge localisation error of the detector (px).
    ground_slope_deg : float
        Angle between the ground under an object and the camera's ground plane (deg);
        0 for known-flat ground.
    """

    height_m: float = 0.02
    pitch_deg: float = 0.5
    box_px: float = 1.0
    ground_slope_deg: float = GROUND_SLOPE_DEG

    def __post_init__(self) -> None:
        for name in ("height_m", "pitch_deg", "box_px", "ground_slope_deg"):
            value = getattr(self, name)
            check_number(f"uncertainty {name}", value)
            if not np.isfinite(value) or value < 0:
                raise ValueError(f"uncertainty {name} must be a non-negative number, got {value}")
