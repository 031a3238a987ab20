"""What the reprojection functions take: image shapes and channels, fill, sizes, cube faces.

Reference values: a 180-degree equidistant fisheye in a square image sees nothing
in the image corners (outside its circle), so they are *fill*; resampling does not
mix channels, so an image of many channels resamples as its channels one by one.
"""

from __future__ import annotations

import numpy as np
import pytest

from camrange.camera import Fisheye, pinhole_from_fov
from camrange.errors import CamrangeError
from camrange.omni.cube import CubeMap, cube_to_equirect, equirect_to_cube, join_cube, split_cube
from camrange.omni.project import from_equirect, remap, to_equirect

RNG = np.random.default_rng(0)
PANO = RNG.integers(1, 255, (64, 128, 3), dtype=np.uint8)
FISHEYE = Fisheye.from_fov("equidistant", 180.0, 16, 16)
VIEW = pinhole_from_fov(90.0, None, 32, 24)


# --------------------------------------------------------------------------- fill


def test_fill_per_channel_goes_to_the_unseen_corners():
    out = from_equirect(PANO, FISHEYE, fill=(1, 2, 3))
    assert out[0, 0].tolist() == [1, 2, 3]


@pytest.mark.parametrize(
    ("fill", "match"),
    [
        ((1, 2), "fill must be one number or 3 \\(one per channel\\), got 2 values"),
        ((1, 2, 3, 4), "got 4 values"),
        (np.ones((3, 1)), "got shape \\(3, 1\\)"),
        ("grey", "fill must be a number or one number per channel, got 'grey'"),
        (300, "fill 300 does not fit a uint8 image"),
    ],
)
def test_bad_fill_is_one_line(fill, match):
    with pytest.raises(CamrangeError, match=match):
        from_equirect(PANO, FISHEYE, fill=fill)


def test_bad_fill_of_the_dice_cells_is_one_line():
    with pytest.raises(CamrangeError, match="got 2 values"):
        equirect_to_cube(PANO, 8, "dice", fill=(1, 2))
    faces = equirect_to_cube(PANO, 8, "dict")
    with pytest.raises(CamrangeError, match="got 2 values"):
        join_cube(faces, "dice", fill=(1, 2))
    assert join_cube(faces, "dice", fill=(7, 8, 9))[0, 0].tolist() == [7, 8, 9]  # an empty dice cell


# --------------------------------------------------------------------------- shapes and channels


@pytest.mark.parametrize(
    ("pano", "match"),
    [
        (np.zeros((128,), np.uint8), "expected an \\(H, 2H\\) or \\(H, 2H, C\\) image, got shape \\(128,\\)"),
        (np.zeros((64, 128, 3, 1), np.uint8), "got shape \\(64, 128, 3, 1\\)"),
        (np.zeros((64, 128, 0), np.uint8), "at least one channel, got shape \\(64, 128, 0\\)"),
        (np.zeros((0, 0, 3), np.uint8), "must be 2:1 and not empty, got 0x0"),
    ],
)
def test_bad_panorama_shapes_are_one_line(pano, match):
    with pytest.raises(CamrangeError, match=match):
        from_equirect(pano, VIEW)


def test_zero_channels_through_remap_is_one_line():
    with pytest.raises(CamrangeError, match="at least one channel"):
        remap(np.zeros((24, 32, 0), np.uint8), VIEW, VIEW)


@pytest.mark.parametrize("channels", [129, 600])
def test_more_channels_than_one_opencv_call_takes(channels):
    pano = RNG.integers(0, 255, (64, 128, channels), dtype=np.uint8)
    out = from_equirect(pano, FISHEYE, fill=5)
    assert out.shape == (16, 16, channels)
    for c0 in (0, channels - 3):  # the same as resampling those channels alone
        assert np.array_equal(out[..., c0 : c0 + 3], from_equirect(pano[..., c0 : c0 + 3], FISHEYE, fill=5))
    assert (out[0, 0] == 5).all()


# --------------------------------------------------------------------------- sizes


@pytest.mark.parametrize(
    ("size_wh", "match"),
    [
        ((2, 1, 3), "size_wh must be two numbers \\(width, height\\), got 3"),
        ((20.7, 10.2), "size_wh must be positive whole numbers of pixels, got \\(20.7, 10.2\\)"),
        ((-2, -1), "positive whole numbers"),
        ((True, True), "positive whole numbers"),
        (("64", "32"), "positive whole numbers"),
        (64, "size_wh must be \\(width, height\\) in pixels, got 64"),
        ((63, 32), "must be 2:1, got 63x32"),
    ],
)
def test_bad_panorama_size(size_wh, match):
    with pytest.raises(CamrangeError, match=match):
        to_equirect(np.zeros((24, 32, 3), np.uint8), VIEW, size_wh)


def test_whole_float_size_is_taken():
    assert to_equirect(np.zeros((24, 32, 3), np.uint8), VIEW, (64.0, 32.0)).shape == (32, 64, 3)


# --------------------------------------------------------------------------- cube faces


@pytest.mark.parametrize("face_fov_deg", [60.0, 89.0, 180.0, float("nan")])
def test_cube_faces_are_those_the_cube_converts_back_from(face_fov_deg):
    with pytest.raises(CamrangeError, match="face_fov_deg must be in \\[90, 180\\)"):
        equirect_to_cube(PANO, 8, face_fov_deg=face_fov_deg)
    with pytest.raises(CamrangeError, match="face_fov_deg must be in \\[90, 180\\)"):
        CubeMap(8, face_fov_deg)


def test_a_wider_face_goes_there_and_back():
    cube = equirect_to_cube(PANO, 16, "dict", face_fov_deg=95.0)
    assert cube_to_equirect(cube, (128, 64), "dict", face_fov_deg=95.0).shape == (64, 128, 3)


@pytest.mark.parametrize(
    ("face_w", "error"),
    [
        (2.5, CamrangeError),
        ("16", TypeError),  # not a number: a TypeError, as the camera models' sizes
        (True, TypeError),
        (0, CamrangeError),
        (-1, CamrangeError),
        (float("inf"), CamrangeError),
    ],
)
def test_face_w_is_a_positive_whole_number(face_w, error):
    with pytest.raises(error, match="face_w must be a positive whole number of pixels"):
        equirect_to_cube(PANO, face_w)
    with pytest.raises(error, match="face_w must be a positive whole number of pixels"):
        CubeMap(face_w)


def test_whole_float_face_w_is_an_int():
    assert CubeMap(16.0) == CubeMap(16) and isinstance(CubeMap(16.0).face_w, int)
    assert equirect_to_cube(PANO, 8.0, "strip").shape == (8, 48, 3)


@pytest.mark.parametrize("face", [np.zeros(2), np.zeros(()), np.zeros((2, 2, 3, 1))])
def test_dict_faces_must_be_images(face):
    with pytest.raises(CamrangeError, match="faces must be \\(w, w\\) or \\(w, w, C\\) images"):
        split_cube(dict.fromkeys("FRBLUD", face), "dict")


def test_strip_must_be_an_image():
    with pytest.raises(CamrangeError, match="must be an \\(H, W\\) or \\(H, W, C\\) image"):
        split_cube(np.zeros(12), "strip")
