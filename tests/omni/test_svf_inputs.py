"""What the sky view factor takes and gives: ranges, NaN, sizes, and plain-JSON ``to_dict``.

Reference values: Steyn (1980, Atmosphere-Ocean 18, 254) with one annulus of
fraction ``f`` is ``sin(pi/2) * sin(pi/2) * f = f``; sky within zenith 45 deg of
an equidistant 180-degree lens has the cosine SVF ``cos^2(45 deg) = 0.5``.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from camrange.cli._output import dump_json, to_jsonable
from camrange.errors import CamrangeError
from camrange.omni.lens import ImageCircle
from camrange.omni.svf import sky_view_factor, steyn_svf
from tests.omni.test_svf_geometry import CIRCLE, LENS, N, _sky

# --------------------------------------------------------------------------- Steyn


@pytest.mark.parametrize(
    ("fractions", "match"),
    [
        ([2.0, 2.0], "fractions in \\[0, 1\\] \\(or NaN\\), got 2 for annulus 1"),
        ([1.0, -0.1], "got -0.1 for annulus 2"),
        ([1.0, math.inf], "got inf for annulus 2"),
        ([], "1-D array of n >= 1 annulus fractions, got shape \\(0,\\)"),
        (np.ones((2, 2)), "got shape \\(2, 2\\)"),
        (1.0, "got shape \\(\\)"),
    ],
)
def test_steyn_takes_fractions_of_n_annuli(fractions, match):
    with pytest.raises(CamrangeError, match=match):
        steyn_svf(fractions)


def test_steyn_one_annulus_is_its_fraction_and_nan_counts_as_no_sky():
    assert steyn_svf([0.25]) == pytest.approx(0.25)
    assert steyn_svf([np.nan, 1.0]) == pytest.approx(0.5)  # only the outer annulus: 1 - cos^2(45)


# --------------------------------------------------------------------------- options and the circle


@pytest.mark.parametrize(
    ("rings", "error"),
    [(float("nan"), CamrangeError), (float("inf"), CamrangeError), (None, TypeError), ("3", TypeError)],
)
def test_rings_not_a_number_is_refused_naming_it(rings, error):
    with pytest.raises(error, match="rings must be a whole number from 1 to 3600"):
        sky_view_factor(_sky(), LENS, CIRCLE, rings=rings)


def test_a_circle_of_1e300_px_does_not_overflow():
    r = sky_view_factor(_sky(), LENS, ImageCircle(50, 50, 1e300))
    # every pixel is at the zenith of a circle far larger than the image: it sees no solid angle
    assert r.n_pixels == N * N
    assert 0.0 <= r.svf < 1e-290 and 0.0 <= r.observed_fraction < 1e-290
    assert all(0.0 <= v <= 1.0 for v in r.svf_by_method.values())


# --------------------------------------------------------------------------- the mask


def test_nan_in_a_float_mask_is_refused():
    mask = _sky().astype(np.float64)
    mask[0, :3] = np.nan
    with pytest.raises(CamrangeError, match="sky_mask has 3 NaN pixels"):
        sky_view_factor(mask, LENS, CIRCLE)


def test_a_float_mask_is_0_or_non_0_as_documented():
    sky = _sky()
    half = np.where(sky, 0.5, 0.0)  # a probability map: non-0 is sky
    assert sky_view_factor(half, LENS, CIRCLE).svf == sky_view_factor(sky, LENS, CIRCLE).svf
    assert sky_view_factor(sky, LENS, CIRCLE).svf == pytest.approx(0.5, abs=0.01)  # cos^2(45 deg)


# --------------------------------------------------------------------------- to_dict


def test_to_dict_is_strict_json_and_what_the_cli_writes():
    r = sky_view_factor(np.zeros((N, N), bool), LENS, CIRCLE, rings=200)  # thin rings: cells with no pixel
    assert np.isnan(r.gap_fraction).any()
    d = r.to_dict()
    json.dumps(d, allow_nan=False)  # plain values, no NaN
    assert to_jsonable(d) == d  # the CLI's writer changes nothing: its output is as before
    assert json.loads(dump_json(d)) == d
    cells = [v for row in d["gap_fraction"] for v in row]
    assert None in cells and 0.0 in cells and all(v is None or isinstance(v, float) for v in cells)
    assert d["ring_edges_deg"][-1] == 90.0
    assert d["sector_edges_deg"] == [0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0, 360.0]
