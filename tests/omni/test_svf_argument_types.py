"""sky_view_factor refuses a str mask and non-number options, naming them.

Reference: ``np.array([["a"]])`` != 0 is True, so a str mask counted every pixel as
sky (SVF 0.99 for an 11 x 11 image); ``float("45")`` took ``ring_max_deg="45"``.
"""

from __future__ import annotations

import numpy as np
import pytest

from camrange.errors import CamrangeError
from camrange.omni.lens import ImageCircle, Lens
from camrange.omni.svf import check_svf_options, sky_view_factor

LENS = Lens("equidistant")
CIRCLE = ImageCircle(5, 5, 5.5)
SKY = np.ones((11, 11), bool)


@pytest.mark.parametrize(
    "mask", [np.full((11, 11), "0"), np.full((11, 11), None, dtype=object), "sky", np.full((11, 11), 1 + 0j)]
)
def test_a_mask_of_str_or_objects_is_refused(mask):
    with pytest.raises(TypeError, match=r"sky_mask must be a bool or number mask .*got an array of"):
        sky_view_factor(mask, LENS, CIRCLE)


@pytest.mark.parametrize(
    ("option", "value"),
    [
        ("ring_max_deg", "45"),
        ("ring_max_deg", True),
        ("azimuth_origin_deg", "0"),
        ("azimuth_origin_deg", None),
        ("rings", "3"),
        ("sectors", True),
    ],
)
def test_non_number_options_are_type_errors_naming_them(option, value):
    with pytest.raises(TypeError, match=f"^{option} must be a "):
        sky_view_factor(SKY, LENS, CIRCLE, **{option: value})


def test_numbers_are_still_taken_and_checked():
    r = sky_view_factor(SKY, LENS, CIRCLE, rings=3.0, ring_max_deg=np.float32(45.0), azimuth_origin_deg=90)
    assert r.ring_edges_deg.tolist() == [0.0, 15.0, 30.0, 45.0]
    assert check_svf_options(LENS, ring_max_deg=np.int64(45)) == (7, 8, 45.0)
    with pytest.raises(CamrangeError, match="ring_max_deg must be in"):
        sky_view_factor(SKY, LENS, CIRCLE, ring_max_deg=95.0)
    assert sky_view_factor(np.ones((11, 11), np.uint8), LENS, CIRCLE).svf > 0.9  # numbers: non-0 is sky
