import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from camrange.track import BoxTracker, DistanceFilter, iou_matrix


def test_iou_closed_forms():
    a = np.array([[0, 0, 10, 10.0]])
    assert iou_matrix(a, a)[0, 0] == pytest.approx(1.0)
    assert iou_matrix(a, np.array([[5, 0, 15, 10.0]]))[0, 0] == pytest.approx(50 / 150)
    assert iou_matrix(a, np.array([[20, 20, 30, 30.0]]))[0, 0] == 0.0
    assert iou_matrix(a, np.array([[np.nan, 0, 1, 1]]))[0, 0] == 0.0
    assert iou_matrix(np.zeros((0, 4)), a).shape == (0, 1)


def test_two_objects_keep_their_ids_while_moving():
    tracker = BoxTracker()
    ids_a, ids_b = set(), set()
    for k in range(30):
        a = [10 + 3 * k, 50, 40 + 3 * k, 120]
        b = [300 - 2 * k, 60, 330 - 2 * k, 140]
        ids = tracker.update(np.array([a, b], dtype=float), np.array([0, 0]))
        ids_a.add(int(ids[0]))
        ids_b.add(int(ids[1]))
    assert len(ids_a) == 1 and len(ids_b) == 1 and ids_a != ids_b


def test_detection_order_does_not_matter():
    tracker = BoxTracker()
    first = tracker.update(np.array([[0, 0, 10, 10], [100, 100, 120, 130.0]]), np.array([0, 1]))
    second = tracker.update(np.array([[101, 100, 121, 130], [1, 0, 11, 10.0]]), np.array([1, 0]))
    assert second.tolist() == first[::-1].tolist()


def test_classes_never_mix():
    tracker = BoxTracker()
    first = tracker.update(np.array([[0, 0, 10, 10.0]]), np.array([0]))
    second = tracker.update(np.array([[0, 0, 10, 10.0]]), np.array([1]))
    assert first[0] != second[0]


def test_track_survives_a_missed_frame_and_dies_after_max_age():
    tracker = BoxTracker(max_age=2)
    box = np.array([[50, 50, 80, 100.0]])
    tid = tracker.update(box, np.array([0]))[0]
    tracker.update(np.zeros((0, 4)), np.zeros(0))  # missed once
    assert tracker.update(box, np.array([0]))[0] == tid
    for _ in range(3):
        tracker.update(np.zeros((0, 4)), np.zeros(0))
    assert tracker.update(box, np.array([0]))[0] != tid


def test_invalid_boxes_get_no_id():
    tracker = BoxTracker()
    ids = tracker.update(np.array([[np.nan, 0, 1, 1], [5, 5, 5, 9], [0, 0, 4, 4.0]]), np.array([0, 0, 0]))
    assert ids[0] == 0 and ids[1] == 0 and ids[2] > 0


def test_distance_filter_reduces_noise_and_finds_closing_speed():
    """Closing at 2 m/s from 30 m at 10 fps with sigma 1 m: the filter beats the raw measurements."""
    dt = 0.1
    truth = 30.0 - 2.0 * dt * np.arange(100)
    ratios, speeds = [], []
    for seed in range(10):
        measured = truth + np.random.default_rng(seed).normal(0, 1.0, truth.size)
        f = DistanceFilter()
        smoothed = np.array([f.update(m, 1.0, dt).distance_m for m in measured])
        ratios.append(np.abs(smoothed - truth)[20:].mean() / np.abs(measured - truth)[20:].mean())
        speeds.append(f.state().closing_speed_m_s)
        state = f.state()
        assert state.time_to_contact_s == pytest.approx(state.distance_m / state.closing_speed_m_s)
    assert np.mean(ratios) < 0.5
    assert np.mean(speeds) == pytest.approx(2.0, abs=0.15)  # sd of one run ~0.2 m/s


