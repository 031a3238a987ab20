"""annotate takes boxes as (N, 4) and whole-number line widths, as the rest of the API.

Reference: ``reshape(-1, 4)`` read one row of 8 values as two boxes and a flat
``(4,)`` box as one, where estimate_distances and the tracker refuse both; OpenCV
refused ``thickness=2.0`` with a multi-line "Overload resolution failed" error.
"""

from __future__ import annotations

import numpy as np
import pytest

from camrange.viz.annotate import annotate

IMG = np.zeros((60, 60, 3), np.uint8)


def test_a_whole_float_thickness_is_the_int():
    a = annotate(IMG, [[10, 10, 40, 50]], ["car"], thickness=3.0)
    np.testing.assert_array_equal(a, annotate(IMG, [[10, 10, 40, 50]], ["car"], thickness=3))


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        (
            {"thickness": "2"},
            TypeError,
            "thickness must be a whole number of pixels from 1 to 1000, got str '2'",
        ),
        ({"thickness": True}, TypeError, "got bool True"),
        (
            {"thickness": 2.5},
            ValueError,
            "thickness must be a whole number of pixels from 1 to 1000, got 2.5",
        ),
        ({"thickness": 0}, ValueError, "from 1 to 1000, got 0"),
        ({"font_scale": "1"}, TypeError, "font_scale must be a number > 0, got str '1'"),
        ({"font_scale": 0.0}, ValueError, "font_scale must be a finite number > 0, got 0.0"),
    ],
)
def test_bad_drawing_options_are_named(kwargs, error, match):
    with pytest.raises(error, match=match):
        annotate(IMG, [[10, 10, 40, 50]], ["car"], **kwargs)


@pytest.mark.parametrize(
    ("xyxy", "names", "match"),
    [
        ([10, 10, 40, 50], ["car"], r"got one flat box \(4,\): write \[\[x1, y1, x2, y2\]\]"),
        ([[10, 10, 40, 50, 1, 1, 5, 5]], ["car", "car"], r"expected shape \(N, 4\), got \(1, 8\)"),
    ],
)
def test_boxes_must_be_n_by_4(xyxy, names, match):
    with pytest.raises(ValueError, match=match):
        annotate(IMG, xyxy, names)
