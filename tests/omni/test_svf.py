"""Sky view factor against closed forms on analytic fisheye masks.

The masks are built from the camera package's own fisheye model
(``Fisheye.unproject``, independent of ``camrange.omni.lens``): each pixel
centre's ray is classified as sky or not by geometry.

Closed forms:
- uniform horizon at elevation beta all round: cosine SVF = cos^2(beta),
  solid-angle SVF = 1 - sin(beta) (integrals of cos(t) sin(t) and sin(t) over
  zenith 0..90-beta);
- centre of an infinite street canyon of height H and width W (on the floor):
  SVF = cos(atan(2H/W)) (Oke 1981, "Canyon geometry and the nocturnal urban
  heat island", J. Climatol. 1, 237-254);
- Steyn (1980): his annulus sum is exact per annulus, so it converges to the
  cosine SVF as the annuli get thinner.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from camrange.camera import Fisheye
from camrange.errors import CamrangeError
from camrange.omni.lens import ImageCircle, Lens
from camrange.omni.svf import SVF_METHODS, hemisphere_geometry, sky_view_factor, steyn_svf

PROJECTIONS = ["equidistant", "equisolid", "stereographic", "orthographic"]


def _rays(projection: str, n: int) -> tuple[np.ndarray, ImageCircle]:
    """Unit rays (n, n, 3) of a 180-degree fisheye filling an n x n image, and its circle.

    Camera frame x right, y down, z forward = the zenith (the camera looks up).
    """
    cam = Fisheye.from_fov(projection, 180.0, n, n)  # type: ignore[arg-type]
    u, v = np.meshgrid(np.arange(n, dtype=float), np.arange(n, dtype=float))
    return cam.unproject(np.stack([u, v], axis=-1)), ImageCircle(cam.cx, cam.cy, n / 2.0)


def horizon_mask(projection: str, n: int, beta_deg: float) -> tuple[np.ndarray, ImageCircle]:
    """Sky above a uniform horizon at elevation beta."""
    d, circle = _rays(projection, n)
    with np.errstate(invalid="ignore"):
        sky = d[..., 2] >= math.sin(math.radians(beta_deg))
    return sky, circle


def canyon_mask(projection: str, n: int, height: float, width: float, axis_deg: float = 0.0):
    """Sky seen from the floor centre of an infinite canyon whose axis is at axis_deg in the image.

    A ray (zenith t) reaches a wall plane at horizontal across-distance W/2; it
    passes over the wall when its height there, (W/2) / (tan t |cos phi'|), is
    at least H, phi' its azimuth from the across-canyon direction.
    """
    d, circle = _rays(projection, n)
    a = math.radians(axis_deg)
    across = d[..., 0] * -math.sin(a) + d[..., 1] * math.cos(a)
    with np.errstate(invalid="ignore", divide="ignore"):
        sky = (d[..., 2] > 0) & (np.abs(across) * height <= d[..., 2] * width / 2.0)
    return sky, circle


@pytest.mark.parametrize("projection", PROJECTIONS)
@pytest.mark.parametrize("beta_deg", [0.0, 12.5, 30.0, 47.0, 75.0])
def test_uniform_horizon_closed_forms(projection, beta_deg):
    sky, circle = horizon_mask(projection, 401, beta_deg)
    r = sky_view_factor(sky, Lens(projection), circle)
    b = math.radians(beta_deg)
    assert r.svf == pytest.approx(math.cos(b) ** 2, abs=0.005)  # cos^2(beta)
    if not (projection == "orthographic" and beta_deg < 5):
        # (orthographic squeezes zenith 85-90 deg, 8.7 % of the hemisphere's solid angle, into the
        # outermost 0.4 % of the radius, under a pixel here: its solid-angle SVF of a horizon at
        # 0 deg is 0.979, a sampling limit of the lens, not of the integral)
        assert r.svf_by_method["solid-angle"] == pytest.approx(1 - math.sin(b), abs=0.005)  # 1 - sin(beta)
    assert 0.0 <= r.svf_by_method["pixel"] <= 1.0


@pytest.mark.parametrize("projection", PROJECTIONS)
@pytest.mark.parametrize(
    ("height", "width", "axis_deg"), [(1.0, 1.0, 0.0), (2.0, 1.0, 30.0), (0.5, 2.0, 90.0), (3.0, 10.0, 71.0)]
)
def test_street_canyon_oke(projection, height, width, axis_deg):
    sky, circle = canyon_mask(projection, 401, height, width, axis_deg)
    r = sky_view_factor(sky, Lens(projection), circle)
    assert r.svf == pytest.approx(math.cos(math.atan(2 * height / width)), abs=0.005)  # Oke (1981)


def test_steyn_converges_to_cosine():
    sky, circle = canyon_mask("equidistant", 601, 1.3, 1.0, 17.0)
    truth = math.cos(math.atan(2 * 1.3 / 1.0))
    errors = [
        abs(sky_view_factor(sky, Lens("equidistant"), circle, "steyn", rings=n).svf - truth)
        for n in (3, 9, 36)
    ]
    cosine = sky_view_factor(sky, Lens("equidistant"), circle, "cosine").svf
    assert errors[2] < 0.005 and errors[2] < errors[0]
    steyn36 = sky_view_factor(sky, Lens("equidistant"), circle, "steyn", rings=36).svf
    assert steyn36 == pytest.approx(cosine, abs=0.003)


def test_steyn_formula_is_exact_per_annulus():
    # sky in the inner k of n annuli: Steyn's sum = sin^2(k * 90/n) exactly (cos^2 of the horizon elevation)
    for n in (2, 5, 9):
        for k in range(n + 1):
            f = np.r_[np.ones(k), np.zeros(n - k)]
            assert steyn_svf(f) == pytest.approx(math.sin(math.radians(90.0 * k / n)) ** 2, abs=1e-12)


def test_pixel_method_is_the_papers_fraction():
    # eq. 10/26: sky pixels / pixels in the circle, unweighted
    sky, circle = horizon_mask("equidistant", 301, 30.0)
    r = sky_view_factor(sky, Lens("equidistant"), circle, "pixel")
    y, x = np.mgrid[:301, :301]
    inside = np.hypot(x - circle.x_px, y - circle.y_px) <= circle.radius_px
    assert r.svf == pytest.approx(np.count_nonzero(sky & inside) / np.count_nonzero(inside), rel=1e-12)
    assert r.n_pixels == np.count_nonzero(inside)
    # equidistant: sky down to 30 deg elevation = zenith 60 = radius 2/3: (2/3)^2 of the disc
    assert r.svf == pytest.approx((2 / 3) ** 2, abs=0.005)


def test_solid_angles_sum_to_the_view():
    for projection in PROJECTIONS:
        g = hemisphere_geometry((301, 301), ImageCircle(150, 150, 150.5), Lens(projection))
        assert g.projected_solid_angle_sr.sum() == pytest.approx(math.pi, rel=0.005)  # integral of cos dOmega
        if projection != "orthographic":
            assert g.solid_angle_sr.sum() == pytest.approx(2 * math.pi, rel=0.005)
    # a 120-degree view: a cap of 2 pi (1 - cos 60)
    g = hemisphere_geometry((301, 301), ImageCircle(150, 150, 150.5), Lens("equisolid", 60.0))
    assert g.solid_angle_sr.sum() == pytest.approx(math.pi, rel=0.005)


def test_wider_than_180_counts_only_above_the_horizon():
    # 200-degree equidistant lens: the ring 90..100 deg zenith is below the horizon
    n = 401
    circle = ImageCircle(200, 200, 200.5)
    lens = Lens("equidistant", 100.0)
    all_sky = np.ones((n, n), bool)
    r = sky_view_factor(all_sky, lens, circle)
    assert r.svf == pytest.approx(1.0, abs=0.005)
    assert r.svf_by_method["solid-angle"] == pytest.approx(1.0, abs=0.005)
    assert r.svf_by_method["pixel"] == pytest.approx(1.0)
    y, x = np.mgrid[:n, :n]
    assert r.n_pixels == np.count_nonzero(np.hypot(x - 200, y - 200) <= 200.5 * 0.9)


def test_empty_and_full_sky_and_range():
    sky, circle = horizon_mask("equisolid", 201, 0.0)
    empty = sky_view_factor(np.zeros_like(sky), Lens("equisolid"), circle)
    assert all(v == 0.0 for v in empty.svf_by_method.values()) and empty.openness == 0.0
    assert np.all(empty.gap_fraction == 0.0)
    full = sky_view_factor(np.ones_like(sky), Lens("equisolid"), circle)
    for name, v in full.svf_by_method.items():
        assert 0.99 <= v <= 1.0, name
    assert full.openness == pytest.approx(1.0)
    assert full.gap_fraction.shape == (7, 8)


def test_circle_partly_off_the_image_counts_unseen_as_not_sky():
    # full-frame style: the image shows only the middle of the circle
    sky, circle = horizon_mask("equidistant", 401, 0.0)
    crop = sky[100:301, 100:301]
    c = ImageCircle(circle.x_px - 100, circle.y_px - 100, circle.radius_px)
    r = sky_view_factor(crop, Lens("equidistant"), c)
    # the 201 px square inside a 401 px circle: the cosine integral of the square, well below 1
    assert 0.3 < r.svf < 0.8
    assert r.svf_by_method["pixel"] == pytest.approx(1.0)


@pytest.mark.parametrize("projection", PROJECTIONS)
def test_observed_fraction_of_a_cut_circle(projection):
    # closed forms: a whole circle sees all of its view; the border through the
    # centre (a half-plane through the zenith) half; a corner at the centre a quarter
    n = 401
    circle = ImageCircle(200.0, 200.0, 200.5)
    lens = Lens(projection)
    whole = sky_view_factor(np.ones((n, n), bool), lens, circle)
    assert whole.observed_fraction == pytest.approx(1.0, abs=0.005)
    for crop, share in (((slice(200, None), slice(None)), 0.5), ((slice(200, None), slice(200, None)), 0.25)):
        rows, cols = crop
        mask = np.ones((n, n), bool)[rows, cols]
        c = ImageCircle(200.0 - (cols.start or 0), 200.0 - (rows.start or 0), 200.5)
        r = sky_view_factor(mask, lens, c)
        # the centre row and column are kept whole: half a pixel's strip more than the share
        assert r.observed_fraction == pytest.approx(share, abs=0.01), (projection, share)
        assert r.svf == pytest.approx(share, abs=0.01)  # all sky: cosine SVF is the observed share
        assert r.svf_by_method["pixel"] == 1.0  # the paper's fraction averages over the image
    assert whole.to_dict()["observed_fraction"] == whole.observed_fraction


def test_gap_fraction_rings_and_sectors():
    # sky only in the right half of the image (dx > 0): sectors 0-90 and 270-360 sky
    n = 300
    y, x = np.mgrid[:n, :n]
    circle = ImageCircle(149.5, 149.5, 150.0)  # no pixel centre on a sector edge
    sky = x > 149.5
    r = sky_view_factor(sky, Lens("equidistant"), circle, rings=3, sectors=4)
    assert r.gap_fraction[:, 0] == pytest.approx(1.0, abs=0.02)
    assert r.gap_fraction[:, 3] == pytest.approx(1.0, abs=0.02)
    assert r.gap_fraction[:, 1:3] == pytest.approx(0.0, abs=0.02)
    assert r.ring_edges_deg.tolist() == [0.0, 30.0, 60.0, 90.0]
    assert r.sector_edges_deg.tolist() == [0.0, 90.0, 180.0, 270.0, 360.0]
    assert r.openness == pytest.approx(0.5, abs=0.01)
    # top half (smaller rows) is azimuth 0-180 counter-clockwise from the right
    top = sky_view_factor(y < 149.5, Lens("equidistant"), circle, rings=2, sectors=2)
    assert top.gap_fraction[:, 0] == pytest.approx(1.0, abs=0.02)
    # from the image bottom: clockwise the left half comes first, counter-clockwise last
    for clockwise, expected in ((True, [1.0, 1.0, 0.0, 0.0]), (False, [0.0, 0.0, 1.0, 1.0])):
        q = sky_view_factor(
            x < 149.5,
            Lens("equidistant"),
            circle,
            rings=1,
            sectors=4,
            azimuth_origin_deg=270.0,
            azimuth_clockwise=clockwise,
        )
        assert q.gap_fraction[0].round(2).tolist() == expected


def test_methods_mapping_names_are_the_cli_choices():
    from typing import get_args

    from camrange.omni.svf import SvfMethod

    assert list(SVF_METHODS) == ["cosine", "solid-angle", "pixel", "steyn"]
    assert get_args(SvfMethod) == tuple(SVF_METHODS)  # the Literal the CLI's --method uses


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"method": "planar"}, "method must be one of"),
        ({"binning": "coarse"}, "binning must be one of"),
        ({"rings": 0}, "rings must be"),
        ({"sectors": 2.5}, "sectors must be"),
        ({"ring_max_deg": float("nan")}, "ring_max_deg"),
        ({"ring_max_deg": 120.0}, "ring_max_deg"),
        ({"azimuth_origin_deg": float("inf")}, "azimuth_origin_deg"),
    ],
)
def test_bad_parameters(kwargs, match):
    with pytest.raises(CamrangeError, match=match):
        sky_view_factor(np.ones((50, 50), bool), Lens("equidistant"), ImageCircle(25, 25, 25), **kwargs)


def test_bad_mask_and_circle():
    with pytest.raises(CamrangeError, match="2-D"):
        sky_view_factor(np.ones((5, 5, 3), bool), Lens("equidistant"), ImageCircle(2, 2, 2))
    with pytest.raises(CamrangeError, match="outside the 50x50 image"):
        sky_view_factor(np.ones((50, 50), bool), Lens("equidistant"), ImageCircle(80, 25, 25))
    with pytest.raises(CamrangeError, match="finite"):
        ImageCircle(float("nan"), 1, 1)
    with pytest.raises(CamrangeError, match="radius"):
        ImageCircle(1, 1, 0)


def test_synthetic_renderer_street_canyon():
    """The synthetic renderer's street canyon seen by an upward fisheye (camrange.synth)."""
    synth = pytest.importorskip("camrange.synth")
    from camrange.camera import Camera, Pose
    from camrange.semantic import label_mask

    n, height, width, cam_h = 401, 10.0, 10.0, 0.01
    walls = tuple(synth.Box((s * (width / 2 + 0.25), 0.0), (0.5, 4000.0, height)) for s in (-1, 1))
    model = Fisheye.from_fov("equidistant", 180.0, n, n)
    rendering = synth.render(
        synth.Street(objects=walls), Camera(model, Pose(cam_h, pitch_deg=-90.0)), noise_sd=0.0, blur_px=0.0
    )
    sky = label_mask(rendering.labels, ["sky"])
    r = sky_view_factor(sky, Lens("equidistant"), ImageCircle(model.cx, model.cy, n / 2.0))
    # the camera is cam_h above the floor: the walls rise height - cam_h above it
    assert r.svf == pytest.approx(math.cos(math.atan(2 * (height - cam_h) / width)), abs=0.005)


def _parallel_rectangle_factor(a: float, b: float) -> float:
    """View factor from a horizontal surface element to a parallel rectangle with a corner above it.

    Sides a*h and b*h at height h (Howell's catalogue of configuration factors, "plane element
    to a parallel rectangle, the normal through a corner").
    """
    sa, sb = math.sqrt(1 + a * a), math.sqrt(1 + b * b)
    return (a / sa * math.atan(b / sa) + b / sb * math.atan(a / sb)) / (2 * math.pi)


def test_synthetic_corridor_ceiling_and_virtual_sky():
    """An upward fisheye in the renderer's corridor: the ceiling's SVF is a rectangle's view factor."""
    synth = pytest.importorskip("camrange.synth")
    from camrange.camera import Camera, Pose
    from camrange.semantic import VIRTUAL_SKY, label_mask

    n, width, height, length, cam_h = 401, 2.0, 3.0, 20.0, 1.6
    corridor = synth.Corridor(width, height, length, doors=(synth.Opening("left", 1.0),))
    model = Fisheye.from_fov("equidistant", 180.0, n, n)
    rendering = synth.render(corridor, Camera(model, Pose(cam_h, pitch_deg=-90.0)), noise_sd=0.0, blur_px=0.0)
    circle, lens = ImageCircle(model.cx, model.cy, n / 2.0), Lens("equidistant")
    ceiling = sky_view_factor(label_mask(rendering.labels, ["ceiling"]), lens, circle)
    h = height - cam_h
    truth = 4 * _parallel_rectangle_factor(width / 2 / h, length / 2 / h)  # 0.5804
    assert ceiling.svf == pytest.approx(truth, abs=0.005)
    vsvf = sky_view_factor(label_mask(rendering.labels, VIRTUAL_SKY), lens, circle)
    assert ceiling.svf < vsvf.svf < 1.0  # the door adds virtual sky


@settings(max_examples=30, deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.sampled_from([*PROJECTIONS, "poly"]),
    st.floats(20.0, 90.0),
    st.floats(0.0, 1.0),
)
def test_random_masks_stay_in_range_and_more_sky_never_lowers_svf(seed, projection, max_zenith_deg, density):
    rng = np.random.default_rng(seed)
    h, w = rng.integers(8, 60, 2)
    circle = ImageCircle(rng.uniform(0, w - 1), rng.uniform(0, h - 1), rng.uniform(1.0, 80.0))
    lens = (
        Lens("poly", max_zenith_deg, (1.06, 0.00498, -0.0639))
        if projection == "poly"
        else Lens(projection, max_zenith_deg)
    )
    sky = rng.random((h, w)) < density
    more = sky | (rng.random((h, w)) < 0.3)
    a = sky_view_factor(sky, lens, circle, rings=int(rng.integers(1, 10)), sectors=int(rng.integers(1, 10)))
    b = sky_view_factor(more, lens, circle)
    for name in SVF_METHODS:
        assert 0.0 <= a.svf_by_method[name] <= 1.0
        if name != "steyn":  # Steyn's annuli can be empty of pixels on tiny images
            assert b.svf_by_method[name] >= a.svf_by_method[name] - 1e-12
    assert 0.0 <= a.openness <= 1.0
    finite = a.gap_fraction[np.isfinite(a.gap_fraction)]
    assert np.all((finite >= 0) & (finite <= 1))
