"""Room layout from one panorama: closed forms, rendered corridors of the paper's zones, annotations."""

from __future__ import annotations

import csv
import json
import math

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from camrange.camera import Camera, Equirectangular, Pose
from camrange.errors import CamrangeError
from camrange.omni.boundaries import boundaries_from_mask, find_boundaries
from camrange.omni.layout import Boundaries, estimate_layout, floor_points_m, predicted_boundaries
from camrange.omni.layout_io import read_boundaries, read_boundary_csv, read_layout_json
from camrange.semantic import LABEL_IDS
from camrange.synth import Box, Corridor, Opening, render
from camrange.viz.layout_plot import draw_layout
from tests.conftest import data_path

CAMERA_HEIGHT_M = 1.6  # the paper's zones are rendered with the camera 1.6 m up (issue 6)
PANO = (1024, 512)


def zones():
    """True width and height of the paper's seven zones (shared/data/paper/vsvf_table4_5_zones.csv)."""
    with open(data_path("paper", "vsvf_table4_5_zones.csv"), newline="") as fh:
        rows = list(csv.DictReader(fh))
    return {
        int(r["zone"]): (
            float(r["true_width_m"]),
            float(r["true_height_m"]),
            float(r["width_mean_m"]),
            float(r["height_mean_m"]),
        )
        for r in rows
    }


def render_zone(width_m, height_m, *, pitch_deg=0.0, roll_deg=0.0, length_m=20.0, **scene):
    corridor = Corridor(width_m, height_m, length_m, **scene)
    cam = Camera(Equirectangular(*PANO), Pose(CAMERA_HEIGHT_M, pitch_deg, roll_deg))
    # off-centre on purpose: 15 % of the width from the axis, 10 % of the length forward
    return render(corridor, cam, position_m=(0.15 * width_m, 0.1 * length_m))


# --------------------------------------------------------------------------- closed forms


def test_floor_point_at_45_degrees_is_camera_height_away():
    pano = Equirectangular(360, 180)
    # 45 deg down, 90 deg to the right: d = h / tan(45 deg) = h, at x = +h
    uv = pano.pixels_of_lonlat(np.array([[math.pi / 2, -math.pi / 4], [0.0, 0.1]]))
    p = floor_points_m(uv, pano, 1.6)
    assert p[0] == pytest.approx([1.6, 0.0], abs=1e-12)
    assert np.isnan(p[1]).all()  # above the horizon: no floor point


def analytic_boundaries(width_m, length_m, height_m, cam_xy, yaw_deg, h_c, n=720, size=(1024, 512)):
    """Exact (unquantised) boundary pixels of a box room: rays against the room's planes.

    The room is ``[-W/2, W/2] x [-L/2, L/2]`` rotated by *yaw_deg* about the camera; the camera
    stands at *cam_xy* of the room frame, *h_c* above the floor.
    """
    pano = Equirectangular(*size)
    lon = np.linspace(-math.pi, math.pi, n, endpoint=False)
    a = math.radians(yaw_deg)
    # ray direction in the room frame
    dx, dy = np.sin(lon + a), np.cos(lon + a)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        tx = np.where(dx > 0, (width_m / 2 - cam_xy[0]) / dx, (-width_m / 2 - cam_xy[0]) / dx)
        ty = np.where(dy > 0, (length_m / 2 - cam_xy[1]) / dy, (-length_m / 2 - cam_xy[1]) / dy)
    d = np.minimum(
        np.where(np.isfinite(tx) & (tx > 0), tx, np.inf), np.where(np.isfinite(ty) & (ty > 0), ty, np.inf)
    )
    floor = pano.pixels_of_lonlat(np.stack([lon, -np.arctan2(h_c, d)], 1))
    ceiling = pano.pixels_of_lonlat(np.stack([lon, np.arctan2(height_m - h_c, d)], 1))
    return Boundaries(floor, ceiling, *size, source="analytic")


