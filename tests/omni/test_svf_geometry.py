"""A precomputed ``geometry=`` is used only for the image size, circle and lens it was made for.

Reference value: sky within zenith 45 deg of an equidistant 180-degree lens has
the cosine SVF ``cos^2(45 deg) = 0.5`` (the uniform-horizon closed form, module
docstring of :mod:`camrange.omni.svf`).
"""

from __future__ import annotations

import numpy as np
import pytest

from camrange.errors import CamrangeError
from camrange.omni.lens import ImageCircle, Lens, parse_lens
from camrange.omni.svf import hemisphere_geometry, sky_view_factor

N = 101
CIRCLE = ImageCircle((N - 1) / 2, (N - 1) / 2, N / 2)
LENS = Lens("equidistant")


def _sky() -> np.ndarray:
    y, x = np.mgrid[:N, :N]
    return np.hypot(x - CIRCLE.x_px, y - CIRCLE.y_px) <= CIRCLE.radius_px / 2  # zenith <= 45 deg


def test_geometry_for_another_circle_is_refused_naming_both():
    g = hemisphere_geometry((N, N), CIRCLE, LENS)
    other = ImageCircle(30, 40, 20)
    # it used to answer 0.501 over 8021 pixels of the first circle, reported as the second one's
    with pytest.raises(CamrangeError, match=r"\(50\.0, 50\.0, 50\.5\).*\(30\.0, 40\.0, 20\.0\)"):
        sky_view_factor(_sky(), LENS, other, geometry=g)


def test_geometry_for_another_lens_is_refused_naming_both():
    g = hemisphere_geometry((N, N), CIRCLE, LENS)
    with pytest.raises(CamrangeError, match=r"equidistant to 90 deg.*fc-e8 to 90 deg"):
        sky_view_factor(_sky(), parse_lens("fc-e8"), CIRCLE, geometry=g)
    with pytest.raises(CamrangeError, match=r"equidistant to 90 deg.*equidistant to 100 deg"):
        sky_view_factor(_sky(), Lens("equidistant", 100.0), CIRCLE, geometry=g)


def test_geometry_for_another_image_size_is_refused():
    g = hemisphere_geometry((N, N), CIRCLE, LENS)
    with pytest.raises(CamrangeError, match=r"\(101, 101\) image, the mask is \(101, 102\)"):
        sky_view_factor(np.zeros((N, N + 1), bool), LENS, CIRCLE, geometry=g)


def test_matching_geometry_gives_the_same_result_as_none():
    sky = _sky()
    g = hemisphere_geometry((N, N), CIRCLE, LENS)
    with_g, without = sky_view_factor(sky, LENS, CIRCLE, geometry=g), sky_view_factor(sky, LENS, CIRCLE)
    assert with_g.svf == without.svf == pytest.approx(0.5, abs=0.01)  # cos^2(45 deg)
    assert with_g.n_pixels == without.n_pixels
    assert with_g.svf_by_method == without.svf_by_method


def test_the_same_lens_mapping_under_another_name_matches():
    fc_e8 = parse_lens("fc-e8")
    same = Lens("poly", 90.0, fc_e8.coefficients)  # named "poly:1.06,0.00498,-0.0639"
    g = hemisphere_geometry((N, N), CIRCLE, same)
    assert (
        sky_view_factor(_sky(), fc_e8, CIRCLE, geometry=g).svf == sky_view_factor(_sky(), fc_e8, CIRCLE).svf
    )
