"""Pixel-error analysis (eq. 14-15), effective range, POI error (eq. 12)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from camrange.camera import Camera, FovLinear, Pinhole, Pose
from camrange.distance import (
    camera_effective_range_m,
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


# -- rolled, yawed and steep cameras: the limits and the table measure the same line -----------

# the sweep's cameras (sweep 3): 640x480 pinhole with a 60 deg horizontal FOV (fx = 320 / tan 30 deg)
# at 1.5 m, pitched 3 deg down
SWEEP_PIN = Pinhole(
    320.0 / math.tan(math.radians(30.0)), 320.0 / math.tan(math.radians(30.0)), 319.5, 239.5, 640, 480
)


def _sweep_camera(roll_deg: float = 0.0, pitch_deg: float = 3.0, yaw_deg: float = 0.0) -> Camera:
    return Camera(SWEEP_PIN, Pose(1.5, pitch_deg=pitch_deg, roll_deg=roll_deg, yaw_deg=yaw_deg))


def _fisheye_180(roll_deg: float) -> Camera:
    from camrange.camera import Fisheye

    # the sweep's fe10.json: equidistant 180 deg fisheye, 800x800, f = 400 px / (pi / 2)
    f = 400.0 / (math.pi / 2)
    lens = Fisheye("equidistant", f, f, 399.5, 399.5, 800, 800, fov_deg=180.0)
    return Camera(lens, Pose(1.5, roll_deg=roll_deg))


def _equirect(roll_deg: float) -> Camera:
    from camrange.camera import Equirectangular

    return Camera(Equirectangular(1024, 512), Pose(1.5, roll_deg=roll_deg))


AGREEMENT_CAMERAS = {
    "roll 20": _sweep_camera(20.0),
    "roll 30": _sweep_camera(30.0),
    "roll 45": _sweep_camera(45.0),
    "roll 60": _sweep_camera(60.0),
    "roll 90": _sweep_camera(90.0),
    "roll -90": _sweep_camera(-90.0),
    "yaw 30, roll 30": _sweep_camera(30.0, yaw_deg=30.0),
    "yaw 180": _sweep_camera(yaw_deg=180.0),
    "pitch 80": Camera(Pinhole(300.0, 300.0, 319.5, 239.5, 640, 480), Pose(2.0, pitch_deg=80.0)),
    "fisheye roll 10": _fisheye_180(10.0),
    "equirect roll 30": _equirect(30.0),
}


@pytest.mark.parametrize("name", list(AGREEMENT_CAMERAS))
def test_range_limits_agree_with_the_pixel_shift_error(name) -> None:
    """Sweep 3: roll30.json claimed 3.53-45.7 m at 5 % while its own table gave 30.9 % at 3.53 m.

    Inside [near, far] the table's error (:func:`pixel_shift_error_m`) stays within the
    tolerance; a limit not at the edge of the view is where it reaches the tolerance.
    """
    cam = AGREEMENT_CAMERAS[name]
    near, far = effective_range_m(cam, 5.0, 1.0)
    assert 0.0 < near < far < 1e3
    d = np.geomspace(near, far, 200)
    rel = np.abs(pixel_shift_error_m(cam, d, 1.0)) / d
    assert np.all(rel <= 0.05 * (1 + 1e-6)), rel.max()
    # beyond either limit the error is too large, or the ground is out of view (NaN); a limit
    # inside the view is where the error reaches the tolerance
    for limit, outside in ((far, far * 1.01), (near, near * 0.99)):
        beyond = float(pixel_shift_error_m(cam, outside, 1.0))
        if math.isnan(beyond):
            continue
        assert abs(beyond) / outside > 0.05
        assert abs(float(pixel_shift_error_m(cam, limit, 1.0))) / limit == pytest.approx(0.05, rel=1e-6)
    if name != "pitch 80":  # whose far limit is the top row
        assert abs(float(pixel_shift_error_m(cam, far, 1.0))) / far == pytest.approx(0.05, rel=1e-6)


def test_rolled_pinhole_range_is_the_unrolled_ones_along_the_turned_line() -> None:
    """A roll turns the ground line straight ahead with the image: the error along it does not change.

    Square pixels: the roll is a rotation of the image about the principal point, so the
    far limit is the level camera's; only where the line leaves the image (the near limit)
    moves. Closed forms: a ground point straight ahead seen ``theta`` below the horizon is
    ``s = f tan(theta - pitch)`` from the principal point along the line, and lies at
    ``h / tan(theta)``: the line leaves through the bottom row centre (s = 479 - 239.5) when
    not rolled, through a side (s = 320 px = f tan 30 deg) when rolled 90 deg.
    """
    level_near, level_far = effective_range_m(_sweep_camera(0.0), 5.0, 1.0)
    assert level_near == pytest.approx(
        1.5 / math.tan(math.radians(3.0) + math.atan(239.5 / SWEEP_PIN.fy)), rel=1e-9
    )
    for roll in (20.0, 30.0, 45.0, 60.0, 90.0, -90.0):
        near, far = effective_range_m(_sweep_camera(roll), 5.0, 1.0)
        assert far == pytest.approx(level_far, rel=1e-9), roll
    near, far = effective_range_m(_sweep_camera(90.0), 5.0, 1.0)  # sweep 3: 31.186 m (near) to 28.622 m (far)
    assert near == pytest.approx(1.5 / math.tan(math.radians(3.0 + 30.0)), rel=1e-9)  # 2.310 m
    assert near < far


def test_yawed_camera_measures_along_its_heading() -> None:
    # the ground straight ahead of a yawed camera is along its heading, not the ground's y axis:
    # a yaw turns the whole scene, so the table and the limits are those of the camera at yaw 0
    ahead = _sweep_camera(0.0)
    d = np.array([2.5, 5.0, 10.0, 20.0, 40.0])
    for yaw in (30.0, 180.0, -135.0):
        turned = _sweep_camera(yaw_deg=yaw)
        np.testing.assert_allclose(pixel_shift_error_m(turned, d), pixel_shift_error_m(ahead, d), rtol=1e-9)
        np.testing.assert_allclose(effective_range_m(turned), effective_range_m(ahead), rtol=1e-9)


def test_steep_camera_near_limit_is_ahead_of_the_camera() -> None:
    # pitched 80 deg, the principal column's bottom rows see the ground behind the camera: the
    # near limit was 1.09 m behind it for any tolerance; now it is where the error of the ground
    # ahead reaches the tolerance near the nadir (one row there moves the point by h / f)
    cam = Camera(Pinhole(300.0, 300.0, 319.5, 239.5, 640, 480), Pose(2.0, pitch_deg=80.0))
    nears = []
    for tol_pct in (2.0, 5.0, 20.0):
        near, _ = effective_range_m(cam, tol_pct, 1.0)
        assert float(pixel_shift_error_m(cam, near, 1.0)) / near == pytest.approx(tol_pct / 100, rel=1e-6)
        nears.append(near)
    assert nears[0] > nears[1] > nears[2] > 0.0
    assert nears[1] == pytest.approx(2.0 / 300.0 / 0.05, rel=0.02)  # h / f / tol near the nadir


def test_camera_effective_range_exact_edges_of_a_rolled_camera_start_where_the_line_leaves_the_image():
    from camrange.camera import PoseUncertainty
    from camrange.distance import camera_effective_range_m

    exact = Camera(
        SWEEP_PIN, Pose(1.5, pitch_deg=3.0, roll_deg=90.0), uncertainty=PoseUncertainty(box_px=0.0)
    )
    near, far = camera_effective_range_m(exact, 5.0)
    assert near == pytest.approx(1.5 / math.tan(math.radians(33.0)), rel=1e-9) and far == math.inf


def test_principal_point_outside_the_image_keeps_the_principal_column() -> None:
    # a crop (cx up to a width outside the image, as camera files allow): the ground straight
    # ahead is imaged on the principal column, outside the crop; it is still measured there, as
    # before. Level pinhole: the relative error of a row shift does not depend on the column.
    inside = Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(1.5))
    for cx in (-640.5, -0.5, 639.5, 700.0, 1279.5):
        crop = Camera(Pinhole(500.0, 500.0, cx, 239.5, 640, 480), Pose(1.5))
        np.testing.assert_allclose(effective_range_m(crop), effective_range_m(inside), rtol=1e-9)


def test_telephoto_camera_is_found_in_view() -> None:
    # f = 1e6 px: 0.027 deg of vertical FOV, narrower than the scan's steps; the near limit is
    # the bottom row centre, h / tan(pitch + atan((479 - cy) / f))
    cam = Camera(Pinhole(1e6, 1e6, 319.5, 239.5, 640, 480), Pose(1.5, pitch_deg=5.0))
    near, far = effective_range_m(cam, 5.0, 1.0)
    assert near == pytest.approx(1.5 / math.tan(math.radians(5.0) + math.atan(239.5 / 1e6)), rel=1e-9)
    assert near < far


@pytest.mark.parametrize("name", [n for n in AGREEMENT_CAMERAS if "roll" in n])
def test_blind_area_of_a_rolled_camera_is_the_nearest_ground_straight_ahead(name) -> None:
    """A rolled camera's blind area is measured on the line ahead, as the near limit is.

    It was the ground seen at the principal column of the last row, which a roll moves off
    the heading: 2.24 m for the sweep's camera rolled 20 deg whose line ahead leaves the
    image at 1.99 m (the near limit of a camera whose box edges are exact).
    """
    cam = AGREEMENT_CAMERAS[name]
    exact = Camera(cam.model, cam.pose, dataclasses.replace(cam.uncertainty, box_px=0.0))
    near, _ = camera_effective_range_m(exact, 5.0)
    assert cam.blind_area_m() == pytest.approx(near, rel=1e-12)


def test_blind_area_of_a_camera_rolled_90_deg_closed_form() -> None:
    # rolled 90 deg, the line ahead leaves through a side, 320 px = f tan 30 deg from the centre:
    # seen 3 + 30 deg below the horizon (as the near limit above)
    assert _sweep_camera(90.0).blind_area_m() == pytest.approx(1.5 / math.tan(math.radians(33.0)), rel=1e-9)
    # a roll too small to move the line's exit from the bottom row gives the level figure
    level = _sweep_camera(0.0).blind_area_m()
    assert _sweep_camera(1e-9).blind_area_m() == pytest.approx(level, rel=1e-9)


LEVEL = Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(1.5))


@pytest.mark.parametrize(
    "call, error, match",
    [
        (
            lambda: pixel_shift_error_m(LEVEL, 10.0, 0.0),
            ValueError,
            "pixel_error_px must be a positive number",
        ),
        (lambda: pixel_shift_error_m(LEVEL, 10.0, -1.0), ValueError, "pixel_error_px"),
        (lambda: pixel_shift_error_m(LEVEL, 10.0, math.nan), ValueError, "pixel_error_px"),
        (lambda: poi_error_fraction(1.42, -1.0), ValueError, "distance_m must be > 0"),
        (lambda: poi_error_fraction(1.42, 0.0), ValueError, "distance_m"),
        (lambda: poi_error_fraction(-1.42, 2.5), ValueError, "width_m"),
        (lambda: paper_pixel_error_m(1.2, 53.07, 0, [0]), ValueError, "rows must be a positive whole number"),
        (lambda: paper_pixel_error_m(1.2, 53.07, 416.5, [0]), ValueError, "rows"),
        (lambda: paper_pixel_error_m(0.0, 53.07, 416, [0]), ValueError, "height_m"),
        (lambda: paper_pixel_error_m(1.2, 180.0, 416, [0]), ValueError, "vertical_fov_deg"),
        (
            lambda: effective_range_m(LEVEL, True),
            TypeError,
            "max_error_pct must be a positive number, got bool",
        ),
        (lambda: effective_range_m(LEVEL, "5"), TypeError, "max_error_pct .* got str '5'"),
        (lambda: camera_effective_range_m(LEVEL, "5"), TypeError, "max_error_pct .* got str '5'"),
        (lambda: camera_effective_range_m(LEVEL, 0.0), ValueError, "max_error_pct"),
        (lambda: effective_range_m(LEVEL, 5.0, "1"), TypeError, "pixel_error_px"),
    ],
)
def test_bad_arguments_are_refused_naming_the_parameter(call, error, match) -> None:
    with pytest.raises(error, match=match):
        call()


def test_nan_input_distances_stay_nan() -> None:
    """eq. 12 with the paper's long fence (w = 1.42 m at 2.5 m: 0.0395); NaN stays NaN."""
    out = poi_error_fraction(1.42, [2.5, math.nan])
    assert round(float(out[0]), 4) == 0.0395 and math.isnan(out[1])


def test_a_0d_array_and_a_whole_float_are_numbers_as_given():
    # sweep S4: np.array(5.0) (a numpy reduction's result) was a TypeError, 416.0 rows a ValueError
    assert effective_range_m(LEVEL, np.array(5.0)) == effective_range_m(LEVEL, 5.0)
    np.testing.assert_array_equal(
        paper_pixel_error_m(1.2, 53.07, 416.0, [0, 155]), paper_pixel_error_m(1.2, 53.07, 416, [0, 155])
    )
    # sweep S5: rows and pitch_deg as 0-d arrays or float32 were refused; a str or bool is a type error
    for rows, pitch in ((np.array(416), np.array(0.0)), (np.float32(416.0), 0.0)):
        np.testing.assert_array_equal(
            paper_pixel_error_m(1.2, 53.07, rows, [0, 155], pitch_deg=pitch),
            paper_pixel_error_m(1.2, 53.07, 416, [0, 155]),
        )
    for bad in ("416", True):
        with pytest.raises(TypeError, match="rows must be a positive whole number"):
            paper_pixel_error_m(1.2, 53.07, bad, [0])
