"""Metrics against closed-form values (hand-computed) and their properties."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from camrange.evaluate.metrics import RANGE_BINS_M, bin_label, binned_metrics, distance_metrics

NAN = math.nan


def test_closed_form_values():
    # truth 2, 4, 8; estimates 2.5 (+25 %), 3 (-25 %), 8 (exact), by hand:
    t = [2.0, 4.0, 8.0]
    e = [2.5, 3.0, 8.0]
    m = distance_metrics(t, e)
    assert m.n_objects == m.n_detected == m.n_estimates == 3
    assert m.abs_rel == pytest.approx((0.25 + 0.25 + 0) / 3)
    assert m.mape_pct == pytest.approx(100 * m.abs_rel)
    assert m.sq_rel_m == pytest.approx((0.25 / 2 + 1.0 / 4 + 0) / 3)
    assert m.rmse_m == pytest.approx(math.sqrt((0.25 + 1.0) / 3))
    assert m.rmse_log == pytest.approx(math.sqrt((math.log(1.25) ** 2 + math.log(0.75) ** 2) / 3))
    # ratios max(e/t, t/e): 1.25 (not < 1.25), 1.333, 1 -> delta1 = 1/3; delta2 = 1
    assert m.delta1 == pytest.approx(1 / 3)
    assert m.delta2 == m.delta3 == 1.0
    assert m.recall == m.precision == 1.0


def test_missed_objects_and_false_positives():
    # object 3 missed (NaN estimate), row 4 an estimate with no object (NaN truth)
    m = distance_metrics([5.0, 10.0, 20.0, NAN], [5.5, 10.0, NAN, 7.0])
    assert (m.n_objects, m.n_detected, m.n_estimates) == (3, 2, 3)
    assert m.recall == pytest.approx(2 / 3)
    assert m.precision == pytest.approx(2 / 3)
    assert m.abs_rel == pytest.approx(0.05)


def test_range_selects_by_truth_and_false_positives_by_estimate():
    t = [5.0, 9.99, 10.0, NAN, NAN]
    e = [5.0, NAN, 11.0, 3.0, 30.0]
    near = distance_metrics(t, e, range_m=(0, 10))
    assert (near.n_objects, near.n_detected, near.n_estimates) == (2, 1, 2)  # 10.0 is outside [0, 10)
    assert near.precision == 0.5
    far = distance_metrics(t, e, range_m=(10, math.inf))
    assert (far.n_objects, far.n_detected, far.n_estimates) == (1, 1, 2)


def test_bins_partition_the_objects():
    t = np.array([0.5, 9.9, 10.0, 19.0, 25.0, 39.9, 40.0, 80.0])
    bins = binned_metrics(t, t * 1.1)
    assert list(bins) == ["0-10", "10-20", "20-40", "40+"]
    assert [b.n_objects for b in bins.values()] == [2, 2, 2, 2]
    assert all(b.abs_rel == pytest.approx(0.1) for b in bins.values())
    assert [bin_label(*b) for b in RANGE_BINS_M] == list(bins)


@pytest.mark.parametrize(
    ("truth", "estimate"),
    [([], []), ([NAN], [NAN]), ([3.0, 4.0], [NAN, NAN])],
    ids=["empty", "all-nan", "none-detected"],
)
def test_empty_selection_gives_nan_not_an_error(truth, estimate):
    m = distance_metrics(truth, estimate)
    assert m.n_detected == 0
    assert math.isnan(m.abs_rel) and math.isnan(m.rmse_m) and math.isnan(m.delta1)


@pytest.mark.parametrize(
    ("truth", "estimate", "match"),
    [
        ([1.0, 2.0], [1.0], "estimate_m"),
        ([0.0], [1.0], "truth_m"),
        ([-1.0], [1.0], "truth_m"),
        ([math.inf], [1.0], "truth_m"),
        ([1.0], [-2.0], "estimate_m"),
        ([1.0], [0.0], "estimate_m"),
        ([1.0], [math.inf], "estimate_m"),
    ],
)
def test_bad_input_raises_naming_the_parameter(truth, estimate, match):
    with pytest.raises(ValueError, match=match):
        distance_metrics(truth, estimate)


def test_bad_range():
    with pytest.raises(ValueError, match="range_m"):
        distance_metrics([1.0], [1.0], range_m=(10, 0))
    with pytest.raises(ValueError, match=r"range_m: expected two numbers \(lo, hi\), got \(0, 10, 20\)"):
        distance_metrics([1.0], [1.0], range_m=(0, 10, 20))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="range_m: expected two numbers"):
        distance_metrics([1.0], [1.0], range_m=5)  # type: ignore[arg-type]


def test_length_mismatch_says_what_was_found():
    with pytest.raises(ValueError, match=r"^estimate_m: expected 2 values \(one per truth_m\), got 1$"):
        distance_metrics([2.0, 4.0], [2.2])


distances = st.floats(0.5, 200.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(distances, distances), min_size=1, max_size=30), st.floats(0.1, 10.0))
def test_relative_metrics_are_scale_free(pairs, scale):
    t, e = np.array(pairs).T
    a, b = distance_metrics(t, e), distance_metrics(t * scale, e * scale)
    assert b.abs_rel == pytest.approx(a.abs_rel, rel=1e-9, abs=1e-12)
    assert b.rmse_log == pytest.approx(a.rmse_log, rel=1e-9, abs=1e-9)
    assert b.rmse_m == pytest.approx(a.rmse_m * scale, rel=1e-9, abs=1e-9)
    assert b.delta1 == a.delta1 or abs(b.delta1 - a.delta1) <= 1 / len(t)  # a ratio on the 1.25 edge
    assert 0.0 <= a.delta1 <= a.delta2 <= a.delta3 <= 1.0


@settings(max_examples=40, deadline=None)
@given(st.lists(distances, min_size=1, max_size=30))
def test_perfect_estimates(t):
    m = distance_metrics(t, t)
    assert m.abs_rel == 0.0 and m.rmse_m == 0.0 and m.rmse_log == 0.0
    assert m.delta1 == 1.0 and m.recall == 1.0
