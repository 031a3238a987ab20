"""Distance-error metrics, vectorised, overall, per range bin and within a range.

The metrics of monocular depth evaluation (Eigen, Puhrsch and Fergus 2014,
"Depth map prediction from a single image using a multi-scale deep network",
section 5) applied to one distance per object, plus the detection view of
the nfd paper (Table 8): an object whose estimate is missing (NaN) was not
detected. With ``t`` the true and ``e`` the estimated distance over the
detected objects:

* MAPE (%) = 100 * mean |e - t| / t (the paper's measure; ``mape_pct``)
* AbsRel = mean |e - t| / t (the same number as a fraction; ``abs_rel``)
* SqRel (m) = mean (e - t)^2 / t
* RMSE (m) = sqrt(mean (e - t)^2); RMSE log = sqrt(mean (ln e - ln t)^2)
* delta_k = fraction with max(e / t, t / e) < 1.25^k, k = 1, 2, 3
* recall = detected / objects; precision = detected / estimates, where an
  estimate without a true distance (NaN truth) is a false positive.

Bins and ranges select by the true distance, ``lo <= t < hi``; a false
positive has no true distance and is placed by its estimate instead, so that
the precision of a bin counts the false alarms at that range.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

__all__ = [
    "DELTA_BASE",
    "RANGE_BINS_M",
    "DistanceMetrics",
    "bin_label",
    "binned_metrics",
    "distance_metrics",
]

#: Range bins of the true distance (m), ``lo <= t < hi``; the last is open.
RANGE_BINS_M: tuple[tuple[float, float], ...] = ((0.0, 10.0), (10.0, 20.0), (20.0, 40.0), (40.0, math.inf))

#: Threshold base of the delta accuracies (Eigen et al. 2014): 1.25, 1.25^2, 1.25^3.
DELTA_BASE = 1.25


@dataclass(frozen=True)
class DistanceMetrics:
    """Error and detection figures of a set of objects; NaN where undefined.

    Parameters
    ----------
    n_objects : int
        Objects with a true distance.
    n_detected : int
        Of those, the ones with an estimate (the metrics below use these).
    n_estimates : int
        All estimates, including those without a true distance (false positives).
    recall, precision : float
        ``n_detected / n_objects`` and ``n_detected / n_estimates`` (fractions).
    mape_pct : float
        Mean absolute percentage error (%), ``100 * abs_rel``.
    abs_rel : float
        Mean relative absolute error (fraction).
    sq_rel_m : float
        Mean squared error over the true distance (m).
    rmse_m : float
        Root mean squared error (m).
    rmse_log : float
        Root mean squared error of the natural logs.
    delta1, delta2, delta3 : float
        Fractions of detected objects with ``max(e/t, t/e) < 1.25^k``.
    """

    n_objects: int
    n_detected: int
    n_estimates: int
    recall: float
    precision: float
    mape_pct: float
    abs_rel: float
    sq_rel_m: float
    rmse_m: float
    rmse_log: float
    delta1: float
    delta2: float
    delta3: float

    def to_dict(self) -> dict[str, Any]:
        """The fields as a plain dict (JSON keys are the field names)."""
        return asdict(self)


def bin_label(lo_m: float, hi_m: float) -> str:
    """Name of a range bin, as used for JSON keys: ``"0-10"``, ``"40+"``.

    Examples
    --------
    >>> bin_label(10, 20), bin_label(40, float("inf"))
    ('10-20', '40+')
    """

    def fmt(v: float) -> str:
        return f"{v:g}"

    return f"{fmt(lo_m)}+" if math.isinf(hi_m) else f"{fmt(lo_m)}-{fmt(hi_m)}"


def _arrays(truth_m: Any, estimate_m: Any) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(truth_m, dtype=np.float64).reshape(-1)
    e = np.asarray(estimate_m, dtype=np.float64).reshape(-1)
    if e.size != t.size:
        raise ValueError(f"estimate_m: expected {t.size} values (one per truth_m), got {e.size}")
    if np.any(np.isinf(t)) or np.any(t[np.isfinite(t)] <= 0):
        raise ValueError("truth_m: true distances must be positive and finite (NaN = no object)")
    if np.any(np.isinf(e)) or np.any(e[np.isfinite(e)] <= 0):
        raise ValueError("estimate_m: estimates must be positive and finite (NaN = missed object)")
    return t, e


def _ratio(num: int, den: int) -> float:
    return num / den if den else math.nan


def distance_metrics(
    truth_m: Any, estimate_m: Any, *, range_m: tuple[float, float] | None = None
) -> DistanceMetrics:
    """All metrics of one set of objects, optionally only those within a range.

    Parameters
    ----------
    truth_m : array_like, shape (N,), float, metres
        True distance of each object; NaN for an estimate with no object (a
        false positive).
    estimate_m : array_like, shape (N,), float, metres
        Estimated distance; NaN for a missed object.
    range_m : (float, float), optional
        Keep objects with ``lo <= truth < hi`` (false positives: by their
        estimate). The paper's "within effective distance" is ``(0, 10)``.

    Returns
    -------
    DistanceMetrics
        Counts are 0 and the error metrics NaN for an empty selection.

    Raises
    ------
    ValueError
        Shapes differ, or a finite distance is zero, negative or infinite.

    Examples
    --------
    >>> m = distance_metrics([2.0, 4.0, 10.0], [2.2, 4.0, float("nan")])
    >>> m.n_detected, round(m.recall, 4), round(m.mape_pct, 6), m.delta1
    (2, 0.6667, 5.0, 1.0)
    """
    t, e = _arrays(truth_m, estimate_m)
    if range_m is not None:
        try:
            lo, hi = (float(v) for v in range_m)
        except (TypeError, ValueError):
            raise ValueError(f"range_m: expected two numbers (lo, hi), got {range_m!r}") from None
        if not lo < hi:
            raise ValueError(f"range_m: expected lo < hi, got {range_m}")
        where = np.where(np.isfinite(t), t, e)
        keep = (where >= lo) & (where < hi)
        t, e = t[keep], e[keep]
    has_truth = np.isfinite(t)
    has_estimate = np.isfinite(e)
    hit = has_truth & has_estimate
    n_objects, n_detected, n_estimates = int(has_truth.sum()), int(hit.sum()), int(has_estimate.sum())
    th, eh = t[hit], e[hit]
    if n_detected:
        err = eh - th
        rel = np.abs(err) / th
        ratio = np.maximum(eh / th, th / eh)
        abs_rel = float(rel.mean())
        sq_rel = float(np.mean(err**2 / th))
        rmse = float(np.sqrt(np.mean(err**2)))
        rmse_log = float(np.sqrt(np.mean((np.log(eh) - np.log(th)) ** 2)))
        deltas = [float(np.mean(ratio < DELTA_BASE**k)) for k in (1, 2, 3)]
    else:
        abs_rel = sq_rel = rmse = rmse_log = math.nan
        deltas = [math.nan] * 3
    return DistanceMetrics(
        n_objects=n_objects,
        n_detected=n_detected,
        n_estimates=n_estimates,
        recall=_ratio(n_detected, n_objects),
        precision=_ratio(n_detected, n_estimates),
        mape_pct=100.0 * abs_rel,
        abs_rel=abs_rel,
        sq_rel_m=sq_rel,
        rmse_m=rmse,
        rmse_log=rmse_log,
        delta1=deltas[0],
        delta2=deltas[1],
        delta3=deltas[2],
    )


def binned_metrics(
    truth_m: Any,
    estimate_m: Any,
    bins_m: Sequence[tuple[float, float]] = RANGE_BINS_M,
) -> dict[str, DistanceMetrics]:
    """Metrics per range bin of the true distance, keyed by :func:`bin_label`.

    Parameters
    ----------
    truth_m, estimate_m : array_like, shape (N,), metres
        As in :func:`distance_metrics`.
    bins_m : sequence of (lo, hi)
        Bins ``lo <= truth < hi``; :data:`RANGE_BINS_M` by default.

    Returns
    -------
    dict of str to DistanceMetrics
        In the order of *bins_m*; an empty bin has ``n_objects == 0``.

    Examples
    --------
    >>> bins = binned_metrics([5.0, 15.0, 50.0], [5.5, 15.0, 40.0])
    >>> list(bins), round(bins["40+"].abs_rel, 3)
    (['0-10', '10-20', '20-40', '40+'], 0.2)
    """
    return {bin_label(lo, hi): distance_metrics(truth_m, estimate_m, range_m=(lo, hi)) for lo, hi in bins_m}