@settings(max_examples=25, deadline=None)
@given(
    width=st.floats(0.8, 15.0),
    length_factor=st.floats(1.2, 4.0),
    height=st.floats(2.2, 9.0),
    fx=st.floats(-0.4, 0.4),
    fy=st.floats(-0.4, 0.4),
    yaw=st.floats(-44.0, 44.0),
    h_c=st.floats(1.0, 2.0),
)
def test_exact_boundaries_give_the_box_back(width, length_factor, height, fx, fy, yaw, h_c):
    length = width * length_factor
    b = analytic_boundaries(width, length, height, (fx * width, fy * length), yaw, h_c)
    lay = estimate_layout(b, h_c, estimate_tilt=False)
    assert lay.width_m == pytest.approx(width, rel=1e-3)
    assert lay.length_m == pytest.approx(length, rel=1e-3)
    assert lay.height_m == pytest.approx(height, rel=1e-3)
    assert lay.camera_ceiling_m == pytest.approx(height - h_c, rel=1e-3)
    assert len(lay.walls) == 4
    # the inverse: the room height gives the camera height back
    inv = estimate_layout(b, room_height_m=height, estimate_tilt=False)
    assert inv.camera_height_m == pytest.approx(h_c, rel=1e-3)


def test_tilt_estimate_stays_level_for_a_level_camera():
    b = analytic_boundaries(3.0, 12.0, 2.8, (0.4, -1.0), 10.0, 1.6)
    lay = estimate_layout(b, 1.6)
    assert abs(lay.pitch_deg) < 0.05 and abs(lay.roll_deg) < 0.05
    assert lay.width_m == pytest.approx(3.0, rel=1e-3) and lay.yaw_deg == pytest.approx(-10.0, abs=0.05)


def test_only_side_walls_seen_gives_width_but_no_length():
    b = analytic_boundaries(2.0, 60.0, 3.0, (0.3, 0.0), 0.0, 1.6)
    keep = np.abs(b.floor_uv[:, 1] - 255.5) > 8  # drop the far, near-horizon end walls
    lay = estimate_layout(
        Boundaries(b.floor_uv[keep], b.ceiling_uv[keep], 1024, 512), 1.6, estimate_tilt=False
    )
    assert lay.width_m == pytest.approx(2.0, rel=1e-3)
    assert math.isnan(lay.length_m)


def test_no_ceiling_points_gives_nan_height_but_the_walls():
    b = analytic_boundaries(2.0, 10.0, 3.0, (0.0, 0.0), 0.0, 1.6)
    lay = estimate_layout(Boundaries(b.floor_uv, np.zeros((0, 2)), 1024, 512), 1.6)
    assert lay.width_m == pytest.approx(2.0, rel=1e-3) and math.isnan(lay.height_m)
    assert 0.0 < lay.confidence <= 0.5  # the ceiling counts 0 when absent
    with pytest.raises(CamrangeError, match="ceiling"):
        estimate_layout(Boundaries(b.floor_uv, np.zeros((0, 2)), 1024, 512), room_height_m=3.0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"camera_height_m": float("nan")}, "positive"),
        ({"camera_height_m": -1.0}, "positive"),
        ({"camera_height_m": None}, "exactly one"),
        ({"camera_height_m": 1.6, "room_height_m": 3.0}, "exactly one"),
        ({"camera_height_m": 1.6, "room_height_m": math.inf}, "positive"),
    ],
)
def test_bad_heights(kwargs, match):
    b = analytic_boundaries(2.0, 10.0, 3.0, (0.0, 0.0), 0.0, 1.6)
    with pytest.raises(CamrangeError, match=match):
        estimate_layout(b, **kwargs)


def test_bad_boundaries():
    with pytest.raises(CamrangeError, match="2:1"):
        Boundaries(np.zeros((1, 2)), np.zeros((0, 2)), 1000, 512)
    with pytest.raises(CamrangeError, match="no floor"):
        estimate_layout(Boundaries(np.zeros((0, 2)), np.zeros((0, 2)), 1024, 512), 1.6)
    above = np.stack([np.arange(50.0), np.full(50, 100.0)], 1)  # all above the horizon
    with pytest.raises(CamrangeError):
        estimate_layout(Boundaries(above, np.zeros((0, 2)), 1024, 512), 1.6)


