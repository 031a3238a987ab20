"""The :class:`DistanceResult` type: per-box distances as parallel arrays."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np

__all__ = ["ROW_KEYS", "STATUS", "DistanceResult"]

#: Per-box status values (the gravest problem found wins; ``"ok"`` when none).
#: ``"invalid_box"``: NaN/inf coordinate, zero or negative width or height, a box entirely
#: outside the image or with an edge more than ``BOX_REACH_IMAGES`` (10) image widths or
#: heights beyond its border;
#: everything NaN. ``"no_estimate"``: a box below the horizon that the asked method cannot
#: measure (``method="size"``: an unknown class, or top and bottom rows without a positive
#: angular extent, such as a fisheye box reaching outside the image circle; any method: a
#: point of interest the lens has no ray for, outside a fisheye's image circle or past a
#: distorted pinhole's fold); everything NaN
#: (such a box was ``"ok"`` with a NaN distance). ``"beyond_horizon"``:
#: the point of interest is at or above the horizon, so the position model has no ground
#: point. ``"touches_border"``: an edge lies within one pixel of the image border (the object
#: is probably truncated; the affected estimate's sigma is inflated). ``"ok"`` and
#: ``"touches_border"`` always come with a finite positive ``distance_m``.
STATUS: tuple[str, ...] = ("ok", "beyond_horizon", "touches_border", "invalid_box", "no_estimate")

#: The keys of :meth:`DistanceResult.rows` (one name per concept, as in CSV/JSON outputs).
ROW_KEYS: tuple[str, ...] = (
    "distance_m",
    "distance_position_m",
    "distance_size_m",
    "sigma_m",
    "sigma_position_m",
    "sigma_size_m",
    "forward_m",
    "lateral_m",
    "bearing_deg",
    "status",
    "in_range",
)


@dataclass(frozen=True, eq=False)
class DistanceResult:
    """Distances of N boxes, one row per box (parallel arrays of shape (N,)).

    Parameters
    ----------
    distance_m : numpy.ndarray, float64
        Horizontal distance from the camera (the point on the ground below it) to the
        object, by the selected method (m). NaN when that method has no estimate.
    distance_position_m, distance_size_m : numpy.ndarray, float64
        The position-based (ground plane) and size-based estimates (m); NaN where
        undefined (beyond the horizon; unknown class).
    sigma_m, sigma_position_m, sigma_size_m : numpy.ndarray, float64
        One-sigma uncertainties (m) from error propagation; ``inf`` where a one-sigma
        change of an input would push the point past the horizon.
    forward_m, lateral_m : numpy.ndarray, float64
        Ground-frame coordinates of the object at ``distance_m`` (m; y forward, x right).
    bearing_deg : numpy.ndarray, float64
        Direction of the object (deg, + right of straight ahead).
    status : numpy.ndarray of str
        One of :data:`STATUS` per box.
    in_range : numpy.ndarray, bool
        Whether ``distance_m`` lies within the camera's effective range.
    method : str
        The method that produced ``distance_m`` (``"position"``, ``"size"``, ``"fused"``).
    """

    distance_m: np.ndarray
    distance_position_m: np.ndarray
    distance_size_m: np.ndarray
    sigma_m: np.ndarray
    sigma_position_m: np.ndarray
    sigma_size_m: np.ndarray
    forward_m: np.ndarray
    lateral_m: np.ndarray
    bearing_deg: np.ndarray
    status: np.ndarray
    in_range: np.ndarray
    method: str

    def __post_init__(self) -> None:
        n = len(self.distance_m)
        for name in _ARRAY_FIELDS:
            value = getattr(self, name)
            if not isinstance(value, np.ndarray) or value.shape != (n,):
                raise ValueError(f"{name}: expected shape ({n},), got {np.shape(value)}")

    def __len__(self) -> int:
        return len(self.distance_m)

    def __getitem__(self, index: Any) -> DistanceResult:
        """The rows selected by a boolean mask, an index array or a slice."""
        arrays = {k: np.atleast_1d(getattr(self, k)[index]) for k in ROW_KEYS}
        return DistanceResult(**arrays, method=self.method)

    def rows(self) -> list[dict[str, Any]]:
        """One dict per box with the keys :data:`ROW_KEYS` (Python floats, str, bool).

        Non-finite floats are kept as ``nan``/``inf``; the CLI's JSON writer turns
        them into ``null``.
        """
        columns = [getattr(self, k).tolist() for k in ROW_KEYS]
        return [dict(zip(ROW_KEYS, values, strict=True)) for values in zip(*columns, strict=True)]


#: The per-box array fields, checked by ``__post_init__`` (all fields but ``method``).
_ARRAY_FIELDS: tuple[str, ...] = tuple(f.name for f in fields(DistanceResult) if f.name != "method")
