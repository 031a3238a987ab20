"""The automatic boundary finder on cluttered rooms: furniture in front of walls, real annotated panoramas."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from camrange.camera import Camera, Equirectangular, Pose
from camrange.camera.pose import rotation_ground_from_camera
from camrange.omni._manhattan import _points as manhattan_points
from camrange.omni._manhattan import candidates as edge_candidates
from camrange.omni._manhattan import (
    ceiling_ratios,
    floor_below_ceiling,
    manhattan_rotation,
    segment_normals,
)
from camrange.omni.boundaries import _vertical_gradient, find_boundaries
from camrange.omni.layout import estimate_layout
from camrange.omni.layout_io import read_layout_json
from camrange.synth import Box, Corridor, render
from tests.conftest import data_path

CAMERA_HEIGHT_M = 1.6
PANO = Equirectangular(1024, 512)


def bench_room():
    """A 4 x 6 m room, 3 m high, a 0.5 m high bench along the left wall (true sizes: the scene's own)."""
    room = Corridor(4.0, 3.0, 6.0, objects=(Box((-1.7, 0.0), (0.6, 5.0, 0.5)),))
    return render(room, Camera(PANO, Pose(CAMERA_HEIGHT_M)), position_m=(0.2, 0.3)).image


def test_a_bench_in_front_of_a_wall_does_not_move_the_wall():
    # the first edge below the horizon is the bench's top: the old finder put the left wall 0.85 m
    # too far (width +21 %, height +9 %, confidence 0.76); the ceiling edge above the bench is clean
    b = find_boundaries(bench_room(), CAMERA_HEIGHT_M)
    lay = estimate_layout(b, CAMERA_HEIGHT_M)
    assert lay.width_m == pytest.approx(4.0, rel=0.01)
    assert lay.length_m == pytest.approx(6.0, rel=0.01)
    assert lay.height_m == pytest.approx(3.0, rel=0.01)
    assert b.confidence > 0.7


def test_the_hidden_floor_boundary_is_placed_under_the_ceiling_edge():
    b = find_boundaries(bench_room(), CAMERA_HEIGHT_M)
    # columns behind the bench (left wall: bearing -90 deg, column 256) have a floor point on the wall line
    u = b.floor_uv[:, 0]
    near = b.floor_uv[np.abs(u - 256) < 40]
    assert near.shape[0] > 40
    lay = estimate_layout(b, CAMERA_HEIGHT_M)
    left = [w for w in lay.walls if abs(w.bearing_deg + 90) < 5]
    assert len(left) == 1 and left[0].distance_m == pytest.approx(2.2, rel=0.01)  # 2 m half-width + 0.2 m


def test_floor_below_ceiling_closed_form():
    pano = Equirectangular(360, 180)
    # ceiling edge 45 deg up straight ahead; with k = 0.5 the wall is 0.5 camera heights away,
    # so the floor edge is atan(1 / 0.5) = 63.43 deg down
    uv = pano.pixels_of_lonlat(np.array([[0.0, math.pi / 4]]))
    out = floor_below_ceiling(uv, 0.5, pano, rotation_ground_from_camera(0.0, 0.0))
    lon, lat = pano.lonlat(out)[0]
    assert lon == pytest.approx(0.0, abs=1e-9)
    assert lat == pytest.approx(-math.atan(2.0), abs=1e-9)
    nan = floor_below_ceiling(np.array([[np.nan, np.nan]]), 0.5, pano, rotation_ground_from_camera(0.0, 0.0))
    assert np.isnan(nan).all()


@pytest.mark.parametrize(("pitch_deg", "roll_deg"), [(3.0, -2.0), (0.0, 0.0), (-4.0, 1.0)])
def test_line_directions_give_the_camera_tilt(pitch_deg, roll_deg):
    cam = Camera(PANO, Pose(CAMERA_HEIGHT_M, pitch_deg, roll_deg))
    image = render(Corridor(3.7, 2.95, 20.0), cam, position_m=(0.5, 2.0)).image
    pitch, roll, yaw = manhattan_rotation(*segment_normals(cv2.cvtColor(image, cv2.COLOR_BGR2GRAY), PANO))
    assert math.degrees(pitch) == pytest.approx(pitch_deg, abs=0.5)
    assert math.degrees(roll) == pytest.approx(roll_deg, abs=0.5)
    assert math.degrees(yaw) == pytest.approx(0.0, abs=1.0)  # the corridor runs along the camera's axis


def test_the_ceiling_ratio_is_among_the_candidates():
    # k = camera-ceiling / camera-floor distance = (3.0 - 1.6) / 1.6 for the bench room
    image = bench_room()
    grad = _vertical_gradient(image)
    (fr, fw), (cr, cw) = edge_candidates(grad, 4.0, 25)
    level = rotation_ground_from_camera(0.0, 0.0)
    qf = manhattan_points(fr, PANO, level, 0.0, up=False)
    qc = manhattan_points(cr, PANO, level, 0.0, up=True)
    ks = ceiling_ratios(qf, fw, qc, cw)
    assert min(abs(k / (1.4 / 1.6) - 1) for k in ks) < 0.02


# --------------------------------------------------------------------------- real panoramas

# Reference: the rooms' own annotations (shared/data/pano/*/*.json, LayoutMP3D / PanoAnnotator corners),
# measured with `camrange layout PANO --camera-height-m H --corners JSON`: example.jpg width 6.472,
# length 10.830, height 4.880 m (camera 2.8 m); demo.png width 2.848, length 5.271, height 2.981 m
# (camera 1.6 m). Before the room hypotheses the finder said height 6.02 m and 1.65 m.
REAL = [
    (("layoutmp3d_example", "example.jpg"), {"height_m": 0.03, "width_m": 0.20, "length_m": 0.20}),
    # L-shaped: the room search adds the joining wall of the step and the fit outlines the L, width
    # 2.876 m (+1.0 %; before, a convex room, 1.578 m): tests/omni/test_boundaries_auto_nonconvex.py
    (("lgt_demo", "demo.png"), {"height_m": 0.03, "length_m": 0.05}),
]


@pytest.mark.parametrize(("pano", "tolerance"), REAL, ids=["layoutmp3d_example", "lgt_demo"])
def test_real_rooms_are_measured_roughly_right(pano, tolerance):
    path = data_path("pano", *pano)
    ann = read_layout_json(path.with_suffix(".json"))
    truth = estimate_layout(ann.boundaries, ann.camera_height_m)
    b = find_boundaries(cv2.imread(str(path)), ann.camera_height_m)
    lay = estimate_layout(b, ann.camera_height_m)
    for key, rel in tolerance.items():
        assert getattr(lay, key) == pytest.approx(getattr(truth, key), rel=rel), key
    # cluttered rooms: about half the columns agree with the room, and the confidence says so
    assert 0.3 < b.confidence < 0.7
