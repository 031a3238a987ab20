"""Camera models: closed forms, round trips (Hypothesis), edge cases."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from camrange.camera import (
    Camera,
    Equirectangular,
    Fisheye,
    FovLinear,
    Pinhole,
    Pose,
    field_of_view_deg,
    focal_px_from_fov,
    fov_deg_from_focal_px,
    fov_from_sensor_deg,
    pinhole_from_fov,
    read_opencv_yaml,
)
from camrange.errors import CamrangeError

# OpenCV's own calibration of its left*.jpg sample (shared/data/chessboard/reference_left_intrinsics.yml)
OPENCV_LEFT = Pinhole(
    fx=535.915733961632,
    fy=535.915733961632,
    cx=342.28315473308373,
    cy=235.57082909788173,
    width=640,
    height=480,
    k1=-0.2663726090966068,
    k2=-0.03858889892230465,
    p1=0.0017831947042852964,
    p2=-0.0002812210044111547,
    k3=0.23839153080878486,
)


def _models():
    return [
        Pinhole(500.0, 510.0, 320.0, 240.0, 640, 480),
        OPENCV_LEFT,
        FovLinear(49.61, 53.07, 416, 416),
        Fisheye.from_fov("equidistant", 190.0, 800, 800),
        Fisheye.from_fov("equisolid", 180.0, 800, 600),
        Fisheye.from_fov("stereographic", 200.0, 800, 800),
        Fisheye.from_fov("orthographic", 180.0, 800, 800),
        Fisheye.from_fov("kannala_brandt", 200.0, 800, 800, k=(0.02, -0.01, 0.003, -0.0005)),
        Equirectangular(512, 256),
    ]


MODELS = _models()


@pytest.mark.parametrize("model", MODELS, ids=lambda m: type(m).__name__ + getattr(m, "projection", ""))
@settings(max_examples=60, deadline=None)
@given(u=st.floats(0.0, 1.0), v=st.floats(0.0, 1.0))
def test_project_unproject_round_trip_pixels(model, u, v):
    """pixel -> ray -> pixel is the identity everywhere the pixel sees something."""
    uv = np.array([u * (model.width - 1), v * (model.height - 1)])
    ray = model.unproject(uv)
    assume(np.all(np.isfinite(ray)))
    assert np.linalg.norm(ray) == pytest.approx(1.0, abs=1e-12)
    back = model.project(ray * 7.3)  # any positive scale of the ray
    np.testing.assert_allclose(back, uv, atol=1e-6)


def _max_theta(model) -> float:
    if isinstance(model, Equirectangular):
        return math.pi
    if isinstance(model, Fisheye):
        return model.max_theta * 0.999
    return math.radians(24.0)  # inside every pinhole / FOV-linear test camera's view


@pytest.mark.parametrize("model", MODELS, ids=lambda m: type(m).__name__ + getattr(m, "projection", ""))
@settings(max_examples=60, deadline=None)
@given(t=st.floats(0.0, 1.0), phi=st.floats(-math.pi, math.pi), scale=st.floats(1e-3, 1e3))
def test_unproject_project_recovers_ray(model, t, phi, scale):
    """unproject(project(X)) is X's direction for every X in view."""
    theta = t * _max_theta(model)
    direction = np.array([math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi), math.cos(theta)])
    uv = model.project(direction * scale)
    assume(np.all(np.isfinite(uv)))
    assume(-0.5 <= uv[0] <= model.width - 0.5 and -0.5 <= uv[1] <= model.height - 0.5)
    np.testing.assert_allclose(model.unproject(uv), direction, atol=1e-7)


