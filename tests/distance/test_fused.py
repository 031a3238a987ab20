"""Fusion: inverse-variance weights, Birge scaling, outlier guard, fall-backs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from camrange.camera import Camera, Pinhole, Pose, PoseUncertainty
from camrange.camera.pose import GROUND_SLOPE_DEG
from camrange.distance import DISTANCE_METHODS, estimate_distances, fuse
from camrange.distance.estimate import fuse_at_estimate

PIN = Pinhole(700.0, 700.0, 639.5, 359.5, 1280, 720)


def test_fuse_closed_forms() -> None:
    a = np.array
    # consistent (chi = 0.5): plain inverse-variance mean of 10 +- 1 and 11 +- 2
    d, s = fuse(a([10.0]), a([1.0]), a([11.0]), a([2.0]))
    assert d[0] == pytest.approx((10 / 1 + 11 / 4) / (1 + 1 / 4))
    assert s[0] == pytest.approx(1 / math.sqrt(1.25))
    # mild tension (chi = 2 / sqrt(2)): sigma scaled by chi
    d, s = fuse(a([10.0]), a([1.0]), a([12.0]), a([1.0]))
    assert d[0] == pytest.approx(11.0) and s[0] == pytest.approx(math.sqrt(0.5) * math.sqrt(2))
    # outlier (chi = 10 / sqrt(1 + 4) > 3): the surer one, sigma hypot(1, 10 / 2)
    d, s = fuse(a([10.0]), a([1.0]), a([20.0]), a([2.0]))
    assert d[0] == 10.0 and s[0] == pytest.approx(math.hypot(1.0, 5.0))
    # one missing, or infinitely uncertain
    d, s = fuse(a([np.nan, 10.0]), a([np.nan, np.inf]), a([20.0, 12.0]), a([2.0, 3.0]))
    np.testing.assert_allclose(d, [20.0, 12.0])
    np.testing.assert_allclose(s, [2.0, 3.0])


def test_fused_leans_on_position_near_and_size_far() -> None:
    cam = Camera(PIN, Pose(1.6), PoseUncertainty(height_m=0.02, pitch_deg=0.5, box_px=1.0))
    rows = []
    for d in (3.2, 60.0):
        v_b = PIN.cy + PIN.fy * 1.6 / d
        v_t = PIN.cy - PIN.fy * (1.68 - 1.6) / d
        rows.append([639.5 - 10, v_t + 0.5, 639.5 + 10, v_b + 0.5])
    r = estimate_distances(cam, rows, ["person", "person"])
    assert r.sigma_position_m[0] < r.sigma_size_m[0]
    assert r.sigma_position_m[1] > r.sigma_size_m[1]
    np.testing.assert_allclose(r.distance_m, [3.2, 60.0], rtol=1e-6)
    assert np.all(r.sigma_m <= np.minimum(r.sigma_position_m, r.sigma_size_m) + 1e-12)


def test_position_sigma_closed_form_level_pinhole() -> None:
    # D = h f / dv: box edge term (D(v-1) - D(v+1)) / 2, height term D sh / h, pitch by finite difference
    h, d = 1.6, 20.0
    unc = PoseUncertainty(height_m=0.05, pitch_deg=0.0, box_px=1.0)
    cam = Camera(PIN, Pose(h), unc)
    dv = PIN.fy * h / d
    box = [639.5 - 10 + 0.5, PIN.cy + dv - 40, 639.5 + 10 + 0.5, PIN.cy + dv + 0.5]
    r = estimate_distances(cam, [box], ["person"], method="position")
    s_v = (h * PIN.fy / (dv - 1) - h * PIN.fy / (dv + 1)) / 2
    # plus the ground-slope term D^2 tan(s) / h (pitch sigma 0 here)
    s_g = d * d * math.tan(math.radians(GROUND_SLOPE_DEG)) / h
    assert r.sigma_position_m[0] == pytest.approx(math.sqrt(s_v**2 + s_g**2 + (d * 0.05 / h) ** 2), rel=1e-9)


def test_methods_mapping_and_fallbacks() -> None:
    assert tuple(DISTANCE_METHODS) == ("position", "size", "fused")
    cam = Camera(PIN, Pose(1.6))
    above = [600.0, 100.0, 680.0, 300.0]  # bottom above the horizon (cy = 359.5)
    r = estimate_distances(cam, [above, above], ["person", "zebra"])
    assert list(r.status) == ["beyond_horizon", "beyond_horizon"]
    assert r.distance_m[0] == pytest.approx(r.distance_size_m[0]) and np.isnan(r.distance_position_m[0])
    assert np.isnan(r.distance_m[1])
    rp = estimate_distances(cam, [above], ["person"], method="position")
    assert np.isnan(rp.distance_m[0]) and not rp.in_range[0]
    below = [600.0, 300.0, 680.0, 500.0]
    r = estimate_distances(cam, [below], ["zebra"])
    assert r.distance_m[0] == pytest.approx(r.distance_position_m[0])


def test_fuse_at_estimate_is_a_fixed_point() -> None:
    # position too short (20 m, sigma 2 m at 20 m) vs size 30 +- 3 m: at the fused D* the
    # position sigma is 2 (D*/20)^2 and the size sigma 3 D*/30, and D* reproduces itself
    a = np.array
    d_p, s_p, d_s, s_s = a([20.0]), a([2.0]), a([30.0]), a([3.0])
    plain, _ = fuse(d_p, s_p, d_s, s_s)
    d, s = fuse_at_estimate(d_p, s_p, d_s, s_s, iterations=60)
    again, _ = fuse(d_p, s_p * (d / 20) ** 2, d_s, s_s * d / 30)
    assert d[0] == pytest.approx(again[0], rel=1e-9)
    assert plain[0] < d[0] < 30.0  # leans further towards size than the plain mean
    d3, _ = fuse_at_estimate(d_p, s_p, d_s, s_s)
    assert d3[0] == pytest.approx(d[0], rel=1e-3)  # three iterations are enough
    # missing estimates pass through
    d, s = fuse_at_estimate(a([np.nan]), a([np.nan]), a([30.0]), a([3.0]))
    assert d[0] == 30.0 and s[0] == 3.0


def test_distorted_pinhole_pixel_sigma_matches_finite_difference() -> None:
    model = Pinhole(700.0, 700.0, 639.5, 359.5, 1280, 720, k1=-0.3, k2=0.1)
    cam = Camera(model, Pose(1.6, pitch_deg=3.0), PoseUncertainty(0.0, 0.0, 1.0, ground_slope_deg=0.0))
    boxes = np.array([[100, 300, 200, 600], [600, 380, 700, 500], [1100, 400, 1270, 710]], float)
    r = estimate_distances(cam, boxes, ["car"] * 3, method="position")
    uv = np.stack([(boxes[:, 0] + boxes[:, 2]) / 2 - 0.5, boxes[:, 3] - 0.5], -1)

    def ground(p):
        return np.hypot(*cam.ground_point(p).T)

    np.testing.assert_allclose(r.distance_m, ground(uv), rtol=1e-9)
    up = np.array([0.0, 1.0])
    np.testing.assert_allclose(r.sigma_m, (ground(uv - up) - ground(uv + up)) / 2, rtol=1e-4)


def test_flat_ground_camera_trusts_position_more_far_away() -> None:
    """ground_slope_deg = 0 (known-flat ground) removes the D^2 ground term from the position sigma."""
    box = np.array([[600.0, 370.0, 660.0, 400.0]])  # bottom 40 px below the horizon: 28 m
    road = estimate_distances(Camera(PIN, Pose(1.6)), box, ["car"], method="position")
    flat = estimate_distances(
        Camera(PIN, Pose(1.6), PoseUncertainty(ground_slope_deg=0.0)), box, ["car"], method="position"
    )
    d = road.distance_m[0]
    assert flat.distance_m[0] == pytest.approx(d)
    s_g = d * d * math.tan(math.radians(GROUND_SLOPE_DEG)) / 1.6
    assert road.sigma_m[0] ** 2 - flat.sigma_m[0] ** 2 == pytest.approx(s_g**2, rel=1e-6)


def test_a_zero_sigma_wins_outright() -> None:
    """The limit of the inverse-variance weights as one sigma goes to 0 (module docs of estimate)."""
    a = np.array
    # exact size estimate, position 10 +- 1 (chi = 2 <= 3): the size estimate, sigma 0 * chi = 0
    d, s = fuse(a([10.0]), a([1.0]), a([12.0]), a([0.0]))
    assert d[0] == 12.0 and s[0] == 0.0
    # a sigma whose 1/s^2 overflows: the same, not (nan, nan); sigma 1e-300 * chi (chi = 2)
    d, s = fuse(a([10.0]), a([1.0]), a([12.0]), a([1e-300]))
    assert d[0] == 12.0 and s[0] == pytest.approx(2e-300)
    # exact position, size 12 +- 0.5 (chi = 4 > 3, outlier guard at s_min = 0): position, sigma 2 / 2
    d, s = fuse(a([10.0]), a([0.0]), a([12.0]), a([0.5]))
    assert d[0] == 10.0 and s[0] == 1.0
    # exact position, nothing else (size missing or infinitely uncertain): position, sigma 0
    d, s = fuse(a([10.0, 10.0]), a([0.0, 0.0]), a([np.nan, 12.0]), a([np.nan, np.inf]))
    np.testing.assert_array_equal(d, [10.0, 10.0])
    np.testing.assert_array_equal(s, [0.0, 0.0])
    # both exact: their mean, with a sigma covering both (0 when they agree)
    d, s = fuse(a([10.0, 11.0]), a([0.0, 0.0]), a([12.0, 11.0]), a([0.0, 0.0]))
    np.testing.assert_array_equal(d, [11.0, 11.0])
    np.testing.assert_array_equal(s, [1.0, 0.0])
    # the fixed-point fusion agrees
    d, s = fuse_at_estimate(a([10.0, 10.0]), a([1.0, 1.0]), a([12.0, 12.0]), a([0.0, 1e-300]))
    np.testing.assert_array_equal(d, [12.0, 12.0])
    assert s[0] == 0.0 and 0.0 < s[1] < 1e-299


@pytest.mark.parametrize("n", [1, 9])  # the scalar few-box engine, and the vectorised one
def test_zero_sigma_through_the_engine(n) -> None:
    """A class prior with sd 0 and exact box edges: the size estimate is exact and is the answer.

    Size reference, eq. 11 of the navigation-aid paper on a level pinhole: D = f H / h_px =
    500 * 1.7 / 85 = 10.0 m (the box centre is 0.5 px off the principal column: 1e-6 rel).
    Position: 1.5 m * 500 / 50 px = 15.0 m (bottom edge 50 px below cy).
    """
    p0 = Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480)
    box = [[300.5, 205.0, 340.5, 290.0]] * n
    cam = Camera(p0, Pose(1.5), PoseUncertainty(box_px=0.0), {"pole": (1.7, 0.0)})
    r = estimate_distances(cam, box, ["pole"] * n)
    assert r.sigma_size_m[0] == 0.0 and r.sigma_position_m[0] > 0
    assert r.distance_m[0] == pytest.approx(10.0, rel=1e-5) and r.sigma_m[0] == 0.0
    assert r.distance_m[0] == r.distance_size_m[0] and str(r.status[0]) == "ok"
    # every uncertainty 0: the position estimate is exact; with an unknown class it is the answer
    exact = Camera(p0, Pose(1.5), PoseUncertainty(0.0, 0.0, 0.0, 0.0), {"pole": (1.7, 0.0)})
    r = estimate_distances(exact, box, ["thing"] * n)
    assert r.distance_m[0] == pytest.approx(15.0, rel=1e-5) and r.sigma_m[0] == 0.0
    # both exact and 5 m apart: their mean, sigma half the gap
    r = estimate_distances(exact, box, ["pole"] * n)
    assert r.distance_m[0] == pytest.approx(12.5, rel=1e-5)
    assert r.sigma_m[0] == pytest.approx(2.5, rel=1e-5)
