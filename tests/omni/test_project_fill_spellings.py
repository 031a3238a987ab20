"""What ``fill`` and the panorama of the reprojections take, beyond one number per channel.

Reference values: a 180-degree equidistant fisheye in a square image sees nothing
in its corners (outside the circle), so pixel (0, 0) is *fill*; OpenCV's
``cv2.Scalar(b, g, r)`` is ``(b, g, r, 0)`` and fills a 3-channel image with
``(b, g, r)``; a grey ``(v, v, v)`` is the grey level ``v``.
"""

from __future__ import annotations

import numpy as np
import pytest

from camrange.camera import Fisheye
from camrange.errors import CamrangeError
from camrange.omni.cube import equirect_to_cube, join_cube
from camrange.omni.project import from_equirect

RNG = np.random.default_rng(1)
PANO = RNG.integers(1, 255, (32, 64, 3), dtype=np.uint8)
GREY = PANO[..., 0].copy()
FISHEYE = Fisheye.from_fov("equidistant", 180.0, 16, 16)


@pytest.mark.parametrize("fill", [(1, 2, 3, 0), [1, 2, 3, 0], np.array([1.0, 2.0, 3.0, 0.0])])
def test_an_opencv_scalar_fills_a_colour_image(fill):
    assert from_equirect(PANO, FISHEYE, fill=fill)[0, 0].tolist() == [1, 2, 3]
    assert join_cube(equirect_to_cube(PANO, 8, "dict"), "dice", fill=fill)[0, 0].tolist() == [1, 2, 3]


@pytest.mark.parametrize("fill", [(128, 128, 128), (128, 128, 128, 0), 128, (128,)])
def test_a_grey_written_as_a_colour_fills_a_grey_image(fill):
    out = from_equirect(GREY, FISHEYE, fill=fill)
    assert out.ndim == 2 and int(out[0, 0]) == 128


@pytest.mark.parametrize(
    ("image", "fill", "match"),
    [
        (GREY, (1, 2, 3), r"fill \(1, 2, 3\) is a colour, but the image has one channel \(grey\)"),
        (GREY, np.array([0, 0, 255]), r"fill \(0, 0, 255\) is a colour"),
        (PANO, (1, 2, 3, 4), r"got 4 values \(a 4th value is taken only as 0"),
        (PANO, (1, 2), "fill must be one number or 3 \\(one per channel\\), got 2 values"),
    ],
)
def test_a_colour_on_grey_or_a_real_4th_value_is_refused(image, fill, match):
    with pytest.raises(CamrangeError, match=match):
        from_equirect(image, FISHEYE, fill=fill)


def test_a_nested_list_panorama_is_an_image():
    """It raised AttributeError ('list' object has no attribute 'ndim')."""
    pano = GREY.astype(np.float32)
    out = from_equirect(pano.tolist(), FISHEYE, mask=True)
    np.testing.assert_array_equal(out, from_equirect(pano.astype(np.float64), FISHEYE, mask=True))
    with pytest.raises(CamrangeError, match="cannot interpolate a int64 image; use mask=True"):
        from_equirect(GREY.astype(int).tolist(), FISHEYE)  # Python ints are int64