@settings(max_examples=200, deadline=None)
@given(u=st.floats(-0.5, 639.5), v=st.floats(-0.5, 479.5))
def test_distortion_round_trip_opencv_reference(u, v):
    """Brown-Conrady distort(undistort(p)) == p within 1e-6 px inside the image (OpenCV's lens)."""
    cam = OPENCV_LEFT
    xd = np.array([(u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy])
    x = cam.undistort(xd)
    redistorted = cam.distort(x)
    np.testing.assert_allclose(redistorted * [cam.fx, cam.fy], xd * [cam.fx, cam.fy], atol=1e-6)


@settings(max_examples=100, deadline=None)
@given(
    k1=st.floats(-0.3, 0.3),
    k2=st.floats(-0.1, 0.1),
    p1=st.floats(-0.005, 0.005),
    p2=st.floats(-0.005, 0.005),
    k3=st.floats(-0.05, 0.05),
    u=st.floats(0, 1),
    v=st.floats(0, 1),
)
def test_distortion_round_trip_random_lenses(k1, k2, p1, p2, k3, u, v):
    cam = Pinhole(600.0, 600.0, 320.0, 240.0, 640, 480, k1=k1, k2=k2, p1=p1, p2=p2, k3=k3)
    uv = np.array([u * 639.0, v * 479.0])
    ideal = cam.undistort_pixels(uv)
    assume(np.all(np.isfinite(ideal)))
    xy = (ideal - [cam.cx, cam.cy]) / [cam.fx, cam.fy]
    back = cam.distort(xy) * [cam.fx, cam.fy] + [cam.cx, cam.cy]
    np.testing.assert_allclose(back, uv, atol=1e-6)


def test_undistort_matches_opencv():
    """Our Newton undistortion agrees with cv2.undistortPoints on OpenCV's reference lens."""
    import cv2

    rng = np.random.default_rng(0)
    uv = rng.uniform([0, 0], [639, 479], size=(200, 2))
    ours = OPENCV_LEFT.undistort_pixels(uv)
    theirs = cv2.undistortPoints(
        uv.reshape(-1, 1, 2),
        OPENCV_LEFT.matrix,
        np.array(OPENCV_LEFT.dist),
        P=OPENCV_LEFT.matrix,
        criteria=(cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-12),
    ).reshape(-1, 2)
    np.testing.assert_allclose(ours, theirs, atol=1e-3)


def test_project_matches_opencv():
    import cv2

    rng = np.random.default_rng(1)
    pts = rng.uniform([-1, -1, 2], [1, 1, 5], size=(100, 3))
    k, dist = OPENCV_LEFT.matrix, np.array(OPENCV_LEFT.dist)
    theirs, _ = cv2.projectPoints(pts, np.zeros(3), np.zeros(3), k, dist)
    np.testing.assert_allclose(OPENCV_LEFT.project(pts), theirs.reshape(-1, 2), atol=1e-9)


def test_kannala_brandt_matches_cv2_fisheye():
    import cv2

    k = (0.05, -0.02, 0.004, -0.0005)
    cam = Fisheye("kannala_brandt", 300.0, 310.0, 400.0, 300.0, 800, 600, 200.0, *k)
    rng = np.random.default_rng(2)
    pts = rng.uniform([-1, -1, 0.3], [1, 1, 2], size=(50, 3))
    k = np.array([[cam.fx, 0, cam.cx], [0, cam.fy, cam.cy], [0, 0, 1]])
    theirs, _ = cv2.fisheye.projectPoints(pts.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), k, np.array(cam.k))
    np.testing.assert_allclose(cam.project(pts), theirs.reshape(-1, 2), atol=1e-6)


@pytest.mark.parametrize("model", MODELS[:-1], ids=lambda m: type(m).__name__ + getattr(m, "projection", ""))
def test_behind_camera_is_nan(model):
    """A point straight behind a < 360-degree camera has no pixel (NaN), never a wrong one."""
    uv = model.project(np.array([0.0, 0.0, -1.0]))
    assert np.all(np.isnan(uv))


