"""Pixel-error analysis (eq. 14-15), effective range, POI error (eq. 12)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from camrange.camera import Camera, FovLinear, Pinhole, Pose
from camrange.distance import (
    effective_range_m,
    paper_pixel_error_m,
    pixel_shift_error_m,
    poi_error_fraction,
)

PAPER_CAM = Camera(FovLinear(49.61, 53.07, 416, 416), Pose(1.2))  # method.md part A


def test_eq14_eq15_as_printed() -> None:
    # the paper's eq. 14 (0.013 m at the 2.4 m blind edge) and eq. 15 (0.196 m at "y = 155")
    got = paper_pixel_error_m(1.2, 53.07, 416, [0, 155])
    assert got[0] == pytest.approx(0.013, abs=5e-4)
    assert got[1] == pytest.approx(0.196, abs=5e-4)


def test_pixel_shift_on_the_paper_camera() -> None:
    # same camera, FovLinear's n - 1 convention of eq. 4: h tan(beta + (k+1) 2a/415) - h tan(beta + k 2a/415)
    h, a = 1.2, math.radians(53.07 / 2)
    beta = math.pi / 2 - a
    y = [h * math.tan(beta + 2 * a * k / 415) for k in (0, 1, 155, 156)]
    assert PAPER_CAM.blind_area_m() == pytest.approx(y[0]) and y[0] == pytest.approx(2.4, abs=0.01)
    err = pixel_shift_error_m(PAPER_CAM, np.array([y[0], y[2]]))
    np.testing.assert_allclose(err, [y[1] - y[0], y[3] - y[2]], rtol=1e-9)
    assert err[0] == pytest.approx(0.013, abs=5e-4)  # 0.0135
    assert err[1] == pytest.approx(0.200, abs=5e-4)  # the paper's 0.196 used 2a/416
    assert np.isnan(pixel_shift_error_m(PAPER_CAM, 1.0))  # nearer than the blind area: not in view


def test_effective_range_closed_form_level_pinhole() -> None:
    # level pinhole: D = h f / d; shifting d by e gives rel = e / (d - e) = tol  =>
    # far = h f tol / (e (1 + tol)); near = blind area = h f / (n - 1 - cy)
    pin = Pinhole(700.0, 700.0, 639.5, 359.5, 1280, 720)
    h = 1.6
    cam = Camera(pin, Pose(h))
    for tol_pct, e in ((5.0, 1.0), (2.0, 2.0), (10.0, 0.5)):
        tol = tol_pct / 100
        near, far = effective_range_m(cam, tol_pct, e)
        assert far == pytest.approx(h * pin.fy * tol / (e * (1 + tol)), rel=1e-6)
        assert near == pytest.approx(h * pin.fy / (719 - pin.cy), rel=1e-9)


def test_effective_range_paper_camera() -> None:
    near, far = effective_range_m(PAPER_CAM, 5.0, 2.5)
    assert near == pytest.approx(2.403, abs=1e-3)  # the paper's blind area, 2.4 m
    assert 9.5 < far < 11.0  # the paper: 2-3 px shifts give 4-6 % at 10 m -> effective range to 10 m
    err = pixel_shift_error_m(PAPER_CAM, far, 2.5)
    assert float(err) / far == pytest.approx(0.05, rel=1e-6)
    # more tolerance -> farther; tighter -> nearer
    assert effective_range_m(PAPER_CAM, 10.0, 2.5)[1] > far > effective_range_m(PAPER_CAM, 2.0, 2.5)[1]


def test_effective_range_steep_camera_has_near_limit_beyond_blind_area() -> None:
    # a camera looking almost straight down: near the nadir the relative error grows again (D < h)
    pin = Pinhole(300.0, 300.0, 319.5, 239.5, 640, 480)
    cam = Camera(pin, Pose(2.0, pitch_deg=45.0))  # bottom row 83.7 deg down: 0.22 m
    near, far = effective_range_m(cam, 1.0, 1.0)
    assert near > cam.blind_area_m()
    assert far > near


def test_effective_range_no_ground() -> None:
    up = Camera(Pinhole(300.0, 300.0, 319.5, 239.5, 640, 480), Pose(2.0, pitch_deg=-60.0))
    assert all(math.isnan(x) for x in effective_range_m(up))
    with pytest.raises(ValueError, match="max_error_pct"):
        effective_range_m(PAPER_CAM, 0.0)
    with pytest.raises(ValueError, match="pixel_error_px"):
        effective_range_m(PAPER_CAM, 5.0, -1.0)


def test_poi_error_eq12() -> None:
    # eq. 12: (sqrt((1.42/2)^2 + 2.5^2) - 2.5) / 2.5 = 4 % (the paper's long fence)
    assert float(poi_error_fraction(1.42, 2.5)) == pytest.approx(0.0395, abs=5e-5)
    np.testing.assert_allclose(
        poi_error_fraction([0.0, 1.42], [5.0, 10.0]), [0.0, (math.sqrt(0.71**2 + 100) - 10) / 10]
    )


def test_camera_effective_range_uses_the_cameras_box_error():
    """``in_range``'s limits: effective_range_m at camera.uncertainty.box_px; unbounded at 0 px."""
    from camrange.camera import Pinhole, PoseUncertainty
    from camrange.distance import camera_effective_range_m, estimate_distances

    lens = Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480)
    coarse = Camera(lens, Pose(1.5, pitch_deg=2.0), uncertainty=PoseUncertainty(box_px=2.5))
    assert camera_effective_range_m(coarse, 5.0) == effective_range_m(coarse, 5.0, 2.5)
    assert camera_effective_range_m(coarse, 5.0) != effective_range_m(coarse, 5.0, 1.0)
    exact = Camera(lens, Pose(1.5, pitch_deg=2.0), uncertainty=PoseUncertainty(box_px=0.0))
    near, far = camera_effective_range_m(exact, 5.0)
    assert near == pytest.approx(exact.blind_area_m()) and far == np.inf
    # a camera file with exact box edges used to make every estimate raise
    result = estimate_distances(exact, [[300.0, 205.0, 340.0, 290.0]], ["person"])
    assert np.isfinite(result.distance_m[0]) and bool(result.in_range[0])
