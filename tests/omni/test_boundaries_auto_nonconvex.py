"""The automatic finder's room search on non-convex (L-shaped) rooms: steps between parallel walls."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from camrange.camera import Equirectangular
from camrange.omni._manhattan import outline_path
from camrange.omni.boundaries import find_boundaries
from camrange.omni.layout import estimate_layout
from camrange.omni.layout_io import read_layout_json
from tests.conftest import data_path

PANO = Equirectangular(1024, 512)
# an L in the Manhattan frame (unit camera height, yaw 0): the back side steps from y = -0.5 (near,
# x < -0.2) to y = -1.25 (far, x > -0.2) with the joining wall x = -0.2 between them
WALLS = [(1, -0.5), (1, -1.25), (0, -1.5), (1, 0.55), (0, 1.85)]
L_POLYGON = np.array([(-0.2, -1.25), (-0.2, -0.5), (-1.5, -0.5), (-1.5, 0.55), (1.85, 0.55), (1.85, -1.25)])
EDGE_WALL = [-1, 0, 2, 3, 4, 1]  # polygon edge i (corner i to i + 1) -> wall index; -1 the joining wall


def column_of(x: float, y: float) -> float:
    return float(PANO.pixels_of_lonlat(np.array([math.atan2(x, y), 0.0]))[0])


def true_path() -> np.ndarray:
    """(W,) the polygon edge each column's ray meets first, as wall indices (ray casting)."""
    u = np.arange(PANO.width, dtype=np.float64)
    lon = PANO.lonlat(np.stack([u, np.full_like(u, 255.5)], axis=1))[:, 0]
    ray = np.stack([np.sin(lon), np.cos(lon)], axis=1)
    a, e = L_POLYGON, np.roll(L_POLYGON, -1, axis=0) - L_POLYGON
    best, path = np.full(u.size, np.inf), np.full(u.size, -1)
    for i in range(a.shape[0]):
        den = ray[:, 0] * -e[i, 1] + ray[:, 1] * e[i, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (a[i, 0] * -e[i, 1] + a[i, 1] * e[i, 0]) / den
            s = (ray[:, 0] * a[i, 1] - ray[:, 1] * a[i, 0]) / den
        hit = (np.abs(den) > 1e-12) & (t > 0) & (s >= 0) & (s <= 1) & (t < best)
        best, path = np.where(hit, t, best), np.where(hit, i, path)
    return np.array(EDGE_WALL)[path]


def test_a_step_between_parallel_walls_gets_its_joining_wall():
    # the edges of a joining wall seen nearly edge-on are too steep to support it: the dynamic
    # programme steps straight from the near wall to the far one (here at the near wall's corner)
    path = true_path()
    joining = path == -1
    path[joining] = 1
    lab, joins, mids, inferred = outline_path(path, WALLS, PANO, 0.0, 16)
    assert len(joins) == 1
    (ax, x0) = joins[0]
    assert ax == 0 and x0 == pytest.approx(-0.2, abs=0.01)  # the corner (-0.2, -0.5), within a column
    assert mids == [pytest.approx(-0.875)]
    # its columns: between the corners (-0.2, -0.5) and (-0.2, -1.25), as ray casting says (+-1 column)
    lo, hi = sorted((column_of(-0.2, -0.5), column_of(-0.2, -1.25)))
    assert np.flatnonzero(inferred).min() == pytest.approx(lo, abs=1.0)
    assert np.flatnonzero(inferred).max() == pytest.approx(hi, abs=1.0)
    assert (inferred ^ joining).sum() <= 2
    assert np.all(lab[inferred] == len(WALLS))  # the joining wall's index follows the walls'
    assert np.array_equal(lab[~inferred], path[~inferred])


def test_a_wall_seen_through_an_opening_is_dropped_and_a_box_is_left_alone():
    # a door in the front wall y = 0.55 shows a wall 3 camera heights away: the front wall is seen on
    # both sides of the perpendicular from the camera, so no joining wall can be seen: an opening
    path = true_path()
    path[path == -1] = 1
    walls = [*WALLS, (1, 3.0)]
    door = np.arange(540, 580)
    path[door] = len(walls) - 1
    lab, joins, _, inferred = outline_path(path, walls, PANO, 0.0, 16)
    assert len(joins) == 1 and np.all(lab[door] == -1)
    # a box: no step, the path comes back unchanged (the plain room search as before)
    box = np.where(path == 0, 1, path)
    box[door] = 3
    lab, joins, _, inferred = outline_path(box, WALLS, PANO, 0.0, 16)
    assert joins == [] and not inferred.any() and np.array_equal(lab, box)


def test_the_l_shaped_real_room_is_measured_whole():
    # Reference: demo.png's own annotation (shared/data/pano/lgt_demo/demo.json, LGT-Net's corners),
    # `camrange layout demo.png --camera-height-m 1.6 --corners demo.json`: width 2.848, length 5.271,
    # height 2.981 m. Before, the room search returned one wall a side, a convex box: width 1.578 m
    # (-44.6 %); now the step on the back side gets its joining wall and the fit outlines the L (+1.0 %).
    path = data_path("pano", "lgt_demo", "demo.png")
    ann = read_layout_json(path.with_suffix(".json"))
    truth = estimate_layout(ann.boundaries, ann.camera_height_m)
    b = find_boundaries(cv2.imread(str(path)), ann.camera_height_m)
    lay = estimate_layout(b, ann.camera_height_m)
    assert lay.footprint_m is not None
    assert lay.width_m == pytest.approx(truth.width_m, rel=0.05)
    assert lay.length_m == pytest.approx(truth.length_m, rel=0.05)
    assert lay.height_m == pytest.approx(truth.height_m, rel=0.03)
    assert 0.3 < b.confidence < 0.7
