"""Distance to detected objects: position (ground plane), size (known height) and fused.

Implements part A of shared/docs/method.md (the navigation-aid paper,
shared/papers/nfd-monocular-distance.txt): the FOV-linear ground-plane model
(eq. 4-10), the size model (eq. 11), the POI error (eq. 12) and the pixel-error
analysis behind the effective range (eq. 14-15); and camrange's extensions: the
exact ground intersection for any camera model and pose, the angular-extent
size model, error propagation and inverse-variance fusion, the effective range
for any camera and tolerance, and pitch/height self-calibration.

Modules: :mod:`~camrange.distance.position`, :mod:`~camrange.distance.size`,
:mod:`~camrange.distance.priors`, :mod:`~camrange.distance.estimate` (the
engine, error model and fusion), :mod:`~camrange.distance.effective_range`,
:mod:`~camrange.distance.selfcal`.
"""

from camrange.distance.effective_range import (
    camera_effective_range_m,
    effective_range_m,
    paper_pixel_error_m,
    pixel_shift_error_m,
    poi_error_fraction,
)
from camrange.distance.estimate import (
    DISTANCE_METHODS,
    DistanceMethod,
    Poi,
    estimate_distances,
    fuse,
    fuse_at_estimate,
)
from camrange.distance.position import POSITION_MODELS, PositionModel, ground_points
from camrange.distance.priors import CLASS_HEIGHTS_M, ClassPrior, class_priors
from camrange.distance.result import ROW_KEYS, STATUS, DistanceResult
from camrange.distance.selfcal import (
    SELFCAL_CHOICES,
    SELFCAL_ROLLS,
    SelfCal,
    SelfCalResult,
    SelfCalRoll,
    estimate_pitch,
    estimate_pose,
    selfcal_fits,
)
from camrange.distance.size import size_distances

__all__ = [
    "CLASS_HEIGHTS_M",
    "DISTANCE_METHODS",
    "POSITION_MODELS",
    "ROW_KEYS",
    "SELFCAL_CHOICES",
    "SELFCAL_ROLLS",
    "STATUS",
    "ClassPrior",
    "DistanceMethod",
    "DistanceResult",
    "Poi",
    "PositionModel",
    "SelfCal",
    "SelfCalResult",
    "SelfCalRoll",
    "camera_effective_range_m",
    "class_priors",
    "effective_range_m",
    "estimate_distances",
    "estimate_pitch",
    "estimate_pose",
    "fuse",
    "fuse_at_estimate",
    "ground_points",
    "paper_pixel_error_m",
    "pixel_shift_error_m",
    "poi_error_fraction",
    "selfcal_fits",
    "size_distances",
]
