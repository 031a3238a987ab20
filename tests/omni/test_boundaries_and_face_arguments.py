"""Boundaries take whole-number sizes as Equirectangular does; cube faces need 0 < fov < 180.

Reference values: a perspective (pinhole) face of field of view ``fov`` has
``f = (w / 2) / tan(fov / 2)``: finite and positive only for ``0 < fov < 180`` deg
(``tan(90 deg)`` is infinite; 0 divided by zero).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from camrange.errors import CamrangeError
from camrange.omni.cube import CubeMap, cube_face_camera
from camrange.omni.layout import Boundaries

FLOOR = np.array([[0.0, 6.0], [1.0, 6.0]])


def test_boundaries_take_whole_float_sizes_as_ints():
    b = Boundaries(FLOOR, np.zeros((0, 2)), 16.0, np.int64(8))
    assert (b.width, b.height) == (16, 8) and type(b.width) is int and type(b.height) is int
    assert b.camera.width == 16


@pytest.mark.parametrize(
    ("width", "height", "error", "match"),
    [
        (True, 8, TypeError, "width must be a positive whole number of pixels, got bool True"),
        ("16", 8, TypeError, "width must be a positive whole number of pixels, got str '16'"),
        (16.5, 8, ValueError, "width must be a positive whole number of pixels, got 16.5"),
        (16, 8.25, ValueError, "height must be a positive whole number of pixels, got 8.25"),
        (0, 0, ValueError, "width must be a positive whole number of pixels, got 0"),
        (18, 8, CamrangeError, "an equirectangular panorama must be 2:1, got 18x8"),
    ],
)
def test_boundaries_refuse_other_sizes_naming_them(width, height, error, match):
    with pytest.raises(error, match=match):
        Boundaries(FLOOR, np.zeros((0, 2)), width, height)


@pytest.mark.parametrize("fov", [0, -10.0, 180.0, 200.0, float("nan"), float("inf")])
def test_a_pinhole_face_needs_a_field_of_view_in_0_180(fov):
    with pytest.raises(CamrangeError, match=r"face_fov_deg must be in \(0, 180\) for a perspective face"):
        cube_face_camera(8, fov)


@pytest.mark.parametrize("fov", [1.0, 60.0, 90.0, 179.0])
def test_a_face_of_any_view_in_0_180_is_a_pinhole(fov):
    cam = cube_face_camera(8, fov)
    assert cam.fx == pytest.approx(4.0 / math.tan(math.radians(fov) / 2.0))


@pytest.mark.parametrize(
    ("args", "error", "match"),
    [
        ((8, "90"), TypeError, "face_fov_deg must be a number of degrees, got str '90'"),
        ((8, True), TypeError, "face_fov_deg must be a number of degrees, got bool True"),
        (("8",), TypeError, "face_w must be a positive whole number of pixels, got str '8'"),
        ((0,), CamrangeError, "face_w must be a positive whole number of pixels, got 0"),
        ((2.5,), CamrangeError, "face_w must be a positive whole number of pixels, got 2.5"),
        # an image side's bound, as every camera's (MAX_IMAGE_SIDE_PX): 10**6 asked numpy for 24 TB
        ((10**6,), CamrangeError, "face_w must be at most 65536 px, got 1000000"),
    ],
)
def test_face_arguments_are_named(args, error, match):
    with pytest.raises(error, match=match):
        cube_face_camera(*args)


def test_cube_map_faces_still_need_90_deg_and_take_whole_floats():
    assert CubeMap(8.0).face_w == 8 and cube_face_camera(8.0).width == 8
    with pytest.raises(CamrangeError, match=r"face_fov_deg must be in \[90, 180\)"):
        CubeMap(8, 60.0)
    with pytest.raises(TypeError, match="face_fov_deg must be a number of degrees"):
        CubeMap(8, "90")
