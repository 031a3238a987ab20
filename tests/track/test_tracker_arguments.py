"""What BoxTracker and iou_matrix take: counts as whole numbers, boxes as (N, 4), huge boxes.

Reference values: a count is an int or a float holding one, as class ids are
(``class_id=2.0`` is class 2, so ``max_age=3.0`` is 3 frames); a box with a
coordinate near 1e300 px is ``invalid_box`` to the distance engine, so the
tracker gives it id 0, as a NaN box, without overflow warnings.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from camrange.track.tracker import MAX_BOX_COORD_PX, BoxTracker, iou_matrix


@pytest.mark.parametrize("value", [3, 3.0, np.int64(3), np.float32(3.0)])
def test_whole_counts_are_taken_as_class_ids_are(value):
    tracker = BoxTracker(max_age=value, min_hits=value)
    assert tracker.max_age == 3 and type(tracker.max_age) is int
    assert tracker.min_hits == 3 and type(tracker.min_hits) is int
    assert BoxTracker().update([[0, 0, 1, 1]], [256.0]).tolist() == [1]  # the class id rule


def test_a_whole_float_max_age_keeps_a_track_as_long_as_the_int():
    """max_age 2: a track coasts two frames without a match, then is dropped (either spelling)."""
    for max_age in (2, 2.0):
        tracker = BoxTracker(max_age=max_age)
        tracker.update([[0, 0, 10, 10]], [0])
        for _ in range(2):
            tracker.update(np.zeros((0, 4)), np.zeros(0))
        assert len(tracker.tracks) == 1
        tracker.update(np.zeros((0, 4)), np.zeros(0))
        assert tracker.tracks == []


def test_a_flat_box_is_refused_with_how_to_write_one():
    with pytest.raises(
        ValueError, match=r"^a: expected shape \(N, 4\), got one flat box \(4,\): write \[\[x1"
    ):
        iou_matrix(np.array([0, 0, 2, 2.0]), np.array([[1, 0, 3, 2.0]]))


@pytest.mark.parametrize("huge", [1e300, -1e300, 1.5e12, 1e200])
def test_boxes_near_1e300_are_not_tracked_and_warn_nothing(huge):
    boxes = np.array([[huge, huge, huge * 1.5, huge * 1.6], [0, 0, 10, 10]])
    if huge < 0:
        boxes[0] = [huge * 1.6, huge * 1.5, huge, huge]
    tracker = BoxTracker()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # "overflow encountered in scalar multiply" before
        for k in range(3):
            ids = tracker.update(boxes + np.array([k, 0, k, 0]), [0, 0])
            assert ids.tolist() == [0, 1]
    assert len(tracker.tracks) == 1
    assert np.isfinite(tracker.tracks[0].x).all() and np.isfinite(tracker.tracks[0].p).all()


def test_a_box_at_the_coordinate_limit_is_tracked():
    edge = MAX_BOX_COORD_PX
    ids = BoxTracker().update([[edge - 20, edge - 20, edge, edge]], [0])
    assert ids.tolist() == [1]