# --------------------------------------------------------------------------- rendered zones of the paper


@pytest.fixture(scope="module")
def rendered_zones():
    return {z: (w, h, pw, ph, render_zone(w, h)) for z, (w, h, pw, ph) in zones().items()}


def test_zones_from_the_label_mask_within_1_pct_and_10x_better_than_the_paper(rendered_zones):
    for zone, (w, h, paper_w, paper_h, rend) in rendered_zones.items():
        lay = estimate_layout(boundaries_from_mask(rend.labels), CAMERA_HEIGHT_M)
        err_w, err_h = abs(lay.width_m / w - 1), abs(lay.height_m / h - 1)
        assert err_w < 0.01 and err_h < 0.01, (zone, lay.width_m, lay.height_m)
        # the paper's means (Table 5) are 4-14 % off; the geometric method is at least 10x closer
        assert err_w < abs(paper_w / w - 1) / 10 and err_h < abs(paper_h / h - 1) / 10, zone
        assert lay.confidence > 0.9
        # 20 m corridors, end walls 8 and 12 m away: the length is within 2 % at 1024 px
        assert lay.length_m == pytest.approx(20.0, rel=0.02)
        x_cam = 0.15 * w  # wall distances: left and right of the camera
        side = sorted(
            d
            for d, wall in zip(lay.wall_distances_m, lay.walls, strict=True)
            if abs(abs(wall.bearing_deg) - 90) < 5
        )
        assert side == pytest.approx(sorted([w / 2 - x_cam, w / 2 + x_cam]), rel=0.01)


def test_zones_from_the_automatic_finder(rendered_zones):
    for zone in (1, 4, 6):
        w, h, _, _, rend = rendered_zones[zone]
        b = find_boundaries(rend.image)
        lay = estimate_layout(b, CAMERA_HEIGHT_M)
        assert lay.width_m == pytest.approx(w, rel=0.01), zone
        assert lay.height_m == pytest.approx(h, rel=0.01), zone
        assert b.confidence > 0.5 and lay.confidence > 0.5


def test_room_height_gives_the_camera_height(rendered_zones):
    _, h, _, _, rend = rendered_zones[3]
    lay = estimate_layout(boundaries_from_mask(rend.labels), room_height_m=h)
    assert lay.camera_height_m == pytest.approx(CAMERA_HEIGHT_M, rel=0.01)
    assert lay.camera_ceiling_m == pytest.approx(h - CAMERA_HEIGHT_M, rel=0.01)


@pytest.mark.parametrize(("w", "h"), [(3.7, 2.95), (14.0, 6.15)])  # zones 4 and 6 (the widest)
def test_tilted_camera_is_levelled_from_the_boundaries(w, h):
    rend = render_zone(w, h, pitch_deg=3.0, roll_deg=-2.0)
    b = boundaries_from_mask(rend.labels)
    lay = estimate_layout(b, CAMERA_HEIGHT_M)
    assert lay.pitch_deg == pytest.approx(3.0, abs=0.1) and lay.roll_deg == pytest.approx(-2.0, abs=0.1)
    assert lay.width_m == pytest.approx(w, rel=0.01) and lay.height_m == pytest.approx(h, rel=0.01)
    auto = estimate_layout(find_boundaries(rend.image), CAMERA_HEIGHT_M)  # the finder levels it too
    assert auto.width_m == pytest.approx(w, rel=0.01) and auto.height_m == pytest.approx(h, rel=0.01)
    flat = estimate_layout(b, CAMERA_HEIGHT_M, estimate_tilt=False)
    assert abs(flat.height_m / h - 1) > 3 * abs(lay.height_m / h - 1)  # ignoring the tilt costs accuracy


