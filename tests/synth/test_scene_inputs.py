"""Scene objects refuse what the docs exclude: below the ground, a colour beyond a byte, wrong sizes."""

from __future__ import annotations

import numpy as np
import pytest

from camrange.synth import Box, Cylinder


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (
            lambda: Box((0, 5), (1, 1, 1), base_m=-1),
            "base_m must be a height in metres on or above the ground",
        ),
        (lambda: Cylinder((0, 5), 0.2, 1.0, base_m=-0.5), "base_m must be"),
        (lambda: Box((0, 5), (1, 1, 1), base_m=float("nan")), "base_m must be"),
        (
            lambda: Box((0, 5), (1, 1, 1), color_bgr=(300, 0, 0)),
            "color_bgr must be three whole numbers from 0 to 255",
        ),
        (lambda: Box((0, 5), (1, 1, 1), color_bgr=(-1, 0, 0)), "color_bgr must be three whole numbers"),
        (lambda: Box((0, 5), (1, 1, 1), color_bgr=(1.5, 0, 0)), "color_bgr must be three whole numbers"),
        (lambda: Cylinder((0, 5), 0.2, 1.0, color_bgr=(0, 0)), "color_bgr must be 3 numbers"),
        (lambda: Box((0, 5), (1, 1)), "size_m must be 3 numbers, got shape \\(2,\\)"),
        (lambda: Box((0, 5), (1, 1, 1, 1)), "size_m must be 3 numbers"),
        (lambda: Box((0, 5, 1), (1, 1, 1)), "center_m must be 2 numbers, got shape \\(3,\\)"),
        (lambda: Cylinder((0,), 0.2, 1.0), "center_m must be 2 numbers"),
        (lambda: Box((0, np.nan), (1, 1, 1)), "center_m must be finite"),
        (lambda: Box((0, 5), (1, 1, 1), yaw_deg=np.inf), "yaw_deg must be finite"),
    ],
)
def test_bad_objects(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_values_are_stored_as_plain_tuples():
    b = Box(np.array([0.0, 5.0]), np.array([1.0, 2.0, 3.0]), color_bgr=np.array([10, 20, 30]))
    assert b.center_m == (0.0, 5.0) and b.size_m == (1.0, 2.0, 3.0) and b.color_bgr == (10, 20, 30)
    assert isinstance(b.color_bgr[0], int)
    assert hash(b) == hash(Box((0, 5), (1, 2, 3), color_bgr=(10, 20, 30)))  # frozen and hashable
    assert Box((0, 5), (1, 1, 1), base_m=0.0, color_bgr=(0, 0, 255)).top_m == 1.0