def test_vectorised_shapes_and_nan():
    cam = MODELS[0]
    pts = np.ones((4, 5, 3))
    assert cam.project(pts).shape == (4, 5, 2)
    assert cam.unproject(np.ones((2, 3, 2))).shape == (2, 3, 3)
    assert cam.project(np.zeros((0, 3))).shape == (0, 2)
    assert np.all(np.isnan(cam.project(np.array([np.nan, 0.0, 1.0]))))
    with pytest.raises(ValueError, match="points"):
        cam.project(np.ones((3, 2)))


def test_equirect_closed_forms():
    cam = Equirectangular(2048, 1024)
    # straight up is the top edge (lat +90), right (+x) is lon +90 deg: 3/4 of the width
    assert cam.project(np.array([0.0, -1.0, 0.0]))[1] == pytest.approx(-0.5)
    np.testing.assert_allclose(cam.project(np.array([1.0, 0.0, 0.0])), [1535.5, 511.5])
    with pytest.raises(ValueError, match="2:1"):
        Equirectangular(1000, 400)


def test_fov_linear_is_the_papers_eq4():
    """Eq. 4 (nfd paper): a level camera sees row v at y = h * tan(beta + 2*alpha*(n-1-v)/(n-1))."""
    cam = FovLinear(49.61, 53.07, 416, 416)
    h = 1.2
    alpha = math.radians(53.07) / 2
    beta = math.pi / 2 - alpha
    v = np.array([300.0, 350.0, 415.0])
    expected = h * np.tan(beta + 2 * alpha * (415 - v) / 415)
    ground = Camera(cam, Pose(h)).ground_point(np.stack([np.full(3, cam.cx), v], axis=-1))
    np.testing.assert_allclose(ground[:, 1], expected, rtol=1e-12)


def test_blind_area_and_horizon_paper_camera():
    """Paper section 4.1/4.2: h = 1.2 m, vertical FOV 53.07 deg -> blind area 1.2*tan(63.465 deg) = 2.40 m."""
    cam = Camera(FovLinear(49.61, 53.07, 416, 416), Pose(1.2))
    assert cam.blind_area_m() == pytest.approx(1.2 * math.tan(math.radians(90 - 53.07 / 2)), rel=1e-12)
    assert cam.horizon_row() == pytest.approx(207.5)


def test_pinhole_horizon_with_pitch():
    """Closed form: pitch delta down moves the horizon up to v = cy - fy*tan(delta)."""
    cam = Camera(Pinhole(500.0, 520.0, 320.0, 240.0, 640, 480), Pose(1.5, pitch_deg=4.0))
    assert cam.horizon_row() == pytest.approx(240.0 - 520.0 * math.tan(math.radians(4.0)))


@pytest.mark.parametrize(
    ("pose", "expected"),
    [
        (Pose(1.5, pitch_deg=4.0), 240.0 - 520.0 * math.tan(math.radians(4.0))),
        # a yaw turns the heading with the camera: still the level row (was NaN at 180 deg, the
        # ground's y axis being behind the camera)
        (Pose(1.5, pitch_deg=4.0, yaw_deg=180.0), 240.0 - 520.0 * math.tan(math.radians(4.0))),
        (Pose(1.5, pitch_deg=4.0, yaw_deg=-60.0), 240.0 - 520.0 * math.tan(math.radians(4.0))),
        # the reach: 10 image heights beyond the image. fy tan(p) = 4800 + 240 px at p = 84.33 deg
        (Pose(1.5, pitch_deg=84.0), 240.0 - 520.0 * math.tan(math.radians(84.0))),  # -4707 px: 9.8 heights
        (Pose(1.5, pitch_deg=-84.0), 240.0 + 520.0 * math.tan(math.radians(84.0))),
        (Pose(1.5, pitch_deg=85.0), math.nan),  # -5704 px
        (Pose(1.5, pitch_deg=89.0), math.nan),
        (Pose(1.5, pitch_deg=90.0), math.nan),  # sweep 3: -9.05e18 px
        (Pose(1.5, pitch_deg=90.0, roll_deg=10.0), math.nan),  # sweep 3: -8.91e18 px
        (Pose(1.5, pitch_deg=-90.0), math.nan),
    ],
)
def test_pinhole_horizon_row_and_its_reach(pose, expected):
    """Closed form ``cy - fy tan(pitch)``; NaN (no horizon in view) beyond 10 image heights of the image."""
    row = Camera(Pinhole(500.0, 520.0, 320.0, 240.0, 640, 480), pose).horizon_row()
    if math.isnan(expected):
        assert math.isnan(row)
    else:
        assert row == pytest.approx(expected, rel=1e-9)


