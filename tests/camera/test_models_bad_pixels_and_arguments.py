"""Bad pixels give whole NaN rays; bad arguments are refused naming the parameter; FOV helpers give NaN.

Reference values are closed forms written beside them (a distortion-free
pinhole's ray through ``(u, v)`` is ``((u - cx) / fx, (v - cy) / fy, 1)``
normalised; ``f = size / (2 tan(fov / 2))``).
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from camrange.camera import (
    Camera,
    Equirectangular,
    Fisheye,
    FovLinear,
    Pinhole,
    Pose,
    PoseUncertainty,
    angle_of_radius,
    focal_px_from_fov,
    fov_deg_from_focal_px,
    fov_from_sensor_deg,
    pinhole_from_fov,
    radius_of_angle,
)

P0 = Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480)
LENS = Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480, k1=-0.1, k2=0.01, p1=1e-3)
FISHEYE = Fisheye.from_fov("equidistant", 180.0, 512, 512)
FOV_LINEAR = FovLinear(49.61, 53.07, 416, 416)
PANO = Equirectangular(1024, 512)
MODELS = {"pinhole": P0, "distorted": LENS, "fisheye": FISHEYE, "fov_linear": FOV_LINEAR, "equirect": PANO}
NAN, INF = math.nan, math.inf

# -- 3. a bad pixel is an all-NaN ray, without warnings --------------------------------------------


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize("pixel", [[INF, 0.0], [-INF, 100.0], [10.0, INF], [NAN, 0.0], [100.0, NAN]])
def test_a_nan_or_infinite_pixel_is_an_all_nan_ray(name, pixel):
    # P0 gave [nan, -0, 0] for [inf, 0]; the panorama [nan, -0.87, nan] for [nan, 0]
    rays = MODELS[name].unproject(np.array([pixel, [200.0, 200.0]]))
    assert np.isnan(rays[0]).all(), rays[0]
    assert np.linalg.norm(rays[1]) == pytest.approx(1.0, abs=1e-12)  # its neighbour is untouched


@pytest.mark.filterwarnings("error")
def test_a_pixel_1e300_px_off_axis_is_a_unit_ray_or_nan_never_a_zero_vector():
    # it gave [0, 0, 0] and an overflow warning: x / |x| with |x|^2 beyond the float range
    np.testing.assert_allclose(P0.unproject(np.array([1e300, 239.5])), [1.0, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(
        P0.unproject(np.array([1e300, 1e300])), [math.sqrt(0.5)] * 2 + [0.0], atol=1e-15
    )
    for model in (LENS, FISHEYE, FOV_LINEAR):  # beyond what these lenses image
        assert np.isnan(model.unproject(np.array([1e300, 0.0]))).all()
    assert np.isnan(LENS.undistort_pixels(np.array([[1e300, 1e300], [-INF, 0.0]]))).all()


@pytest.mark.filterwarnings("error")
def test_panorama_rows_outside_the_image_have_no_ray_columns_wrap():
    # the row spans latitude 90 deg at v = -0.5 to -90 deg at v = 511.5; beyond, it wrapped past the pole
    rays = PANO.unproject(np.array([[10.0, -100.0], [10.0, 1e4], [10.0, -0.51], [10.0, 511.6]]))
    assert np.isnan(rays).all()
    poles = PANO.unproject(np.array([[10.0, -0.5], [10.0, 511.5]]))
    np.testing.assert_allclose(poles[:, 1], [-1.0, 1.0], atol=1e-12)  # y down: the top row looks up
    # a column one width to the right is the same longitude (the panorama is periodic)
    np.testing.assert_allclose(
        PANO.unproject(np.array([10.0 + 1024.0, 99.0])), PANO.unproject(np.array([10.0, 99.0]))
    )


# -- 4. bad arguments name the parameter, the expected and the actual value --------------------------

CAM = Camera(P0, Pose(1.5))
PROJECTIONS = "equidistant, equisolid, stereographic, orthographic, kannala_brandt"
WHOLE = "must be a positive whole number of pixels, got"
FOV = "must be in (0, 180) degrees, got"
MODELS_NAMED = "Pinhole, FovLinear, Fisheye, Equirectangular"


@pytest.mark.parametrize(
    ("call", "error", "message"),
    [
        # scaled: was "fx must be a positive focal length in pixels, got -3.90625"
        (lambda: P0.scaled(-5, 10), ValueError, f"width {WHOLE} -5"),
        (lambda: P0.scaled(640, 0), ValueError, f"height {WHOLE} 0"),
        (lambda: FISHEYE.scaled(NAN, 10), ValueError, f"width {WHOLE} nan"),  # was "cx must be finite"
        # were "cannot convert float NaN to integer"
        (
            lambda: FOV_LINEAR.scaled(NAN, 10),
            ValueError,
            "width must be a whole number of pixels >= 2, got nan",
        ),
        (lambda: PANO.scaled(1024, NAN), ValueError, f"height {WHOLE} nan"),
        (lambda: Equirectangular(NAN, 5), ValueError, f"width {WHOLE} nan"),
        (lambda: P0.scaled(640.5, 480), ValueError, f"width {WHOLE} 640.5"),
        # pinhole_from_fov: each blamed fx
        (lambda: pinhole_from_fov(180.0, None, 640, 480), ValueError, f"horizontal_fov_deg {FOV} 180.0"),
        (lambda: pinhole_from_fov(0.0, None, 640, 480), ValueError, f"horizontal_fov_deg {FOV} 0.0"),
        (
            lambda: pinhole_from_fov(None, None, 640, 480),
            TypeError,
            "horizontal_fov_deg must be a number (deg), got NoneType None",
        ),
        (lambda: pinhole_from_fov(60.0, -3.0, 640, 480), ValueError, f"vertical_fov_deg {FOV} -3.0"),
        (lambda: pinhole_from_fov(60.0, None, 0, 480), ValueError, f"width {WHOLE} 0"),
        # Fisheye.from_fov: was "k1..k4 (0.0, 0.0, 0.0, 0.0) give the edge of fov_deg 0 the radius 0 ..."
        (
            lambda: Fisheye.from_fov("equidistant", 0, 640, 480),
            ValueError,
            "fov_deg must be in (0, 360] for equidistant, got 0",
        ),
        # were KeyError: 'fish'
        (
            lambda: Fisheye.from_fov("fish", 180.0, 640, 480),
            ValueError,
            f"projection must be one of {PROJECTIONS}, got 'fish'",
        ),
        (
            lambda: angle_of_radius("fish", 1.0),
            ValueError,
            f"projection must be one of {PROJECTIONS}, got 'fish'",
        ),
        (
            lambda: radius_of_angle("fish", 1.0),
            ValueError,
            f"projection must be one of {PROJECTIONS}, got 'fish'",
        ),
        # Camera: accepted, then AttributeError far away
        (
            lambda: Camera("pinhole", Pose(1.5)),
            TypeError,
            f"model must be a camera model ({MODELS_NAMED}), got str 'pinhole'",
        ),
        (lambda: Camera(P0, 1.5), TypeError, "pose must be a Pose, got float 1.5"),
        (lambda: CAM.with_pose({"height_m": 1}), TypeError, "pose must be a Pose, got dict {'height_m': 1}"),
        (
            lambda: Camera(P0, Pose(1.5), 0.02),
            TypeError,
            "uncertainty must be a PoseUncertainty, got float 0.02",
        ),
        # Pose: a numpy ufunc TypeError, or accepted
        (lambda: Pose("1.5"), TypeError, "height_m must be a number (m), got str '1.5'"),
        (lambda: Pose(np.array([1.5])), TypeError, "height_m must be a number (m), got ndarray array([1.5])"),
        (lambda: Pose(True), TypeError, "height_m must be a number (m), got bool True"),
        (lambda: Pose(1.5, "5"), TypeError, "pitch_deg must be a number (deg), got str '5'"),
        (lambda: PoseUncertainty(box_px="1"), TypeError, "uncertainty box_px must be a number, got str '1'"),
        # image sizes: width=True was a 1 px image
        (
            lambda: Pinhole(500.0, 500.0, 0.0, 0.0, True, 1),
            TypeError,
            "width must be a positive whole number of pixels, got bool True",
        ),
        (
            lambda: Pinhole(500.0, 500.0, 0.0, 0.0, "640", 480),
            TypeError,
            "width must be a positive whole number of pixels, got str '640'",
        ),
        (
            lambda: Pinhole("500", 500.0, 319.5, 239.5, 640, 480),
            TypeError,
            "fx must be a number (px), got str '500'",
        ),
    ],
)
def test_bad_arguments_are_named(call, error, message):
    with pytest.raises(error, match=f"^{re.escape(message)}$"):
        call()


def test_whole_float_and_numpy_sizes_become_int():
    # Pinhole(..., 640.0, 480.0) kept float sizes, and synth.render failed on them
    for model in (
        Pinhole(500.0, 500.0, 319.5, 239.5, 640.0, 480.0),
        Fisheye("equidistant", 300.0, 300.0, 319.5, 239.5, np.int64(640), np.float32(480)),
        FovLinear(60.0, 45.0, 640.0, 480.0),
        Equirectangular(1024.0, 512.0),
    ):
        assert (type(model.width), type(model.height)) == (int, int), model
    assert Pinhole(500.0, 500.0, 319.5, 239.5, 640.0, 480.0) == P0
    assert hash(Pinhole(500.0, 500.0, 319.5, 239.5, 640.0, 480.0)) == hash(P0)
    assert isinstance(
        Camera(P0, Pose(np.float64(1.5), np.int64(3))).pose.height_m, float
    )  # numpy numbers pass


# -- 5. the vectorised FOV helpers give NaN for an element outside their domain ---------------------


def test_focal_px_from_fov_is_nan_outside_0_to_180_degrees():
    # it gave 2e-14, inf and -3658 px; 640 / (2 tan(45 deg)) = 320
    got = focal_px_from_fov([180.0, 0.0, -10.0, NAN, 90.0, 200.0], 640)
    np.testing.assert_allclose(got, [NAN, NAN, NAN, NAN, 320.0, NAN])
    assert np.isnan(focal_px_from_fov(90.0, [-640.0, 0.0, INF, NAN])).all()
    assert float(focal_px_from_fov(60.0, 640)) == pytest.approx(320.0 / math.tan(math.radians(30.0)))


def test_fov_deg_from_focal_px_and_sensor_are_nan_for_a_size_or_focal_length_not_positive():
    # fov_deg_from_focal_px(-1, 640) was -179.6; fov_from_sensor_deg(-4, 0) was -180
    assert np.isnan(fov_deg_from_focal_px(-1.0, 640))
    np.testing.assert_allclose(
        fov_deg_from_focal_px([320.0, 0.0, -1.0, INF, NAN], 640), [90.0, NAN, NAN, NAN, NAN]
    )
    assert np.isnan(fov_deg_from_focal_px(320.0, [0.0, -640.0, INF])).all()
    assert np.isnan(fov_from_sensor_deg(-4.0, 0.0))
    np.testing.assert_allclose(
        fov_from_sensor_deg([36.0, -36.0, 36.0], [18.0, 18.0, 0.0]), [90.0, NAN, NAN]
    )  # eq. 5
    assert fov_deg_from_focal_px(np.full((2, 3), 320.0), 640).shape == (2, 3)
