"""hemispheR 1.1.7's published results for its chestnut example (shared/data/fisheye/REFERENCE.md).

Reference (hemispheR README, cran/hemispheR @ e166cb70; REFERENCE.md): blue
channel, gamma 2.2 back-corrected, circle xc=1136, yc=852, rc=754 (R raster
coordinates), Otsu threshold 107; lens FC-E8, maxVZA 90; gap fractions of 7
rings over 0-70 deg x 8 sectors (first six rings printed); canopy openness
DIFN 6.19 % with 5 rings over 0-75 deg.

One classification for the module (fixture), vectorised binning.
"""

from __future__ import annotations

import itertools
import json

import cv2
import numpy as np
import pytest

from camrange.omni.classify import classify_sky
from camrange.omni.lens import ImageCircle, parse_lens
from camrange.omni.svf import hemisphere_geometry, sky_view_factor
from tests.conftest import data_path

pytestmark = pytest.mark.data

# REFERENCE.md, rows = ring centres 5..55 deg, columns GF0_45 .. GF315_360 as printed there
REFERENCE_GF = np.array(
    [
        [0.03561298, 0.07041801, 0.04254649, 0.12668810, 0.05609833, 0.04019293, 0.06649858, 0.006752412],
        [0.06794124, 0.04197934, 0.20285159, 0.14235998, 0.11460359, 0.12028276, 0.04903867, 0.056008700],
        [0.10305717, 0.06669285, 0.08786911, 0.07853917, 0.05599374, 0.09634138, 0.06792256, 0.106224229],
        [0.08239523, 0.04155401, 0.05836723, 0.10967222, 0.03381894, 0.08813624, 0.11716016, 0.061097671],
        [0.02757889, 0.03303338, 0.03144297, 0.05687816, 0.01977497, 0.06933212, 0.11588438, 0.073508752],
        [0.06891697, 0.01458520, 0.01906895, 0.05737915, 0.08741001, 0.07077830, 0.19257719, 0.036927811],
    ]
)
REFERENCE_THRESHOLD = 107
REFERENCE_DIFN = 0.0619  # 6.19 %


@pytest.fixture(scope="module")
def chestnut():
    path = data_path("fisheye", "chestnut_coolpix4500_fc-e8.jpg")
    image = cv2.imread(str(path))
    circle = ImageCircle.from_hemispher(1136, 852, 754, image_height=image.shape[0])
    return classify_sky(image, channel="blue", gamma=2.2, threshold="otsu", circle=circle)


def test_otsu_threshold_matches(chestnut):
    assert abs(chestnut.threshold - REFERENCE_THRESHOLD) <= 2
    assert chestnut.threshold == REFERENCE_THRESHOLD  # exactly, in fact


def test_sector_convention_found_systematically(chestnut):
    """Of the 8 conventions (origin right/top/left/bottom x direction) exactly one reproduces the table."""
    lens = parse_lens("fc-e8", 90.0)
    geometry = hemisphere_geometry(chestnut.sky_mask.shape, chestnut.circle, lens)
    errors = {}
    for origin, clockwise in itertools.product((0.0, 90.0, 180.0, 270.0), (False, True)):
        r = sky_view_factor(
            chestnut.sky_mask,
            lens,
            chestnut.circle,
            rings=7,
            sectors=8,
            ring_max_deg=70.0,
            binning="hemispher",
            azimuth_origin_deg=origin,
            azimuth_clockwise=clockwise,
            geometry=geometry,
        )
        errors[(origin, clockwise)] = float(np.max(np.abs(r.gap_fraction[:6] - REFERENCE_GF)))
    best = min(errors, key=errors.__getitem__)
    assert best == (270.0, False)  # origin at the image bottom, counter-clockwise as displayed
    assert errors[best] <= 0.003  # REFERENCE.md: reproducible to within 0.003 (camrange: 0.0009)
    assert sorted(errors.values())[1] > 0.1  # no other candidate comes close


