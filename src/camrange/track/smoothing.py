"""Per-track distance smoothing, closing speed and time to contact.

Each track's distance is filtered by a constant-velocity Kalman filter on
``(distance_m, rate_m_s)``. The measurement noise of a frame is the distance
engine's own ``sigma_m`` for that object, so a good measurement counts more
than a poor one; the process noise is a random acceleration of
``accel_sigma_m_s2``. Closing speed is ``-rate`` (m/s, + approaching) and the
time to contact ``distance / closing speed`` when approaching (inf otherwise).

Objects that leave the view by coming nearer than the blind area (the
navigation-aid paper's suggestion, section 5): their track is kept for a few
frames on its prediction, reported with status ``"kept"``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["DistanceFilter", "SmoothedDistance"]


@dataclass(frozen=True)
class SmoothedDistance:
    """Filtered state of one track at one frame."""

    distance_m: float
    sigma_m: float
    closing_speed_m_s: float
    time_to_contact_s: float


class DistanceFilter:
    """Constant-velocity Kalman filter of one object's distance.

    Parameters
    ----------
    accel_sigma_m_s2 : float
        Standard deviation of the relative acceleration (m/s^2).

    Examples
    --------
    >>> f = DistanceFilter()
    >>> for k in range(20):
    ...     s = f.update(20.0 - 1.0 * k * 0.1, 0.5, 0.1)  # closing at 1 m/s, 10 fps
    >>> round(s.closing_speed_m_s, 1)
    1.0
    """

    def __init__(self, accel_sigma_m_s2: float = 1.0) -> None:
        self.accel_sigma_m_s2 = accel_sigma_m_s2
        # the state and its covariance as floats: a 2x2 filter in numpy is a dozen
        # array calls per track and frame for a handful of multiplications
        self._x: tuple[float, float] | None = None
        self._p = (1.0, 0.0, 0.0, 1.0)  # p00, p01, p10, p11

    @property
    def x(self) -> np.ndarray | None:
        """State ``(distance_m, rate_m_s)``; None before the first measurement."""
        return None if self._x is None else np.array(self._x)

    @property
    def p(self) -> np.ndarray:
        """State covariance, 2x2."""
        return np.array(self._p).reshape(2, 2)

    def predict(self, dt_s: float) -> None:
        """Advance the state by ``dt_s`` seconds: ``x = F x``, ``P = F P F^T + Q``."""
        if self._x is None:
            return
        d, rate = self._x
        p00, p01, p10, p11 = self._p
        a2 = self.accel_sigma_m_s2**2
        q00, q01, q11 = a2 * (dt_s**4 / 4), a2 * (dt_s**3 / 2), a2 * dt_s**2
        self._x = (d + dt_s * rate, rate)
        f00, f01 = p00 + dt_s * p10, p01 + dt_s * p11  # first row of F P
        self._p = (f00 + dt_s * f01 + q00, f01 + q01, p10 + dt_s * p11 + q01, p11 + q11)

    def update(self, distance_m: float, sigma_m: float, dt_s: float) -> SmoothedDistance:
        """Predict ``dt_s`` ahead, then correct with a measurement (NaN skips the correction).

        Parameters
        ----------
        distance_m : float
            This frame's distance estimate (m), NaN if none.
        sigma_m : float
            Its standard deviation (m); NaN or <= 0 -> 10 % of the distance. An
            infinite sigma (the engine's for a point one sigma from the horizon)
            carries no weight: the correction is skipped and the state is the
            prediction, as for a NaN distance (before the first measurement: no state).
        dt_s : float
            Time since the previous frame (s).

        Examples
        --------
        >>> f = DistanceFilter()
        >>> _ = f.update(10.0, 0.1, 0.1)
        >>> f.update(20.0, float("inf"), 0.1).distance_m  # no weight: the prediction
        10.0
        """
        if sigma_m == math.inf:
            distance_m = math.nan
        if not math.isfinite(sigma_m) or sigma_m <= 0:
            sigma_m = 0.1 * distance_m if math.isfinite(distance_m) else 1.0
        if self._x is None:
            if math.isfinite(distance_m):
                self._x = (float(distance_m), 0.0)
                self._p = (sigma_m**2, 0.0, 0.0, 25.0)
            return self.state()
        self.predict(dt_s)
        if math.isfinite(distance_m):  # H = (1, 0): S = p00 + R, K = P H^T / S, P -= K H P
            d, rate = self._x
            p00, p01, p10, p11 = self._p
            s = p00 + sigma_m**2
            k0, k1 = p00 / s, p10 / s
            innovation = distance_m - d
            self._x = (d + k0 * innovation, rate + k1 * innovation)
            self._p = (p00 - k0 * p00, p01 - k0 * p01, p10 - k1 * p00, p11 - k1 * p01)
        return self.state()

    def state(self) -> SmoothedDistance:
        """Current filtered distance, its sigma, closing speed and time to contact."""
        if self._x is None:
            return SmoothedDistance(math.nan, math.nan, math.nan, math.nan)
        d, rate = self._x
        closing = 0.0 - rate  # not -rate: a still object's rate 0.0 would close at -0.0 m/s
        ttc = d / closing if closing > 1e-6 and d > 0 else math.inf
        return SmoothedDistance(d, math.sqrt(max(self._p[0], 0.0)), closing, ttc)