def test_distance_filter_edge_cases():
    f = DistanceFilter()
    assert math.isnan(f.update(math.nan, math.nan, 0.1).distance_m)  # nothing yet
    s = f.update(10.0, math.nan, 0.1)  # sigma unknown -> 10 %
    assert s.distance_m == 10.0 and s.sigma_m == pytest.approx(1.0)
    s = f.update(math.nan, 1.0, 0.1)  # a frame without a measurement: prediction only
    assert s.distance_m == pytest.approx(10.0)
    assert s.time_to_contact_s == math.inf  # not approaching


def _pairs(rows, cols, iou, threshold):
    return {(int(r), int(c)) for r, c in zip(rows, cols, strict=True) if iou[r, c] >= threshold}


@settings(max_examples=300, deadline=None)
@given(
    st.integers(1, 6),
    st.integers(1, 6),
    st.data(),
    st.sampled_from([0.0, 0.3]),
)
def test_assignment_shortcut_gives_the_hungarian_matches(n_det, n_trk, data, threshold):
    """The separate-objects shortcut keeps exactly the pairs linear_sum_assignment keeps."""
    from scipy.optimize import linear_sum_assignment

    from camrange.track.tracker import _assign

    density = data.draw(st.sampled_from([0.1, 0.3, 0.7]))
    values = data.draw(
        st.lists(st.floats(0.01, 1.0), min_size=n_det * n_trk, max_size=n_det * n_trk), label="iou"
    )
    keep = data.draw(st.lists(st.booleans(), min_size=n_det * n_trk, max_size=n_det * n_trk), label="nonzero")
    iou = np.where(np.array(keep) & (np.array(values) < density + 0.3), values, 0.0).reshape(n_det, n_trk)
    ref = _pairs(*linear_sum_assignment(-iou), iou, threshold)
    got = _pairs(*_assign(iou, threshold), iou, threshold)
    if threshold > 0:
        assert got == ref
    else:  # with a zero threshold the IoU-0 pairs count: only the Hungarian result is valid
        assert got == ref and len(_assign(iou, threshold)[0]) == min(n_det, n_trk)


def test_kalman_update_matches_the_textbook_form():
    """The sliced update equals K = P H^T (H P H^T + R)^-1, x += K y, P = (I - K H) P."""
    from camrange.track.tracker import _P0, _R, TrackState, _to_z

    rng = np.random.default_rng(3)
    a = rng.normal(size=(7, 7))
    p = _P0 + a @ a.T
    x = np.array([100.0, 80.0, 900.0, 0.5, 1.0, -2.0, 3.0])
    track = TrackState(1, 0, x.copy(), p.copy())
    box = np.array([90.0, 60.0, 125.0, 120.0])
    track.update(box)
    h = np.eye(4, 7)
    k = p @ h.T @ np.linalg.inv(h @ p @ h.T + _R)
    np.testing.assert_allclose(track.x, x + k @ (_to_z(box) - h @ x), rtol=1e-12)
    np.testing.assert_allclose(track.p, (np.eye(7) - k @ h) @ p, rtol=1e-9, atol=1e-9)