def test_gap_fractions_exact_binning_and_default_convention(chestnut):
    lens = parse_lens("fc-e8")
    r = sky_view_factor(chestnut.sky_mask, lens, chestnut.circle, rings=7, ring_max_deg=70.0, binning="exact")
    # the default convention (origin image right, counter-clockwise) is REFERENCE.md's rotated by two sectors
    assert np.max(np.abs(np.roll(r.gap_fraction[:6], 2, axis=1) - REFERENCE_GF)) <= 0.01
    assert r.ring_edges_deg.tolist() == [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0]


def test_canopy_openness(chestnut):
    lens = parse_lens("fc-e8")
    r = sky_view_factor(
        chestnut.sky_mask, lens, chestnut.circle, rings=5, ring_max_deg=75.0, binning="hemispher"
    )
    # hemispheR prints 6.19 %; camrange gets 6.17 %: the per-cell differences of the table above
    # (up to 0.0009, mostly negative: a few pixels near the threshold decode differently from
    # R's JPEG reader) add up to -0.02 percentage points
    assert r.openness == pytest.approx(REFERENCE_DIFN, abs=0.001)
    assert 0.0 <= r.svf <= r.openness + 0.01


def test_outer_ring_of_the_published_circle_is_black_so_find_circle_cannot_see_it():
    """The README's claim about find_circle on this photo: hemispheR's circle (R 754 px)
    ends in a ring the photo leaves pure black, so the search stops at the lit region."""
    from camrange.omni.classify import find_circle

    image = cv2.imread(str(data_path("fisheye", "chestnut_coolpix4500_fc-e8.jpg")))
    circle = ImageCircle.from_hemispher(1136, 852, 754, image_height=image.shape[0])
    y, x = np.ogrid[: image.shape[0], : image.shape[1]]
    r = np.hypot(x - circle.x_px, y - circle.y_px)
    ring = image.max(axis=2)[(r > 700) & (r <= circle.radius_px)]
    assert np.percentile(ring, 99) <= 3 and np.median(ring) == 0
    found = find_circle(image)
    assert 650 < found.radius_px < 700  # the lit region, not the lens circle


def test_a_full_frame_photo_sees_part_of_its_circle_and_the_cli_says_so(cli):
    # the beech photo (D90 + 10.5 mm full-frame fisheye): hemispheR's full-frame
    # convention puts the horizon at the frame's corners, so the frame holds only
    # part of the hemisphere; the published chestnut circle is whole
    beech = data_path("fisheye", "beech_fullframe_d90_nikkor10.5.jpg")
    code, out, err = cli("svf", beech, "--json")
    assert code == 0
    doc = json.loads(out)
    h, w = cv2.imread(str(beech), cv2.IMREAD_GRAYSCALE).shape
    c = doc["circle"]
    assert c["radius_px"] == pytest.approx(np.hypot(w, h) / 2, abs=0.5)
    # independent reference: the cosine-weighted share of an equidistant view whose
    # rim passes through the frame's corners, integrated on a fine polar grid
    n_t, n_p = 1500, 3000
    t = (np.arange(n_t) + 0.5) * (np.pi / 2) / n_t
    p = (np.arange(n_p) + 0.5) * 2 * np.pi / n_p
    rho = c["radius_px"] * t / (np.pi / 2)
    x = c["x_px"] + rho[:, None] * np.cos(p)
    y = c["y_px"] + rho[:, None] * np.sin(p)
    inside = (x >= -0.5) & (x <= w - 0.5) & (y >= -0.5) & (y <= h - 0.5)
    share = np.sum(inside * (np.cos(t) * np.sin(t))[:, None]) * (np.pi / 2 / n_t) * (2 * np.pi / n_p) / np.pi
    assert doc["observed_fraction"] == pytest.approx(share, abs=0.003)
    assert 0.75 < share < 0.9
    assert (
        err.startswith("camrange: warning: the image border cuts the image circle") and err.count("\n") == 1
    )
    chestnut_path = data_path("fisheye", "chestnut_coolpix4500_fc-e8.jpg")
    code, out, err = cli("svf", chestnut_path, "--lens", "fc-e8", "--circle", 1135.5, 851.5, 754, "--json")
    assert code == 0 and err == "" and json.loads(out)["observed_fraction"] > 0.99
