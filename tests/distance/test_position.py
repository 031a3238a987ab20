"""Ground-plane models against closed forms (method.md part A, eq. 4-10)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from camrange.camera import Camera, Fisheye, FovLinear, Pinhole, Pose, field_of_view_deg
from camrange.distance import estimate_distances, ground_points

PIN = Pinhole(700.0, 700.0, 639.5, 359.5, 1280, 720)


def _box_with_bottom(u: float, v: float, half_w: float = 10.0, height: float = 40.0) -> list[float]:
    """A box whose bottom-centre POI is pixel-centre (u, v) (box edges = centre + 0.5)."""
    return [u + 0.5 - half_w, v + 0.5 - height, u + 0.5 + half_w, v + 0.5]


@pytest.mark.parametrize("h, d", [(1.2, 3.0), (1.65, 12.0), (2.0, 40.0)])
def test_level_pinhole_row_closed_form(h: float, d: float) -> None:
    # a level pinhole camera at h sees the ground at D on row v = cy + fy * h / D
    cam = Camera(PIN, Pose(h))
    v = PIN.cy + PIN.fy * h / d
    r = estimate_distances(cam, [_box_with_bottom(PIN.cx, v)], ["car"], method="position")
    assert r.distance_m[0] == pytest.approx(d, rel=1e-9)
    assert r.forward_m[0] == pytest.approx(d, rel=1e-9)
    assert r.lateral_m[0] == pytest.approx(0.0, abs=1e-9)
    assert str(r.status[0]) == "ok"


def test_paper_model_is_eq4_eq5_for_fov_linear() -> None:
    # eq. 4-5 literally: y = h tan(beta + 2 alpha (n-1-v)/(n-1)), x = y tan(gamma (2u-m+1)/(m-1))
    cam_model = FovLinear(49.61, 53.07, 416, 416)
    h, pitch = 1.2, 7.0
    cam = Camera(cam_model, Pose(h, pitch_deg=pitch))
    alpha, gamma = math.radians(53.07 / 2), math.radians(49.61 / 2)
    beta = math.pi / 2 - alpha - math.radians(pitch)  # eq. 7
    u, v = np.array([30.0, 207.5, 400.0]), np.array([400.0, 300.0, 250.0])
    y = h * np.tan(beta + 2 * alpha * (415 - v) / 415)
    x = y * np.tan(gamma * (2 * u - 416 + 1) / 415)
    got = ground_points(cam, np.stack([u, v], -1), "paper")
    np.testing.assert_allclose(got, np.stack([x, y], -1), rtol=1e-12)
    # the exact model agrees on the centre column, where FovLinear's ray is in the pitch plane
    exact = ground_points(cam, np.array([207.5, 300.0]), "exact")
    np.testing.assert_allclose(exact, got[1], rtol=1e-12, atol=1e-12)


def test_paper_and_exact_agree_for_equidistant_fisheye_centre_column() -> None:
    # f-theta lens: angle = (v - cy) / f exactly, which is the paper's FOV-linear assumption
    fish = Fisheye.from_fov("equidistant", 120.0, 800, 800)
    cam = Camera(fish, Pose(1.5, pitch_deg=10.0))
    rows = np.linspace(420.0, 790.0, 25)
    uv = np.stack([np.full_like(rows, fish.cx), rows], -1)
    np.testing.assert_allclose(
        ground_points(cam, uv, "paper"), ground_points(cam, uv, "exact"), rtol=1e-9, atol=1e-9
    )


def test_paper_and_exact_differ_as_predicted_for_pinhole() -> None:
    # level pinhole: exact D = h fy / (v - cy); the paper's reading uses the angle
    # (v - cy) * vfov / n with vfov = 2 atan(n / (2 fy)) (edges at -0.5, n - 0.5), D = h / tan(angle)
    h = 1.65
    cam = Camera(PIN, Pose(h))
    rows = np.array([380.0, 450.0, 600.0, 719.0])
    uv = np.stack([np.full_like(rows, PIN.cx), rows], -1)
    vfov = 2 * math.atan(PIN.height / (2 * PIN.fy))
    assert math.degrees(vfov) == pytest.approx(field_of_view_deg(PIN)[1], rel=1e-12)
    predicted_paper = h / np.tan((rows - PIN.cy) * vfov / PIN.height)
    predicted_exact = h * PIN.fy / (rows - PIN.cy)
    np.testing.assert_allclose(ground_points(cam, uv, "paper")[:, 1], predicted_paper, rtol=1e-12)
    np.testing.assert_allclose(ground_points(cam, uv, "exact")[:, 1], predicted_exact, rtol=1e-12)
    # the secant angle is smaller than atan near the axis: the paper's reading over-estimates there
    assert predicted_paper[0] > predicted_exact[0]
    assert not np.allclose(predicted_paper, predicted_exact, rtol=1e-3)


def test_undistortion_is_used_by_exact_model() -> None:
    dist = Pinhole(700.0, 700.0, 639.5, 359.5, 1280, 720, k1=-0.3, k2=0.1)
    cam = Camera(dist, Pose(1.6, pitch_deg=4.0))
    ground = np.array([[3.0, 8.0, 0.0], [-2.0, 5.0, 0.0]])
    rel = ground - np.array([0.0, 0.0, 1.6])
    uv = dist.project(rel @ cam.pose.rotation)
    np.testing.assert_allclose(ground_points(cam, uv, "exact"), ground[:, :2], rtol=1e-8)


@settings(max_examples=60, deadline=None)
@given(
    lateral=st.floats(-8.0, 8.0),
    forward=st.floats(2.0, 60.0),
    pitch=st.floats(-3.0, 15.0),
    roll=st.floats(-5.0, 5.0),
    height=st.floats(0.5, 3.0),
)
def test_exact_round_trip_ground_point(lateral, forward, pitch, roll, height) -> None:
    cam = Camera(PIN, Pose(height, pitch_deg=pitch, roll_deg=roll))
    p = np.array([lateral, forward, -height]) @ cam.pose.rotation
    uv = PIN.project(p)
    if not (0 <= uv[0] < PIN.width and 0 <= uv[1] < PIN.height - 0.5):  # the box's bottom edge in the image
        return
    # a point-like box: nothing in it that a roll could turn (distance.tilt)
    box = _box_with_bottom(uv[0], uv[1], half_w=1e-6, height=1e-6)
    r = estimate_distances(cam, [box], ["car"], method="position")
    assert r.distance_position_m[0] == pytest.approx(math.hypot(lateral, forward), rel=1e-7)
    assert r.lateral_m[0] == pytest.approx(lateral, abs=1e-6 * forward)
    assert r.bearing_deg[0] == pytest.approx(math.degrees(math.atan2(lateral, forward)), abs=1e-6)


def test_nearest_corner_poi() -> None:
    cam = Camera(PIN, Pose(1.65))
    v = PIN.cy + PIN.fy * 1.65 / 10.0
    right = [PIN.cx + 100.5, v + 0.5 - 60, PIN.cx + 300.5, v + 0.5]  # box right of centre
    straddle = [PIN.cx - 99.5, v + 0.5 - 60, PIN.cx + 200.5, v + 0.5]
    r = estimate_distances(cam, [right, straddle], ["car", "car"], method="position", poi="nearest_corner")
    # right box: its left bottom corner, 100 px right of the axis at depth 10 m
    assert r.lateral_m[0] == pytest.approx(10.0 * 100 / PIN.fx)
    # straddling box: the point straight ahead
    assert r.lateral_m[1] == pytest.approx(0.0, abs=1e-9)
    assert r.distance_m[1] == pytest.approx(10.0)
    centre = estimate_distances(cam, [right], ["car"], method="position")
    assert centre.distance_m[0] > r.distance_m[0]