def test_kalman_update_of_the_trackers_own_states_matches_the_textbook_form():
    """On the tracker's states S is diagonal (the model never couples the box components):
    the division it then uses gives the textbook update, step after step."""
    from camrange.track.tracker import _P0, _R, TrackState, _to_z

    rng = np.random.default_rng(4)
    track = TrackState(1, 0, np.array([100.0, 80.0, 900.0, 0.5, 0.0, 0.0, 0.0]), _P0.copy())
    h = np.eye(4, 7)
    for _ in range(40):
        track.predict()
        x, p = track.x.copy(), track.p.copy()
        s = h @ p @ h.T + _R
        assert np.count_nonzero(s - np.diag(np.diagonal(s))) == 0  # the branch under test
        cx, cy = rng.uniform(50, 150, 2)
        w, hh = rng.uniform(10, 60, 2)
        box = np.array([cx - w / 2, cy - hh / 2, cx + w / 2, cy + hh / 2])
        track.update(box)
        k = p @ h.T @ np.linalg.inv(s)
        # atol: the area's velocity is a difference of ~1e3 px^2 terms (the reference
        # rounds at ~1e-10 there); a wrong gain moves it by far more
        np.testing.assert_allclose(track.x, x + k @ (_to_z(box) - h @ x), rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(track.p, (np.eye(7) - k @ h) @ p, rtol=1e-9, atol=1e-9)


def _iou_reference(a, b):
    """The textbook pairwise IoU, one pair at a time (0 for degenerate or non-finite boxes)."""
    out = np.zeros((len(a), len(b)))
    for i, p in enumerate(a):
        for j, q in enumerate(b):
            with np.errstate(invalid="ignore", over="ignore"):
                w = max(0.0, min(p[2], q[2]) - max(p[0], q[0]))
                h = max(0.0, min(p[3], q[3]) - max(p[1], q[1]))
                inter = w * h
                union = max(0.0, p[2] - p[0]) * max(0.0, p[3] - p[1]) + max(0.0, q[2] - q[0]) * max(
                    0.0, q[3] - q[1]
                )
                union -= inter
                value = inter / union if union > 0 else 0.0
            out[i, j] = 0.0 if not np.isfinite(value) else value
    return out


edge = st.one_of(
    st.floats(-50.0, 150.0, allow_nan=False), st.sampled_from([0.0, 10.0, np.nan, np.inf, -np.inf])
)
boxes_strategy = st.lists(st.tuples(edge, edge, edge, edge), min_size=0, max_size=7)  # <= 16 pairs: floats


@settings(max_examples=300, deadline=None)
@given(boxes_strategy, boxes_strategy)
def test_iou_matrix_matches_the_pairwise_formula(a, b):
    a = np.array(a, np.float64).reshape(-1, 4)
    b = np.array(b, np.float64).reshape(-1, 4)
    got = iou_matrix(a, b)
    assert got.shape == (len(a), len(b))
    finite = np.isfinite(a).all(1)[:, None] & np.isfinite(b).all(1)[None, :]
    np.testing.assert_allclose(got[finite], _iou_reference(a, b)[finite], rtol=1e-12, atol=1e-15)
    assert ((got >= 0) & (got <= 1 + 1e-12)).all()
    if finite.all() and len(a) * len(b) <= 16:  # the float loop and the numpy path: the same values
        from camrange.track import tracker

        wide = tracker._SMALL_PAIRS
        try:
            tracker._SMALL_PAIRS = -1
            np.testing.assert_array_equal(iou_matrix(a, b), got)
        finally:
            tracker._SMALL_PAIRS = wide


def test_distance_filter_matches_the_matrix_form():
    """The float filter is the textbook Kalman filter (F, Q, H = (1, 0)) in matrix form."""
    rng = np.random.default_rng(5)
    f = DistanceFilter(accel_sigma_m_s2=0.7)
    x, p = None, None
    for k in range(40):
        dt = float(rng.uniform(0.02, 0.2))
        z = 20.0 - 0.5 * k + float(rng.normal(0, 0.3)) if k % 7 else math.nan
        sigma = float(rng.uniform(0.1, 1.0))
        got = f.update(z, sigma, dt)
        if x is None:
            if math.isfinite(z):
                x, p = np.array([z, 0.0]), np.diag([sigma**2, 25.0])
            continue
        fm = np.array([[1.0, dt], [0.0, 1.0]])
        q = 0.49 * np.array([[dt**4 / 4, dt**3 / 2], [dt**3 / 2, dt**2]])
        x, p = fm @ x, fm @ p @ fm.T + q
        if math.isfinite(z):
            h = np.array([1.0, 0.0])
            gain = p @ h / (h @ p @ h + sigma**2)
            x, p = x + gain * (z - h @ x), p - np.outer(gain, h @ p)
        np.testing.assert_allclose(f.x, x, rtol=1e-12)
        np.testing.assert_allclose(f.p, p, rtol=1e-10, atol=1e-12)
        assert got.distance_m == pytest.approx(x[0], rel=1e-12)
        assert got.sigma_m == pytest.approx(math.sqrt(p[0, 0]), rel=1e-10)
    assert DistanceFilter().x is None and DistanceFilter().p.shape == (2, 2)


def test_a_still_object_closes_at_zero_not_negative_zero():
    # An object first seen has rate 0.0; -rate was -0.0, written as "closing_speed_m_s": -0.0
    # on hundreds of rows of `measure --json` (IEEE 754: 0.0 - 0.0 is +0.0, -(0.0) is -0.0).
    f = DistanceFilter()
    s = f.update(12.0, 0.5, 0.1)
    assert s.closing_speed_m_s == 0.0 and math.copysign(1.0, s.closing_speed_m_s) == 1.0
    assert s.time_to_contact_s == math.inf


def test_an_infinite_sigma_carries_no_weight():
    """sigma = inf (the engine's for a point one box_px from the horizon): the prediction is kept."""
    f = DistanceFilter()
    assert math.isnan(f.update(20.0, math.inf, 0.1).distance_m)  # no state from a weightless start
    s = f.update(10.0, 0.1, 0.1)  # the first real measurement starts the filter
    assert s.distance_m == 10.0 and s.closing_speed_m_s == 0.0 and s.time_to_contact_s == math.inf
    steady = DistanceFilter()
    for _ in range(10):
        before = steady.update(10.0, 0.5, 0.1)
    after = steady.update(75000.0, math.inf, 0.1)  # as a NaN measurement: prediction only
    reference = DistanceFilter()
    for _ in range(10):
        reference.update(10.0, 0.5, 0.1)
    assert after == reference.update(math.nan, 0.5, 0.1)
    assert after.distance_m == pytest.approx(before.distance_m, abs=1e-9)


@pytest.mark.parametrize(
    "a, b",
    [
        ([[0, 0, 2, 2, 1, 1, 3, 3]], [[0, 0, 2, 2]]),  # one row of 8 values is not two boxes
        (np.zeros((2, 3, 4)), [[0, 0, 1, 1]]),
        ([[0, 0, 2, 2]], [0, 0, 2, 2]),  # a flat box, refused as estimate_distances does
        ([[0, 0, 2]], [[0, 0, 2, 2]]),
    ],
)
def test_iou_matrix_refuses_other_shapes(a, b):
    with pytest.raises(ValueError, match=r"^(a|b): expected shape"):
        iou_matrix(a, b)


@pytest.mark.parametrize(
    "xyxy, class_id, error, match",
    [
        ([[0, 0, 1, 1, 2, 2, 3, 3]], [0, 0], ValueError, r"xyxy: expected shape \(\.\.\., 4\), got \(1, 8\)"),
        ([[0, 0, 1, 1], [5, 5, 6, 6]], [0], ValueError, "class_id: expected one per box, got 2 boxes and 1"),
        ([[0, 0, 1, 1]], [np.nan], ValueError, "class_id: expected integers, got nan"),
        ([[0, 0, 1, 1]], [0.7], ValueError, "class_id: expected integers, got 0.7"),
        ([[0, 0, 1, 1]], ["1"], TypeError, "class_id: expected integers"),
    ],
)
def test_tracker_update_refuses_bad_input(xyxy, class_id, error, match):
    tracker = BoxTracker()
    with pytest.raises(error, match=match):
        tracker.update(xyxy, class_id)
    assert tracker.tracks == []  # nothing half-done


def test_tracker_accepts_integer_valued_float_ids():
    assert BoxTracker().update([[0, 0, 1, 1]], [2.0]).tolist() == [1]


@pytest.mark.parametrize(
    "kwargs, error",
    [
        ({"max_age": 2.5}, ValueError),
        ({"max_age": -1}, ValueError),
        ({"max_age": float("nan")}, ValueError),
        ({"min_hits": "1"}, TypeError),
        ({"max_age": True}, TypeError),  # a bool is no count (is_real_number)
        ({"max_age": None}, TypeError),
        ({"iou_threshold": "0.3"}, TypeError),  # was a raw "'<=' not supported" TypeError
        ({"iou_threshold": 1.5}, ValueError),
        ({"iou_threshold": float("nan")}, ValueError),
    ],
)
def test_tracker_refuses_bad_settings(kwargs, error):
    with pytest.raises(error, match=f"^{next(iter(kwargs))} must be"):
        BoxTracker(**kwargs)
