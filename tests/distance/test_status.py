"""Per-box statuses: invalid boxes, horizon, border; never an exception, never a bad distance."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from camrange.camera import Camera, Fisheye, FovLinear, Pinhole, Pose
from camrange.distance import ROW_KEYS, STATUS, DistanceResult, estimate_distances

PIN = Pinhole(700.0, 700.0, 639.5, 359.5, 1280, 720)
CAM = Camera(PIN, Pose(1.6, pitch_deg=2.0))


@pytest.mark.parametrize(
    "box, status",
    [
        ([600.0, 300.0, 680.0, 500.0], "ok"),
        ([np.nan, 300.0, 680.0, 500.0], "invalid_box"),
        ([600.0, 300.0, np.inf, 500.0], "invalid_box"),
        ([680.0, 300.0, 600.0, 500.0], "invalid_box"),  # negative width
        ([600.0, 300.0, 600.0, 500.0], "invalid_box"),  # zero width
        ([600.0, 500.0, 680.0, 500.0], "invalid_box"),  # zero height
        ([2000.0, 300.0, 2100.0, 500.0], "invalid_box"),  # entirely outside
        ([600.0, -300.0, 680.0, -10.0], "invalid_box"),
        ([600.0, 100.0, 680.0, 300.0], "beyond_horizon"),  # bottom above the horizon row
        ([0.0, 300.0, 80.0, 500.0], "touches_border"),
        ([-20.0, 300.0, 80.0, 500.0], "touches_border"),  # partly outside
        ([600.0, 300.0, 680.0, 720.0], "touches_border"),
    ],
)
def test_status_table(box, status) -> None:
    for method in ("position", "size", "fused"):
        r = estimate_distances(CAM, [box], ["person"], method=method)
        assert str(r.status[0]) == status
        if status == "invalid_box":
            assert all(np.isnan(getattr(r, k)[0]) for k in ROW_KEYS if k not in ("status", "in_range"))
            assert not r.in_range[0]
        if status == "beyond_horizon":
            assert np.isnan(r.distance_position_m[0])


def test_horizon_row_is_beyond() -> None:
    level = Camera(PIN, Pose(1.6))
    on_horizon = [600.0, 300.0, 680.0, PIN.cy + 0.5]  # bottom pixel centre exactly at cy
    r = estimate_distances(level, [on_horizon], ["car"], method="position")
    assert str(r.status[0]) == "beyond_horizon" and np.isnan(r.distance_m[0])


def test_border_inflates_sigma() -> None:
    whole = [600.0, 300.0, 680.0, 500.0]
    cut_top = [600.0, 0.0, 680.0, 500.0]
    r = estimate_distances(CAM, [whole, cut_top], ["person", "person"])
    assert r.sigma_size_m[1] > 5 * r.sigma_size_m[0] * r.distance_size_m[1] / r.distance_size_m[0]


def test_empty_input() -> None:
    for empty in (np.zeros((0, 4)), [], np.zeros((0,))):
        r = estimate_distances(CAM, empty, [])
        assert isinstance(r, DistanceResult) and len(r) == 0 and r.rows() == []


@pytest.mark.parametrize(
    "xyxy, names, match",
    [
        (np.zeros((2, 3)), ["a", "b"], "xyxy"),
        (np.zeros((2, 4)), ["a"], "class_names"),
        (np.zeros(4), ["a"], "xyxy"),
    ],
)
def test_bad_arguments_raise(xyxy, names, match) -> None:
    with pytest.raises(ValueError, match=match):
        estimate_distances(CAM, xyxy, names)


def test_bad_choices_raise() -> None:
    with pytest.raises(ValueError, match="method"):
        estimate_distances(CAM, np.zeros((0, 4)), [], method="laser")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="poi"):
        estimate_distances(CAM, np.zeros((0, 4)), [], poi="top")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="position_model"):
        estimate_distances(CAM, np.zeros((0, 4)), [], position_model="x")  # type: ignore[arg-type]


def test_rows_keys_and_indexing() -> None:
    r = estimate_distances(CAM, [[600.0, 300.0, 680.0, 500.0], [np.nan] * 4], ["person", "car"])
    rows = r.rows()
    assert [tuple(row) for row in rows] == [ROW_KEYS, ROW_KEYS]
    assert isinstance(rows[0]["distance_m"], float) and isinstance(rows[0]["in_range"], bool)
    assert len(r[r.status == "ok"]) == 1


CAMERAS = [
    CAM,
    Camera(FovLinear(49.61, 53.07, 416, 416), Pose(1.2)),
    Camera(Fisheye.from_fov("equidistant", 190.0, 800, 800), Pose(1.0, pitch_deg=30.0, roll_deg=5.0)),
    Camera(Pinhole(500.0, 500.0, 320.0, 240.0, 640, 480, k1=-0.2), Pose(2.0, pitch_deg=-5.0)),
]
coords = st.one_of(st.floats(-3000.0, 3000.0), st.sampled_from([np.nan, np.inf, -np.inf, 0.0]))


@settings(max_examples=80, deadline=None)
@given(
    boxes=arrays(np.float64, st.tuples(st.integers(0, 12), st.just(4)), elements=coords),
    cam_index=st.integers(0, len(CAMERAS) - 1),
    method=st.sampled_from(["position", "size", "fused"]),
    model=st.sampled_from(["exact", "paper"]),
    poi=st.sampled_from(["bottom_center", "nearest_corner"]),
)
def test_random_boxes_give_valid_rows(boxes, cam_index, method, model, poi) -> None:
    names = ["person", "car", "zebra"] * 4
    with np.errstate(all="raise"):  # no floating-point warning escapes the engine
        r = estimate_distances(
            CAMERAS[cam_index], boxes, names[: len(boxes)], method=method, position_model=model, poi=poi
        )
    assert len(r) == len(boxes)
    assert set(r.status.tolist()) <= set(STATUS)
    for key in ("distance_m", "distance_position_m", "distance_size_m"):
        d = getattr(r, key)
        assert np.all(np.isnan(d) | (np.isfinite(d) & (d > 0)))
    assert np.all(np.isnan(r.sigma_m) | (r.sigma_m >= 0))
    assert np.all(~r.in_range | np.isfinite(r.distance_m))
    assert np.all(np.isnan(r.distance_m[r.status == "invalid_box"]))


P0 = Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480)
PERSON_15M = [300.5, 205.0, 340.5, 290.0]  # bottom 50 px below cy: 1.5 m * 500 / 50 = 15 m


@pytest.mark.parametrize("n", [1, 6, 9])  # scalar few-box engine, vectorised engine
def test_a_single_str_is_not_a_list_of_class_names(n) -> None:
    cam = Camera(P0, Pose(1.5))
    with pytest.raises(TypeError, match="class_names: expected a sequence of class names, got a single str"):
        estimate_distances(cam, [PERSON_15M] * n, "person")
    with pytest.raises(TypeError, match="class_names"):
        estimate_distances(cam, [PERSON_15M] * n, None)  # type: ignore[arg-type]
    assert len(estimate_distances(cam, [PERSON_15M] * n, ("person",) * n)) == n  # a tuple is fine


@pytest.mark.parametrize(
    "xyxy",
    [[[0.0, 0.0, 2.0, 2.0, 1.0, 1.0, 3.0, 3.0]], np.zeros((2, 3, 4)), np.zeros((2, 5))],
)
def test_other_shapes_are_refused_naming_xyxy(xyxy) -> None:
    with pytest.raises(ValueError, match=r"^xyxy: expected shape"):
        estimate_distances(CAM, xyxy, ["a"] * len(xyxy))


@pytest.mark.parametrize("n", [1, 9])
@pytest.mark.parametrize(
    "box",
    [
        [300.5, 205.0, 340.5, 1e300],  # bottom far below the image: its ground point would be 0 m
        [-1e300, 205.0, 340.5, 290.0],  # left edge far outside: lateral 1.5e298 m
        [300.5, -1e300, 340.5, 290.0],
        [300.5, 205.0, 1e300, 290.0],
        [300.5, 205.0, 340.5, 11 * 480.0 + 1.0],  # just over ten image heights below the border
    ],
)
def test_absurd_boxes_are_invalid_never_zero(box, n) -> None:
    cam = Camera(P0, Pose(1.5))
    for method in ("position", "size", "fused"):
        r = estimate_distances(cam, [box] * n, ["person"] * n, method=method)
        assert str(r.status[0]) == "invalid_box"
        assert all(np.isnan(getattr(r, k)[0]) for k in ROW_KEYS if k not in ("status", "in_range"))


def test_a_box_partly_outside_the_image_is_still_measured() -> None:
    """An edge beyond the border: bottom edge 960 (row 959.5, 720 px below cy).

    Reference: the level pinhole's ground distance h f / (v - cy) = 1.5 * 500 / 720 m.
    """
    cam = Camera(P0, Pose(1.5))
    r = estimate_distances(cam, [[300.5, 205.0, 340.5, 960.0]], ["person"], method="position")
    assert str(r.status[0]) == "touches_border"
    assert r.distance_m[0] == pytest.approx(1.5 * 500 / 720, rel=1e-6)
    # unclipped boxes of a near, wide object (sweep S4: refused when the bound was one image size)
    for n in (1, 9):
        wide = estimate_distances(cam, [[-700.0, 250.0, 160.0, 400.0]] * n, ["car"] * n)
        assert str(wide.status[0]) == "touches_border" and np.isfinite(wide.distance_m[0])


# boxes whose size estimate fails for a known class (the survey: 66 of 3,000 random fisheye boxes)
NO_SIZE = [
    # a fisheye box whose top-left corner is outside the image circle
    (
        Camera(Fisheye.from_fov("equidistant", 190.0, 640, 640), Pose(1.5, pitch_deg=20.0)),
        [387.62156504, 582.23795793, 514.365113, 593.15881099],
    ),
    # a camera pitched 90 deg (looking straight down): no vertical extent to measure
    (
        Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(10.0, pitch_deg=90.0)),
        [325.30896681, 257.6674228, 394.61665765, 269.16081108],
    ),
]


@pytest.mark.parametrize("n", [1, 9])
@pytest.mark.parametrize("camera, box", NO_SIZE)
def test_ok_means_a_distance_for_the_method_asked(camera, box, n) -> None:
    size = estimate_distances(camera, [box] * n, ["car"] * n, method="size")
    assert str(size.status[0]) == "no_estimate" and np.isnan(size.distance_m[0])  # was "ok" with NaN
    for method in ("position", "fused"):  # these still measure the box, on the ground
        r = estimate_distances(camera, [box] * n, ["car"] * n, method=method)
        assert str(r.status[0]) == "ok" and np.isfinite(r.distance_m[0]) and r.distance_m[0] > 0


# boxes mostly in the image: corner -100..1400 px, size up to 700 px
corners = arrays(np.float64, st.tuples(st.integers(1, 12), st.just(2)), elements=st.floats(-100.0, 1400.0))
sizes = arrays(np.float64, st.tuples(st.just(12), st.just(2)), elements=st.floats(0.01, 700.0))


@settings(max_examples=100, deadline=None)
@given(
    corner=corners,
    size=sizes,
    cam_index=st.integers(0, len(CAMERAS) - 1),
    method=st.sampled_from(["position", "size", "fused"]),
    model=st.sampled_from(["exact", "paper"]),
)
def test_ok_and_touches_border_always_carry_a_positive_distance(
    corner, size, cam_index, method, model
) -> None:
    boxes = np.hstack([corner, corner + size[: len(corner)]])
    names = ["zebra", "person", "car"] * 4
    r = estimate_distances(
        CAMERAS[cam_index], boxes, names[: len(boxes)], method=method, position_model=model
    )
    measured = np.isin(r.status, ["ok", "touches_border"])
    assert np.all(np.isfinite(r.distance_m[measured]) & (r.distance_m[measured] > 0))


def test_upright_roll_must_be_a_number() -> None:
    with pytest.raises(TypeError, match="upright_roll_deg must be a number or None, got str '5'"):
        estimate_distances(CAM, [[600.0, 300.0, 680.0, 500.0]], ["person"], upright_roll_deg="5")  # type: ignore[arg-type]


# points of interest the lens has no ray for (sweep S5: they read "beyond_horizon")
NO_RAY = [
    # bottom centre (590, 629.5) lies 411 px from the centre of a 320 px image circle
    (
        Camera(Fisheye.from_fov("equidistant", 180.0, 640, 640), Pose(1.5, pitch_deg=20.0)),
        [560.0, 560.0, 620.0, 630.0],
    ),
    # k1 = -0.4 folds at 42.4 deg off axis (Pinhole.max_theta): row 1999.5 is past it
    (
        Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480, k1=-0.4), Pose(1.5)),
        [300.0, 300.0, 340.0, 2000.0],
    ),
]


@pytest.mark.parametrize("n", [1, 9])
@pytest.mark.parametrize("camera, box", NO_RAY)
def test_a_point_of_interest_without_a_ray_is_no_estimate(camera, box, n) -> None:
    for method in ("position", "size", "fused"):
        r = estimate_distances(camera, [box] * n, ["car"] * n, method=method)
        assert str(r.status[0]) == "no_estimate", method  # not above the horizon: below it, unseen
        assert all(np.isnan(getattr(r, k)[0]) for k in ROW_KEYS if k not in ("status", "in_range"))
