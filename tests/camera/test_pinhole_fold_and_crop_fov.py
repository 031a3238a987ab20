"""Brown-Conrady lenses past the fold of their radial curve, and the field of view of a crop.

Reference values are closed forms, written beside each: the radial distortion
``r_d = r (1 + k1 r^2 + k2 r^4 + k3 r^6)`` of ``r = tan(theta)`` (OpenCV's model)
folds back where ``d r_d / d r = 1 + 3 k1 r^2 + 5 k2 r^4 + 7 k3 r^6`` reaches 0;
a distortion-free pinhole sees column ``u`` at ``atan((u - cx) / fx)`` off axis.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from camrange.camera import Camera, Fisheye, Pinhole, Pose, field_of_view_deg
from camrange.camera.pinhole import fold_radius
from camrange.distance.effective_range import pixel_shift_error_m
from camrange.omni import to_equirect

#: k1 = -0.3 folds where 1 + 3 k1 r^2 = 0: r = 1 / sqrt(0.9), 46.5085 deg off axis
FOLDING = Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480, k1=-0.3)
FOLD_DEG = math.degrees(math.atan(1.0 / math.sqrt(0.9)))


def _ray(theta_deg: float, phi_deg: float = 0.0) -> np.ndarray:
    t, p = math.radians(theta_deg), math.radians(phi_deg)
    return np.array([math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t)])


def _first_fold_deg(k1: float, k2: float, k3: float) -> float:
    """The first off-axis angle (deg) where d r_d / d r <= 0, by sampling tan(theta) densely (inf: none)."""
    theta = np.linspace(0.0, math.radians(89.9), 2_000_001)
    s = np.tan(theta) ** 2
    bad = np.flatnonzero(1.0 + 3.0 * k1 * s + 5.0 * k2 * s**2 + 7.0 * k3 * s**3 <= 0.0)
    return math.degrees(theta[bad[0]]) if bad.size else math.inf


@pytest.mark.parametrize(
    ("k", "fold_r2"),
    [
        ((-0.3, 0.0, 0.0), 1.0 / 0.9),  # 1 - 0.9 s
        ((0.1, -0.05, 0.0), (0.3 + math.sqrt(0.09 + 1.0)) / 0.5),  # 1 + 0.3 s - 0.25 s^2
        ((0.0, 0.0, -1.0 / 7.0), 1.0),  # 1 - s^3
        # (1 - 1.25 s)(1 - 0.25 s): a k3 of 1e-50 cancelled the slope's stationary point away (Hypothesis)
        ((-0.5, 0.0625, 7.879070903742501e-51), 0.8),
        ((-0.5, 0.0625, 0.0), 0.8),
        ((0.1, 0.0, 0.0), math.inf),
        ((0.0, -1e-300, 0.0), math.inf),  # the fold at r = 1e75: within 1e-8 rad of 90 deg, not sought
        ((-0.26637, -0.038589, 0.23839), math.inf),  # OpenCV's left*.jpg lens: the slope stays above 0.7
    ],
)
def test_fold_radius_is_the_first_root_of_the_radial_slope(k, fold_r2):
    """d r_d / d r = 1 + 3 k1 s + 5 k2 s^2 + 7 k3 s^3 with s = r^2; its first positive root, closed form."""
    assert fold_radius(*k) ** 2 == pytest.approx(fold_r2, rel=1e-12)


def test_the_sweeps_60_degree_ray_is_not_in_view_of_a_lens_that_folds_at_46_degrees():
    # it projected inside the image, and that pixel unprojected to a 9.9 deg ray
    assert np.all(np.isnan(FOLDING.project(_ray(60.0))))
    assert math.degrees(FOLDING.max_theta) == pytest.approx(FOLD_DEG, abs=1e-12)


@pytest.mark.parametrize("theta_deg", [0.0, 10.0, 30.0, 46.0, FOLD_DEG - 1e-6])
@pytest.mark.parametrize("phi_deg", [0.0, 90.0, 200.0])
def test_rays_before_the_fold_project_as_the_polynomial_says(theta_deg, phi_deg):
    r = math.tan(math.radians(theta_deg))
    r_d = r * (1.0 - 0.3 * r * r)
    p = math.radians(phi_deg)
    expected = [319.5 + 500.0 * r_d * math.cos(p), 239.5 + 500.0 * r_d * math.sin(p)]
    np.testing.assert_allclose(FOLDING.project(_ray(theta_deg, phi_deg)), expected, atol=1e-9)


@pytest.mark.parametrize("theta_deg", [FOLD_DEG + 1e-6, 50.0, 60.0, 80.0, 89.999])
@pytest.mark.parametrize("phi_deg", [0.0, 90.0, 200.0])
def test_rays_beyond_the_fold_project_to_nan(theta_deg, phi_deg):
    assert np.all(np.isnan(FOLDING.project(_ray(theta_deg, phi_deg) * 3.0)))


@settings(max_examples=150, deadline=None)
@given(
    k1=st.floats(-0.5, -0.05),
    k2=st.floats(-0.1, 0.1),
    k3=st.floats(-0.05, 0.05),
    t1=st.floats(0.0, 89.0),
    t2=st.floats(0.0, 89.0),
)
def test_no_two_rays_along_an_azimuth_share_a_radius(k1, k2, k3, t1, t2):
    """The image radius grows with the angle off axis wherever a ray is in view (no ghost copies)."""
    lens = Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480, k1=k1, k2=k2, k3=k3)
    lo, hi = sorted((t1, t2))
    uv = lens.project(np.stack([_ray(lo), _ray(hi)]))
    radius = np.abs(uv[:, 0] - 319.5)
    if np.all(np.isfinite(radius)):  # a ghost landed up to hundreds of px nearer the centre
        assert radius[0] <= radius[1] + 1e-6


def test_unproject_gives_no_ray_beyond_the_fold():
    """k3 > 0 turns the curve up again far out: the corners unprojected to 62.9 deg rays past the fold."""
    lens = Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480, k1=-0.3, k3=0.01)
    fold_deg = _first_fold_deg(-0.3, 0.0, 0.01)  # 48.42 deg
    u, v = np.meshgrid(np.linspace(-0.5, 639.5, 65), np.linspace(-0.5, 479.5, 49))
    uv = np.stack([u, v], axis=-1)
    rays = lens.unproject(uv)
    seen = np.isfinite(rays).all(axis=-1)
    assert np.isnan(rays[~seen]).all()  # a whole ray, not part of one
    assert np.degrees(np.arccos(rays[seen][:, 2])).max() <= fold_deg + 1e-3
    np.testing.assert_allclose(lens.project(rays[seen]), uv[seen], atol=1e-6)
    assert np.all(np.isnan(lens.unproject(np.array([[-0.5, -0.5], [639.5, 479.5]]))))
    assert seen.mean() > 0.9  # the image inside the largest distorted radius still sees


def test_pixels_inside_the_image_of_a_folding_lens_still_unproject():
    """Up to the largest distorted radius, r_f (1 + k1 r_f^2) = (2/3) / sqrt(0.9) = 0.7027 (351 px)."""
    r_max_px = 500.0 * (2.0 / 3.0) / math.sqrt(0.9)
    pixels = np.array([[319.5 + 0.999 * r_max_px, 239.5], [319.5, 479.5], [639.5, 239.5], [0.0, 0.0]])
    rays = FOLDING.unproject(pixels)
    assert np.isfinite(rays[:3]).all() and np.isnan(rays[3]).all()  # the corner: beyond r_max
    np.testing.assert_allclose(FOLDING.project(rays[:3]), pixels[:3], atol=1e-9)


def test_a_lens_without_a_fold_projects_bit_for_bit_as_the_polynomial():
    rng = np.random.default_rng(0)
    points = np.concatenate([rng.uniform(-3.0, 3.0, (2000, 2)), np.ones((2000, 1))], axis=1)  # to 77 deg
    # OpenCV's calibration of its left*.jpg (shared/data/chessboard/reference_left_intrinsics.yml): its slope
    # 1 - 0.80 r^2 - 0.19 r^4 + 1.67 r^6 stays above 0.7
    for lens in (
        Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480, k1=0.1, k2=0.01, p1=1e-3, p2=-2e-3, k3=0.001),
        Pinhole(535.9157, 535.9157, 342.2832, 235.5708, 640, 480, k1=-0.26637, k2=-0.038589, k3=0.23839),
    ):
        assert lens.max_theta == math.pi / 2
        xd = lens.distort(points[:, :2])
        expected = np.stack([lens.fx * xd[:, 0] + lens.cx, lens.fy * xd[:, 1] + lens.cy], axis=-1)
        assert np.array_equal(lens.project(points), expected)


def test_the_blind_area_of_a_folding_lens_is_nan_for_pixel_shift():
    """0.5 m ahead is inside the 1.95 m blind area: its ground point was imaged past the fold (10.65 m)."""
    camera = Camera(FOLDING, Pose(1.5, 10.0))
    assert camera.blind_area_m() == pytest.approx(1.95, abs=0.01)
    assert np.isnan(pixel_shift_error_m(camera, [0.5])).all()


def test_a_folding_lens_leaves_no_ghost_copy_in_a_panorama():
    """A vertical bar at the image centre is one run of columns on the panorama's horizon, not several."""
    image = np.zeros((480, 640), np.uint8)
    image[:, 300:340] = 255
    pano = to_equirect(image, FOLDING, (720, 360))
    columns = np.flatnonzero(pano[180] > 0)
    assert columns.size and np.all(np.diff(columns) == 1), columns