def test_doors_windows_and_an_object_do_not_break_the_fit():
    w, h = 2.75, 2.4  # zone 3
    rend = render_zone(
        w,
        h,
        doors=(Opening("left", 3.0), Opening("far", 0.0)),
        windows=(Opening("right", -2.0, 1.2, 1.0, 1.0),),
        objects=(Box((0.9, 5.0), (0.5, 0.5, 1.0)),),
    )
    lay = estimate_layout(boundaries_from_mask(rend.labels), CAMERA_HEIGHT_M)
    assert lay.width_m == pytest.approx(w, rel=0.01) and lay.height_m == pytest.approx(h, rel=0.01)
    # the automatic finder sees the window sills and door edges as edges too; the convex-room
    # check drops the fake walls they make (a sill line lies behind its own wall)
    auto = estimate_layout(find_boundaries(rend.image), CAMERA_HEIGHT_M)
    assert auto.width_m == pytest.approx(w, rel=0.01) and auto.height_m == pytest.approx(h, rel=0.01)
    assert len(auto.walls) == 4


def test_mask_boundaries_sit_on_pixel_edges():
    m = np.full((4, 8), LABEL_IDS["wall"], np.uint8)
    m[3, :] = LABEL_IDS["ground"]
    m[0, :] = LABEL_IDS["ceiling"]
    m[1:3, 5] = LABEL_IDS["object"]  # an occluded column gives no point
    b = boundaries_from_mask(m)
    assert sorted(set(b.floor_uv[:, 0].tolist())) == [0, 1, 2, 3, 4, 6, 7]
    assert set(b.floor_uv[:, 1].tolist()) == {2.5} and set(b.ceiling_uv[:, 1].tolist()) == {0.5}
    with pytest.raises(CamrangeError, match="2:1"):
        boundaries_from_mask(np.zeros((4, 4), np.uint8))
    with pytest.raises(CamrangeError, match="no floor"):
        boundaries_from_mask(np.full((4, 8), LABEL_IDS["wall"], np.uint8))


def test_picture_draws_on_a_copy(rendered_zones):
    *_, rend = rendered_zones[2]
    b = boundaries_from_mask(rend.labels)
    lay = estimate_layout(b, CAMERA_HEIGHT_M)
    before = rend.image.copy()
    pic = draw_layout(rend.image, b, lay)
    assert np.array_equal(rend.image, before) and pic.shape == rend.image.shape
    fit_floor, _ = predicted_boundaries(lay, *PANO)
    # the fitted floor boundary lies on the mask's boundary (within a pixel)
    ok = np.isfinite(fit_floor).all(axis=1)
    row_of = {int(u): v for u, v in b.floor_uv}
    diffs = [abs(v - row_of[round(u)]) for u, v in fit_floor[ok] if round(u) in row_of]
    assert np.median(diffs) < 0.5 and len(diffs) > 500
    assert (np.all(pic == (0, 200, 0), axis=-1)).sum() > 0 or (np.abs(pic.astype(int) - before).sum() > 0)


# --------------------------------------------------------------------------- annotations


def test_layoutmp3d_example_gives_the_annotated_heights_back():
    path = data_path("pano", "layoutmp3d_example", "example.json")
    ann = read_layout_json(path)
    assert ann.coords_error_px < 0.01  # y-up / -z-forward convention reproduces the stored pano coords
    lay = estimate_layout(ann.boundaries, 2.8)  # cameraHeight 2.8 in the file
    assert lay.height_m == pytest.approx(4.88, rel=0.01)  # layoutHeight 4.88
    assert lay.camera_ceiling_m == pytest.approx(2.08, rel=0.01)  # cameraCeilingHeight 2.08
    # the walls are the annotation's planes: |d| of planeEquation
    assert sorted(lay.wall_distances_m) == pytest.approx(sorted(ann.wall_distances_m), rel=1e-6)
    inv = estimate_layout(ann.boundaries, room_height_m=4.88)
    assert inv.camera_height_m == pytest.approx(2.8, rel=0.01)