def test_horizon_row_of_fisheye_looking_down_is_on_its_circle():
    # a 180 deg fisheye pointing straight down sees the horizon on the rim of its image circle:
    # 90 deg off axis, r = f pi / 2 = 400 px above the centre (equidistant)
    f = 400.0 / (math.pi / 2)
    lens = Fisheye("equidistant", f, f, 399.5, 399.5, 800, 800, fov_deg=180.0)
    assert Camera(lens, Pose(1.5, pitch_deg=90.0)).horizon_row() == pytest.approx(-0.5)
    # with a 120 deg FOV the heading is beyond it: none
    narrow = Fisheye("equidistant", f, f, 399.5, 399.5, 800, 800, fov_deg=120.0)
    assert math.isnan(Camera(narrow, Pose(1.5, pitch_deg=90.0)).horizon_row())


def test_pose_roll_and_ground_point():
    """A rolled camera: the ground point of the principal point is unchanged (roll is about the axis)."""
    base = Pinhole(500.0, 500.0, 320.0, 240.0, 640, 480)
    p0 = Camera(base, Pose(1.5, pitch_deg=10.0)).ground_point(np.array([320.0, 240.0]))
    p1 = Camera(base, Pose(1.5, pitch_deg=10.0, roll_deg=15.0)).ground_point(np.array([320.0, 240.0]))
    np.testing.assert_allclose(p0, p1, atol=1e-12)
    np.testing.assert_allclose(p0, [0.0, 1.5 / math.tan(math.radians(10.0))], atol=1e-12)
    # above the horizon: no ground intersection (NaN), never a negative distance
    assert np.all(np.isnan(Camera(base, Pose(1.5)).ground_point(np.array([320.0, 100.0]))))


def test_fov_conversions():
    assert float(focal_px_from_fov(90.0, 640)) == pytest.approx(320.0)
    assert float(fov_deg_from_focal_px(320.0, 640)) == pytest.approx(90.0)
    # eq. 5 of the 360 paper: 2*atan(d/(2f)); 36 mm sensor width, 18 mm lens -> 90 deg
    assert float(fov_from_sensor_deg(36.0, 18.0)) == pytest.approx(90.0)
    cam = pinhole_from_fov(60.0, None, 640, 480)
    assert field_of_view_deg(cam)[0] == pytest.approx(60.0, abs=1e-9)