# -- field of view through a principal point outside the image (a crop) ------------------------------


def _deg_between(a_px: float, b_px: float, f_px: float) -> float:
    """Angle (deg) between the rays ``a_px`` and ``b_px`` px from the axis on one line through it."""
    return math.degrees(abs(math.atan(b_px / f_px) - math.atan(a_px / f_px)))


@pytest.mark.parametrize(
    ("cx", "cy", "expected"),
    [
        # the sweep's crop: edges 299.5 and 939.5 px right of the axis; it said 92.9 deg
        (-300.0, 239.5, (_deg_between(299.5, 939.5, 500.0), 2.0 * math.degrees(math.atan(240.0 / 500.0)))),
        (1000.0, 239.5, (_deg_between(-1000.5, -360.5, 500.0), 2.0 * math.degrees(math.atan(240.0 / 500.0)))),
        (319.5, -100.0, (2.0 * math.degrees(math.atan(320.0 / 500.0)), _deg_between(99.5, 579.5, 500.0))),
        (319.5, 239.5, (2.0 * math.degrees(math.atan(320.0 / 500.0)), 2.0 * math.degrees(math.atan(0.48)))),
        (-0.5, 239.5, (math.degrees(math.atan(640.0 / 500.0)), 2.0 * math.degrees(math.atan(0.48)))),
    ],
)
def test_pinhole_field_of_view_of_a_crop_is_the_angle_between_its_edges(cx, cy, expected):
    model = Pinhole(500.0, 500.0, cx, cy, 640, 480)
    assert field_of_view_deg(model) == pytest.approx(expected, abs=1e-9)
    assert Camera(model, Pose(1.5)).field_of_view_deg() == pytest.approx(expected, abs=1e-9)


def test_fisheye_field_of_view_of_a_crop():
    """Equidistant: theta = r / f, so the 640 px row spans 640 / 300 rad wherever the axis is."""
    crop = Fisheye("equidistant", 300.0, 300.0, -200.0, 239.5, 640, 480, fov_deg=360.0)
    assert field_of_view_deg(crop)[0] == pytest.approx(math.degrees(640.0 / 300.0), abs=1e-9)
    centred = Fisheye.from_fov("equidistant", 190.0, 800, 800)  # the principal point inside: beyond 180 still
    assert field_of_view_deg(centred) == pytest.approx((190.0, 190.0), abs=1e-9)
