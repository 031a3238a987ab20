"""ImageCircle, Lens and parse_lens refuse wrong types naming the field; no negative zenith.

Reference values: an equidistant lens to 90 deg has ``rho = theta / 90 deg``
(``rho(45 deg) = 0.5``); no direction has a negative zenith angle, so its radius
is NaN, as :meth:`Lens.zenith` of a negative radius is.
"""

from __future__ import annotations

import numpy as np
import pytest

from camrange.camera.fisheye import FISHEYE_PROJECTIONS
from camrange.errors import CamrangeError
from camrange.omni.lens import LENS_PROJECTIONS, NAMED_LENSES, ImageCircle, Lens, parse_lens


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (("50", 50, 50), "x_px must be a number of pixels, got str '50'"),
        ((50, None, 50), "y_px must be a number of pixels, got NoneType None"),
        ((50, 50, True), "radius_px must be a number of pixels, got bool True"),
        ((50, 50, np.array([5.0])), "radius_px must be a number of pixels, got ndarray"),
    ],
)
def test_image_circle_refuses_non_numbers_naming_the_field(args, match):
    with pytest.raises(TypeError, match=match):
        ImageCircle(*args)


def test_image_circle_still_refuses_bad_values():
    with pytest.raises(CamrangeError, match="circle radius must be > 0 px"):
        ImageCircle(50, 50, 0)
    assert ImageCircle(np.int64(5), np.float32(5.5), 5).as_tuple() == (5.0, 5.5, 5.0)


@pytest.mark.parametrize("spec", [None, 90, b"fc-e8", ["fc-e8"]])
def test_parse_lens_refuses_a_non_str_naming_the_choices(spec):
    with pytest.raises(TypeError, match=r"lens spec must be a str \(one of equidistant, .*fc-e8"):
        parse_lens(spec)


@pytest.mark.parametrize("max_zenith_deg", ["90", True, None])
def test_lens_max_zenith_must_be_a_number(max_zenith_deg):
    with pytest.raises(TypeError, match="max_zenith_deg must be a number of degrees"):
        Lens("equidistant", max_zenith_deg)
    with pytest.raises(TypeError, match="max_zenith_deg must be a number of degrees"):
        parse_lens("fc-e8", max_zenith_deg)


@pytest.mark.parametrize("lens", [Lens(p, 90.0) for p in FISHEYE_PROJECTIONS] + [parse_lens("fc-e8")])
def test_no_radius_for_a_negative_zenith(lens):
    rho = lens.radius(np.radians([-45.0, -1e-9, 0.0, 45.0]))
    assert np.isnan(rho[:2]).all() and rho[2] == 0.0 and rho[3] > 0
    assert np.isnan(lens.radius_derivative(np.radians([-45.0]))).all()
    assert np.isnan(lens.zenith(np.array([-0.5]))).all()  # the inverse: already NaN
    assert float(Lens("equidistant", 90.0).radius(np.radians(45.0))) == 0.5


def test_lens_closed_forms_are_the_fisheye_projections_names():
    """One name per concept: the lens mappings are camrange.camera.fisheye's closed forms, plus poly."""
    assert LENS_PROJECTIONS == (*FISHEYE_PROJECTIONS, "poly")
    assert set(NAMED_LENSES).isdisjoint(LENS_PROJECTIONS)