def test_fisheye_fov_and_limits():
    cam = Fisheye.from_fov("equidistant", 180.0, 1000, 1000)
    assert field_of_view_deg(cam) == pytest.approx((180.0, 180.0))
    assert np.all(np.isnan(cam.unproject(np.array([0.0, 0.0]))))  # corner: outside the circle
    with pytest.raises(ValueError, match="fov_deg"):
        Fisheye.from_fov("orthographic", 200.0, 100, 100)
    with pytest.raises(ValueError, match=r"k1\.\.k4"):
        Fisheye("equidistant", 100.0, 100.0, 50.0, 50.0, 100, 100, 180.0, 0.1)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"fx": -1.0}, "fx"),
        ({"fy": 0.0}, "fy"),
        ({"width": 0}, "width"),
        ({"height": 10.5}, "height"),
        ({"k1": float("nan")}, "k1"),
    ],
)
def test_pinhole_validation(kwargs, match):
    base = {"fx": 500.0, "fy": 500.0, "cx": 320.0, "cy": 240.0, "width": 640, "height": 480}
    with pytest.raises(ValueError, match=match):
        Pinhole(**{**base, **kwargs})


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"height_m": 0.0}, "height_m"),
        ({"height_m": 1.0, "pitch_deg": 95.0}, "pitch_deg"),
        ({"height_m": 1.0, "roll_deg": float("nan")}, "roll_deg"),
    ],
)
def test_pose_validation(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Pose(**kwargs)


def test_scaled_keeps_field_of_view():
    for model in (MODELS[0], MODELS[2], MODELS[3]):
        half = model.scaled(model.width // 2, model.height // 2)
        np.testing.assert_allclose(field_of_view_deg(half), field_of_view_deg(model), rtol=2e-3)


def test_read_opencv_yaml_reference(data):
    cam = read_opencv_yaml(data("chessboard", "reference_left_intrinsics.yml"))
    assert cam == OPENCV_LEFT


@pytest.mark.parametrize(
    ("body", "match"),
    [
        (
            "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1, 2 ]\n",
            "well-formed",
        ),
        (
            "camera_matrix: !!opencv-matrix\n   rows: 2\n   cols: 2\n   dt: d\n   data: [ 1, 0, 0, 1 ]\n",
            "3x3",
        ),
        ("image_width: 640\n", "camera_matrix is missing"),
    ],
)
def test_read_opencv_yaml_refuses_malformed_files_in_one_line(tmp_path, body, match):
    path = tmp_path / "cam.yml"
    path.write_text("%YAML:1.0\n" + body)
    with pytest.raises(CamrangeError, match=match):  # was a cv2.error traceback for the first
        read_opencv_yaml(path)


def test_blind_area_of_steep_and_fisheye_cameras():
    """The nadir in view -> blind area 0; otherwise the last row's ground point, in front of the camera."""
    pin = Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480)
    assert Camera(pin, Pose(1.5, pitch_deg=80.0)).blind_area_m() == 0.0  # nadir 10 deg off axis
    # last row (v = 479): 60 deg + atan(239.5 / 500) below the horizontal
    steep = Camera(pin, Pose(1.5, pitch_deg=60.0)).blind_area_m()
    assert steep == pytest.approx(1.5 / math.tan(math.radians(60.0) + math.atan(239.5 / 500.0)))
    fisheye = Fisheye.from_fov("equidistant", 190.0, 800, 800)
    assert Camera(fisheye, Pose(1.5, pitch_deg=10.0)).blind_area_m() == 0.0


def test_fisheye_fov_beyond_projection_limit_is_refused():
    with pytest.raises(ValueError, match="fov_deg"):
        Fisheye.from_fov("stereographic", 360.0, 100, 100)  # r = 2 tan(90 deg): infinite


NAN, INF = float("nan"), float("inf")
FISHEYE = {"projection": "kannala_brandt", "fx": 300.0, "fy": 300.0, "cx": 319.5, "cy": 239.5}
FISHEYE |= {"width": 640, "height": 480}


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"cx": NAN}, "cx must be finite, got nan"),  # was kept: NaN rays, a camera file with NaN
        ({"cy": INF}, "cy must be finite, got inf"),
        ({"k1": NAN}, "k1 must be finite"),
        ({"k4": -INF}, "k4 must be finite"),
        ({"fx": NAN}, "fx must be a positive focal length"),
    ],
)
def test_fisheye_refuses_nan_and_inf_naming_the_field(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Fisheye(**{**FISHEYE, **kwargs})


def test_fisheye_from_fov_with_a_nan_coefficient_names_it_not_fx():
    # from_fov derives f from k: it said "fx must be a positive focal length, got nan"
    with pytest.raises(ValueError, match="k1 must be finite"):
        Fisheye.from_fov("kannala_brandt", 180.0, 640, 480, k=(NAN, 0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="k4 must be finite"):
        Fisheye.from_fov("kannala_brandt", 180.0, 640, 480, k=(0.0, 0.0, 0.0, INF))


PINHOLE = {"fx": 500.0, "fy": 500.0, "cx": 319.5, "cy": 239.5, "width": 640, "height": 480}


@pytest.mark.parametrize("cls_kwargs", [PINHOLE, FISHEYE], ids=["pinhole", "fisheye"])
@pytest.mark.parametrize(
    ("field", "value", "ok"),
    [
        # the image spans [-0.5, 639.5] x [-0.5, 479.5]; one image size beyond each edge is allowed
        ("cx", -640.5, True),
        ("cx", 1279.5, True),
        ("cy", -480.5, True),
        ("cy", 959.5, True),
        ("cx", -641.0, False),
        ("cx", 1e9, False),  # ground distances of millions of metres
        ("cy", 960.0, False),
        ("cy", -1e6, False),
    ],
)
def test_principal_point_at_most_one_image_size_outside_the_image(cls_kwargs, field, value, ok):
    cls = Fisheye if "projection" in cls_kwargs else Pinhole
    kwargs = {**cls_kwargs, field: value}
    if ok:
        assert getattr(cls(**kwargs).scaled(320, 240), field) == (value + 0.5) / 2 - 0.5  # still valid
        return
    side = "width, 640 px" if field == "cx" else "height, 480 px"
    match = rf"^{field} must be from .* px \(no farther outside the image than its {side}\), got"
    with pytest.raises(ValueError, match=match):
        cls(**kwargs)


def _yaml_with_matrix(path, k):
    """An OpenCV calibration of a 640x480 camera (as OpenCV's sample writes it) with camera matrix *k*."""
    import cv2

    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_WRITE)
    fs.write("image_width", 640)
    fs.write("image_height", 480)
    fs.write("camera_matrix", np.array(k, dtype=np.float64))
    fs.write("distortion_coefficients", np.zeros((1, 5)))
    fs.release()
    return path


@pytest.mark.parametrize(
    ("k", "match"),
    [
        # skew 5 px: columns move by 5 * 240 / 521 = 2.3 px at the top and bottom rows
        ([[520, 5, 319.5], [0, 521, 239.5], [0, 0, 1]], r"camera_matrix\[0, 1\] \(skew\) is 5, .* 2\.3 px"),
        # a scaled K (2 K of the one meant): OpenCV would take fx 1040, a homogeneous K fx 520
        ([[1040, 0, 639], [0, 1042, 479], [0, 0, 2]], r"camera_matrix\[2, 2\] must be 1, got 2 "),
        ([[520, 0, 319.5], [0, 521, 239.5], [0, 0, -1]], r"camera_matrix\[2, 2\] must be 1, got -1 "),
        ([[520, 0, 319.5], [3, 521, 239.5], [0.1, 0, 1]], r"\[1, 0\], \[2, 0\] and \[2, 1\] must be 0"),
        ([[520, float("nan"), 319.5], [0, 521, 239.5], [0, 0, 1]], r"camera_matrix\[0, 1\] must be finite"),
        ([[520, 0, 319.5], [0, 521, 239.5], [0, 0, float("inf")]], r"camera_matrix\[2, 2\] must be finite"),
        ([[520, 0, 1e9], [0, 521, 239.5], [0, 0, 1]], r"cam\.yml: cx must be from -640\.5 to 1279\.5 px"),
    ],
)
def test_read_opencv_yaml_refuses_matrices_the_pinhole_model_cannot_hold(tmp_path, k, match):
    """Each was read as if it were [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] without a word."""
    path = _yaml_with_matrix(tmp_path / "cam.yml", k)
    with pytest.raises(CamrangeError, match=match):
        read_opencv_yaml(path)


def test_read_opencv_yaml_drops_a_small_skew_with_a_warning(tmp_path):
    path = _yaml_with_matrix(tmp_path / "cam.yml", [[520, 0.5, 319.5], [0, 521, 239.5], [0, 0, 1]])
    warnings: list[str] = []
    model = read_opencv_yaml(path, warnings)
    assert model == Pinhole(520.0, 521.0, 319.5, 239.5, 640, 480)
    # 0.5 * max(|-0.5 - 239.5|, |479.5 - 239.5|) / 521 = 0.23 px
    assert warnings == [
        f"{path}: camera_matrix[0, 1] (skew) 0.5 dropped: the pinhole model has none "
        "(columns move by up to 0.23 px)"
    ]
    assert read_opencv_yaml(path) == model  # without a list: the same camera
    no_skew: list[str] = []
    read_opencv_yaml(_yaml_with_matrix(tmp_path / "ok.yml", model.matrix), no_skew)
    assert no_skew == []


def test_fisheye_from_fov_with_coefficients_that_give_no_positive_focal_length_names_them():
    # Kannala-Brandt at 90 deg off axis: pi/2 + k1 (pi/2)^3 = 1.571 - 2 * 3.876 = -6.18 ("fx must be" before)
    match = r"^k1\.\.k4 \(-2\.0, 0\.0, 0\.0, 0\.0\) give the edge of fov_deg 180 the radius -6\.18 "
    with pytest.raises(ValueError, match=match):
        Fisheye.from_fov("kannala_brandt", 180.0, 640, 480, k=(-2.0, 0.0, 0.0, 0.0))


def test_kannala_brandt_coefficients_that_fold_the_curve_inside_the_view_are_refused():
    """Closed form: k1 = -2 gives dr/dtheta = 1 - 6 theta^2, zero at 1/sqrt(6) rad = 23.39 deg."""
    from camrange.camera import Fisheye

    with pytest.raises(ValueError, match=r"fold the Kannala-Brandt curve back 23\.4 deg off axis"):
        Fisheye("kannala_brandt", 300.0, 300.0, 319.5, 239.5, 640, 480, fov_deg=60.0, k1=-2.0)
    Fisheye("kannala_brandt", 300.0, 300.0, 319.5, 239.5, 640, 480, fov_deg=46.0, k1=-2.0)  # 23 deg: rising
    # a real lens' coefficients (cv2.fisheye's order of magnitude) stay rising over 180 deg
    Fisheye("kannala_brandt", 300.0, 300.0, 319.5, 239.5, 640, 480, fov_deg=180.0, k1=-0.013, k2=0.002)


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ({"fx": 1e-298}, r"fx must be a focal length from 0\.001 to 1e\+09 px, got 1e-298"),
        ({"fy": 1e12}, r"fy must be a focal length from 0\.001 to 1e\+09 px"),
        ({"width": 100000, "cx": 49999.5}, r"width must be at most 65536 px, got 100000"),
    ],
)
def test_focal_lengths_and_image_sides_have_physical_bounds(fields, message):
    """No lens has a 1e-298 px focal length (a Kannala-Brandt k1 of 1e300 derived one); a camera file refuses
    sides above 65536 px, so the camera itself does (camera new wrote a file camera show refused)."""
    values = {"fx": 500.0, "fy": 500.0, "cx": 319.5, "cy": 239.5, "width": 640, "height": 480} | fields
    with pytest.raises(ValueError, match=message):
        Pinhole(**values)


def test_pinhole_from_matrix_refuses_what_it_would_cut():
    """The inverse of .matrix/.dist: a 640.5 px width was cut to 640 and 3 coefficients padded (sweep 3)."""
    k = [[500.0, 0, 319.5], [0, 500.0, 239.5], [0, 0, 1]]
    assert Pinhole.from_matrix(k, [0.1, 0, 0, 0], 640, 480).dist == (0.1, 0.0, 0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="4 or more values"):
        Pinhole.from_matrix(k, [0.1, 0, 0], 640, 480)
    with pytest.raises(ValueError, match=r"width must be a positive whole number of pixels, got 640\.5"):
        Pinhole.from_matrix(k, [0, 0, 0, 0, 0], 640.5, 480)
