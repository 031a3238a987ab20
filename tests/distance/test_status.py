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
