"""The scalar small-batch engine against the vectorised one: same result on every input.

``camrange.distance._small.engine`` re-implements the vectorised engine's arithmetic on
Python floats for a few boxes through a distortion-free pinhole (the configuration of
most video frames). The two must agree to rounding on anything, valid or not.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from camrange.camera import Camera, Pinhole, Pose, PoseUncertainty
from camrange.camera.pose import rotation_ground_from_camera
from camrange.distance import _small, estimate_distances
from camrange.distance.estimate import _engine, _vectorised_engine
from camrange.distance.result import ROW_KEYS

FLOAT_KEYS = [k for k in ROW_KEYS if k not in ("status", "in_range")]
NAMES = ["person", "car", "pillar", "fence", "unknown thing", "Car "]


def assert_same(small, ref, boxes=None):
    """Equal to rounding: 1e-12, scaled for boxes under a few pixels high.

    The size model divides by the box height, the difference of two image rows:
    for a box 0.01 px high its last digits are the rounding of rows of ~500 px,
    amplified 500 / 0.01 times, and two correct orders of the same operations
    differ there (hypothesis found 2.8e-12 on a 0.0117 px box with a 1 degree roll).
    """
    rtol = np.full(len(small.distance_m), 1e-12)
    if boxes is not None and len(boxes):
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            h = np.abs(boxes[:, 3] - boxes[:, 1])
            cond = np.where(np.isfinite(h) & (h > 0), 2.0 * 640.0 / h, 1.0)
        # capped: a box 2e-313 px high made the factor inf, and inf * 0 a NaN bound (hypothesis)
        rtol *= np.clip(cond, 1.0, 1e12)
    for key in FLOAT_KEYS:
        a, b = getattr(small, key), getattr(ref, key)
        np.testing.assert_array_equal(np.isnan(a), np.isnan(b), err_msg=key)
        finite = ~np.isnan(a) & np.isfinite(b)
        np.testing.assert_array_less(
            np.abs(a[finite] - b[finite]), 1e-12 + rtol[finite] * np.abs(b[finite]) + 1e-300, err_msg=key
        )
        np.testing.assert_array_equal(a[~np.isfinite(b)], b[~np.isfinite(b)], err_msg=key)
        assert getattr(small, key).dtype == np.float64 and getattr(small, key).flags.c_contiguous
    np.testing.assert_array_equal(small.status, ref.status)
    np.testing.assert_array_equal(small.in_range, ref.in_range)
    assert small.method == ref.method and small.status.dtype == ref.status.dtype


coordinate = st.one_of(
    st.floats(-100.0, 740.0, allow_nan=False),
    st.sampled_from([0.0, 0.5, 1.0, 639.0, 640.0, 479.0, 480.0, math.nan, math.inf, -math.inf]),
)


@st.composite
def scenes(draw):
    f = draw(st.floats(200.0, 1500.0))
    pose = Pose(
        draw(st.floats(0.2, 3.0)),
        pitch_deg=draw(st.one_of(st.just(0.0), st.floats(-20.0, 30.0).filter(lambda p: abs(p) > 1e-9))),
        roll_deg=draw(st.one_of(st.just(0.0), st.floats(-10.0, 10.0))),
        yaw_deg=draw(st.one_of(st.just(0.0), st.floats(-10.0, 10.0))),
    )
    unc = PoseUncertainty(
        height_m=draw(st.sampled_from([0.0, 0.05])),
        pitch_deg=draw(st.sampled_from([0.0, 0.5, 2.0])),
        box_px=draw(st.sampled_from([0.0, 1.0, 3.0])),
        ground_slope_deg=draw(st.sampled_from([0.0, 1.5])),
    )
    heights = draw(st.sampled_from([{}, {"pillar": (2.5, 0.2)}, {"car": (1.6, 0.0)}]))
    lens = Pinhole(
        f,
        f * draw(st.floats(0.9, 1.1)),
        draw(st.floats(250.0, 390.0)),
        draw(st.floats(180.0, 300.0)),
        640,
        480,
    )
    camera = Camera(lens, pose, uncertainty=unc, class_heights_m=heights)
    n = draw(st.integers(0, _small.MAX_BOXES))
    boxes = np.array(
        draw(st.lists(st.tuples(*[coordinate] * 4), min_size=n, max_size=n)), np.float64
    ).reshape(n, 4)
    names = draw(st.lists(st.sampled_from(NAMES), min_size=n, max_size=n))
    return camera, boxes, names


@settings(max_examples=300, deadline=None)
@example(  # hypothesis, 12000 examples: a 0.0117 px high box, 1 degree of roll (see assert_same)
    (
        Camera(
            Pinhole(200.0, 187.5, 250.0, 180.0, 640, 480),
            Pose(1.0, roll_deg=1.0),
            PoseUncertainty(0, 0, 0, 0),
        ),
        np.array([[0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 9.0, 0.01171875]]),
        ["person", "person"],
    ),
    "size",
    "bottom_center",
    None,
)
@given(
    scenes(),
    st.sampled_from(["position", "size", "fused"]),
    st.sampled_from(["bottom_center", "nearest_corner"]),
    st.one_of(st.none(), st.floats(-10.0, 10.0)),  # objects turned by another roll (self-calibration)
)
def test_small_engine_matches_the_vectorised_one(scene, method, poi, upright_roll_deg):
    camera, boxes, names = scene
    pose = camera.pose
    upright = (
        None
        if upright_roll_deg is None
        else rotation_ground_from_camera(pose.pitch, math.radians(upright_roll_deg), pose.yaw)
    )
    ref = _vectorised_engine(camera, boxes, names, "exact", poi, 5.0, method, upright)
    try:
        small = _small.engine(camera, boxes, names, poi, 5.0, method, upright)
    except (ArithmeticError, ValueError):  # the engine falls back: then it is the vectorised result
        small = _engine(camera, boxes, names, "exact", poi, 5.0, method, upright_roll_deg)
    assert_same(small, ref, boxes)


def boxes_of_every_kind():
    """Ordinary, cut by each border, beyond the horizon, degenerate, NaN, outside the image."""
    return np.array(
        [
            [300.5, 205.0, 340.5, 290.0],  # a person at 15 m
            [100.0, 150.0, 260.0, 400.0],  # a car, nearer
            [0.0, 200.0, 60.0, 300.0],  # cut on the left
            [500.0, 0.5, 640.0, 380.0],  # cut at the top and right
            [200.0, 300.0, 400.0, 480.0],  # cut at the bottom
            [300.0, 100.0, 340.0, 200.0],  # bottom above the horizon
            [300.0, 100.0, 300.0, 200.0],  # zero width
            [math.nan, 1.0, 2.0, 3.0],
        ]
    )


@pytest.mark.parametrize("method", ["position", "size", "fused"])
@pytest.mark.parametrize("pitch_deg", [0.0, 4.0])
def test_small_engine_on_every_kind_of_box(method, pitch_deg):
    camera = Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(1.5, pitch_deg=pitch_deg))
    boxes = boxes_of_every_kind()
    names = ["person", "car", "car", "person", "car", "person", "car", "car"]
    small = _small.engine(camera, boxes, names, "bottom_center", 5.0, method)
    assert_same(small, _vectorised_engine(camera, boxes, names, "exact", "bottom_center", 5.0, method))
    statuses = set(small.status.tolist())
    assert {"ok", "touches_border", "beyond_horizon", "invalid_box"} <= statuses
    # the public entry point takes the scalar path for these 8 boxes, the vectorised one for 9
    np.testing.assert_array_equal(
        estimate_distances(camera, boxes, names, method=method).distance_m, small.distance_m
    )
    nine = estimate_distances(camera, np.vstack([boxes, boxes[:1]]), [*names, "person"], method=method)
    np.testing.assert_allclose(nine.distance_m[:8], small.distance_m, rtol=1e-12)


def test_small_engine_worked_example():
    """Closed form: bottom edge 50 px below the principal point, on its column: 1.5 m * 500 / 50 = 15 m."""
    camera = Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(1.5))
    r = _small.engine(
        camera, np.array([[300.0, 205.0, 340.0, 290.0]]), ["person"], "bottom_center", 5.0, "position"
    )
    assert r.distance_m[0] == pytest.approx(15.0, rel=1e-12) and r.status[0] == "ok"
    empty = _small.engine(camera, np.zeros((0, 4)), [], "bottom_center", 5.0, "fused")
    assert len(empty) == 0 and empty.status.dtype == np.dtype("<U14")


def test_an_arithmetic_error_falls_back_to_the_vectorised_engine(monkeypatch):
    """Where Python raises (a zero divisor: numpy would give inf/NaN), numpy's result is used."""
    camera = Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(1.5, pitch_deg=3.0))
    boxes = boxes_of_every_kind()
    names = ["person"] * len(boxes)

    def raises(*args, **kwargs):
        raise ZeroDivisionError("float division by zero")

    monkeypatch.setattr(_small, "engine", raises)
    assert_same(
        _engine(camera, boxes, names, "exact", "bottom_center", 5.0, "fused"),
        _vectorised_engine(camera, boxes, names, "exact", "bottom_center", 5.0, "fused"),
    )