def test_panoannotator_demo():
    ann = read_layout_json(data_path("pano", "lgt_demo", "demo.json"))
    assert ann.coords_error_px < 0.01
    lay = estimate_layout(ann.boundaries, 1.6)  # cameraHeight 1.6, layoutHeight 2.98
    assert lay.height_m == pytest.approx(2.9809624, rel=0.01)
    assert len(lay.walls) == 6 and lay.width_m == pytest.approx(2.8476, rel=1e-3)  # x from -0.81 to 2.04


def test_csv_points_round_trip(tmp_path, rendered_zones):
    w, _, _, _, rend = rendered_zones[5]
    b = boundaries_from_mask(rend.labels)
    path = tmp_path / "points.csv"
    with open(path, "w", newline="") as fh:
        out = csv.writer(fh)
        out.writerow(["u", "v", "kind"])
        out.writerows([(u, v, "floor") for u, v in b.floor_uv] + [(u, v, "ceiling") for u, v in b.ceiling_uv])
    again = read_boundaries(path, *PANO)
    assert np.array_equal(again.floor_uv, b.floor_uv) and again.source == "csv"
    lay = estimate_layout(again, CAMERA_HEIGHT_M)
    assert lay.width_m == pytest.approx(w, rel=0.01)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("a,b\n1,2\n", "u,v,kind"),
        ("u,v,kind\n1,2,wall\n", ":2: kind"),
        ("u,v,kind\n1,x,floor\n", ":2: u and v"),
        ("u,v,kind\n1,9999,floor\n", "outside"),
    ],
)
def test_bad_csv(tmp_path, text, match):
    path = tmp_path / "p.csv"
    path.write_text(text)
    with pytest.raises(CamrangeError, match=match):
        read_boundary_csv(path, *PANO)


@pytest.mark.parametrize(
    ("doc", "match"),
    [
        ("not json", "not JSON"),
        (json.dumps({"layoutHeight": 3}), "cameraHeight"),
        (json.dumps({"cameraHeight": 1.6, "layoutHeight": 1.0}), "exceed"),
        (json.dumps({"cameraHeight": 1.6, "layoutHeight": 3.0, "layoutPoints": {"points": []}}), "three"),
    ],
)
def test_bad_layout_json(tmp_path, doc, match):
    path = tmp_path / "l.json"
    path.write_text(doc)
    with pytest.raises(CamrangeError, match=match):
        read_layout_json(path)
    with pytest.raises(CamrangeError, match=r"\.json"):
        read_boundaries(tmp_path / "l.txt", *PANO)


def test_nan_boundary_points_are_ignored():
    b = analytic_boundaries(2.0, 10.0, 3.0, (0.2, 1.0), 0.0, 1.6)
    floor = b.floor_uv.copy()
    ceiling = b.ceiling_uv.copy()
    floor[::7] = np.nan
    ceiling[::5] = np.nan
    lay = estimate_layout(Boundaries(floor, ceiling, 1024, 512), 1.6)
    assert lay.width_m == pytest.approx(2.0, rel=1e-3) and lay.height_m == pytest.approx(3.0, rel=1e-3)
    assert not lay.floor_inliers[::7].any()  # a NaN point is never an inlier


@pytest.mark.parametrize(
    ("pano", "camera_height_m", "true_height_m"),
    [(("layoutmp3d_example", "example.jpg"), 2.8, 4.88), (("lgt_demo", "demo.png"), 1.6, 2.98)],
)
def test_automatic_finder_is_unsure_where_it_is_wrong_on_real_rooms(pano, camera_height_m, true_height_m):
    # the finder assumes walls plainer than their boundaries (README, Limits); on the
    # two annotated real rooms (cluttered) its room height is off, and then its
    # confidence must say so: a wrong size never comes with a confident score
    image = cv2.imread(str(data_path("pano", *pano)))
    try:
        lay = estimate_layout(find_boundaries(image, camera_height_m), camera_height_m)
    except CamrangeError:  # no wall fitted at all is an equally honest answer
        return
    if abs(lay.height_m / true_height_m - 1) > 0.05:
        assert lay.confidence < 0.3, (lay.height_m, lay.confidence)
