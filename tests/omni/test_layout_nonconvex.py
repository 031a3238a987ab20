"""Non-convex rooms in the dense layout fit: an L, a recess, and the lines that must still be dropped.

The boundaries are built analytically from a known room outline: at each bearing the first wall
the horizontal ray meets is at ``d``; its floor corner ``(d, -h_c)`` and ceiling corner
``(d, H - h_c)`` are projected into the panorama (one point per column, as a label mask gives them).
The reference values are the outlines' own coordinates, written beside each test: the
perpendicular distances of their wall lines and the sides of their bounding boxes (the convention of
``--corners``: the narrower side is the width).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from camrange.camera import Equirectangular
from camrange.camera.pose import rotation_ground_from_camera
from camrange.omni.layout import Boundaries, estimate_layout

H_C = 1.5  # camera above the floor (m)
ROOM_H = 2.7  # floor to ceiling (m)
YAW_DEG = 20.0  # the room's forward axis, degrees right of the panorama centre


def turned(outline_m, yaw_deg=YAW_DEG):
    """Room-frame corners ``(x, y)`` turned so that the room's +y axis has bearing *yaw_deg*."""
    a = math.radians(yaw_deg)
    x, y = np.asarray(outline_m, dtype=np.float64).T
    return np.stack([x * math.cos(a) + y * math.sin(a), -x * math.sin(a) + y * math.cos(a)], axis=1)


def first_hit_m(outline_m, bearing):
    """Horizontal distance along each bearing (rad) to the first edge of the closed outline."""
    ray = np.stack([np.sin(bearing), np.cos(bearing)], axis=1)
    a = np.asarray(outline_m, dtype=np.float64)
    e = np.roll(a, -1, axis=0) - a
    d = np.full(bearing.shape, np.inf)
    for k in range(a.shape[0]):  # a_k + s e_k = t ray: Cramer's rule
        det = ray[:, 1] * e[k, 0] - ray[:, 0] * e[k, 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (a[k, 1] * e[k, 0] - a[k, 0] * e[k, 1]) / det
            s = (ray[:, 0] * a[k, 1] - ray[:, 1] * a[k, 0]) / det
        hit = (np.abs(det) > 1e-12) & (t > 0) & (s >= 0) & (s <= 1)
        d = np.where(hit, np.minimum(d, t), d)
    return d


def dense_boundaries(outline_m, width=1024, pitch_deg=0.0, roll_deg=0.0, floor_at=None):
    """Boundaries of the room *outline_m* (ground frame, camera at the origin), one point per column.

    *floor_at* replaces the floor distance at some bearings (a sill, a floor pattern, a door): a
    function ``(bearing, d) -> d``; the ceiling stays on the walls.
    """
    pano = Equirectangular(width, width // 2)
    bearing = (np.arange(width) + 0.5) / width * 2 * np.pi - np.pi
    d = first_hit_m(outline_m, bearing)
    floor_d = d if floor_at is None else floor_at(bearing, d)
    rot = rotation_ground_from_camera(math.radians(pitch_deg), math.radians(roll_deg))
    out = []
    for dist, z in ((floor_d, -H_C), (d, ROOM_H - H_C)):
        ground = np.stack([dist * np.sin(bearing), dist * np.cos(bearing), np.full_like(dist, z)], axis=-1)
        out.append(pano.project(ground @ rot))  # ground -> camera is the transpose
    return Boundaries(out[0], out[1], width, width // 2, "dense")


def wall_set(layout):
    """(K, 2): (bearing deg in [-180, 180), distance m) of each fitted wall, sorted."""
    rows = [((w.bearing_deg + 180.0) % 360.0 - 180.0, w.distance_m) for w in layout.walls]
    return np.array(sorted(rows, key=lambda r: (round(r[0], 1), r[1])))


def expected_walls(lines):
    """*lines*: (room-frame normal bearing deg, distance m) -> the same turned by YAW_DEG, sorted."""
    return np.array(sorted(((b + YAW_DEG + 180.0) % 360.0 - 180.0, d) for b, d in lines))


def same_corners(found, expected, atol):
    """Every expected corner has one found corner within *atol* (m), and as many of them."""
    dist = np.hypot(*(np.asarray(found)[:, None, :] - np.asarray(expected)[None, :, :]).transpose(2, 0, 1))
    return found.shape == expected.shape and bool(np.all(dist.min(axis=0) < atol))


# An L: the 5 x 4 m rectangle x in [-1.5, 3.5], y in [-1, 3] without its corner x > 1.5, y > 1.5.
# Seen from (0, 0), both walls at the inner corner (1.5, 1.5) face the camera.
L_ROOM = [(-1.5, -1.0), (3.5, -1.0), (3.5, 1.5), (1.5, 1.5), (1.5, 3.0), (-1.5, 3.0)]
# room-frame normal bearing (0 = +y, 90 = +x) and distance of each wall line of the L
L_LINES = [(-90.0, 1.5), (90.0, 3.5), (90.0, 1.5), (180.0, 1.0), (0.0, 3.0), (0.0, 1.5)]


def test_an_l_shaped_room_keeps_both_parallel_walls_and_measures_its_bounding_box():
    # old fit: the convex part only (the wall y = 1.5 in front of y = 3, x = 1.5 in front of x = 3.5
    # dropped the farther ones): width 2.5, length 3.0; the bounding box of the L is 5 x 4 m
    lay = estimate_layout(dense_boundaries(turned(L_ROOM)), H_C)
    np.testing.assert_allclose(wall_set(lay), expected_walls(L_LINES), atol=1e-4)
    assert (lay.width_m, lay.length_m, lay.height_m) == pytest.approx((4.0, 5.0, ROOM_H), abs=1e-4)
    assert lay.yaw_deg == pytest.approx(YAW_DEG, abs=1e-4)
    assert lay.footprint_m is not None and same_corners(lay.footprint_m, turned(L_ROOM), 1e-4)
    assert lay.floor_inliers.mean() == 1.0 and lay.confidence == pytest.approx(1.0)


def test_an_l_shaped_room_seen_by_a_tilted_camera():
    # pitch 3 deg, roll -2 deg (as benchmarks/layout_zones.py tilts its camera): the walls are
    # levelled first, then outlined; the same 5 x 4 m box
    lay = estimate_layout(dense_boundaries(turned(L_ROOM), pitch_deg=3.0, roll_deg=-2.0), H_C)
    assert (lay.pitch_deg, lay.roll_deg) == pytest.approx((3.0, -2.0), abs=0.01)
    assert (lay.width_m, lay.length_m, lay.height_m) == pytest.approx((4.0, 5.0, ROOM_H), rel=2e-3)
    assert lay.footprint_m is not None and len(lay.walls) == 6


# A 4 x 4.5 m room x in [-2, 2], y in [-1.5, 3] with a 1.6 m wide, 1.5 m deep recess in the far
# wall (x in [-0.8, 0.8] out to y = 4.5): the far wall y = 3 is seen on both sides of it.
RECESS_ROOM = [
    (-2.0, -1.5),
    (2.0, -1.5),
    (2.0, 3.0),
    (0.8, 3.0),
    (0.8, 4.5),
    (-0.8, 4.5),
    (-0.8, 3.0),
    (-2.0, 3.0),
]
RECESS_LINES = [(-90.0, 2.0), (90.0, 2.0), (180.0, 1.5), (0.0, 3.0), (0.0, 4.5), (-90.0, 0.8), (90.0, 0.8)]


def test_a_room_with_a_recess_seen_whole_counts_the_recess():
    # old fit: the recess's back wall (behind y = 3) and its sides (in front of x = +-2) dropped:
    # length 4.5; with the recess the bounding box is 4 x 6 m
    lay = estimate_layout(dense_boundaries(turned(RECESS_ROOM)), H_C)
    np.testing.assert_allclose(wall_set(lay), expected_walls(RECESS_LINES), atol=1e-4)
    assert (lay.width_m, lay.length_m) == pytest.approx((4.0, 6.0), abs=1e-4)
    assert lay.footprint_m is not None and same_corners(lay.footprint_m, turned(RECESS_ROOM), 1e-4)


def test_a_box_room_is_measured_as_before():
    # the 4 x 5 m rectangle x in [-1.5, 2.5], y in [-2, 3]: four walls, width 4, length 5, no footprint
    box = [(-1.5, -2.0), (2.5, -2.0), (2.5, 3.0), (-1.5, 3.0)]
    lay = estimate_layout(dense_boundaries(turned(box)), H_C)
    np.testing.assert_allclose(
        wall_set(lay), expected_walls([(-90.0, 1.5), (90.0, 2.5), (180.0, 2.0), (0.0, 3.0)]), atol=1e-4
    )
    assert (lay.width_m, lay.length_m, lay.height_m) == pytest.approx((4.0, 5.0, ROOM_H), abs=1e-4)
    assert lay.footprint_m is None


# A corridor 2 m wide and 20 m long: x in [-0.6, 1.4], y in [-8, 12]
CORRIDOR = [(-0.6, -8.0), (1.4, -8.0), (1.4, 12.0), (-0.6, 12.0)]
CORRIDOR_LINES = [(-90.0, 0.6), (90.0, 1.4), (180.0, 8.0), (0.0, 12.0)]


def right_wall_replaced(line_x):
    """``floor_at`` putting the floor boundary on x = *line_x* where the ray meets x = 1.4 for y in [1, 3]."""
    a = math.radians(YAW_DEG)

    def floor_at(bearing, d):
        b = bearing - a  # the room-frame bearing
        x, y = d * np.sin(b), d * np.cos(b)
        return np.where((np.abs(x - 1.4) < 1e-9) & (y >= 1.0) & (y <= 3.0), line_x / np.sin(b), d)

    return floor_at


@pytest.mark.parametrize(
    ("line_x", "what"),
    [
        (1.1, "a sill line 0.3 m in front of the right wall, 2 m of it"),
        (1.9, "the floor of the next room through a door, 0.5 m behind the right wall"),
    ],
)
def test_a_corridor_drops_a_line_in_front_of_or_behind_a_wall(line_x, what):
    # the floor boundary follows x = line_x while the right wall x = 1.4 runs from y = 1 to y = 3
    # (no joining wall is seen: the line is parallel to the wall on both sides of it); the
    # corridor is measured as without it: width 2.0, length 20.0, its four walls
    b = dense_boundaries(turned(CORRIDOR), floor_at=right_wall_replaced(line_x))
    lay = estimate_layout(b, H_C, estimate_tilt=False)
    np.testing.assert_allclose(wall_set(lay), expected_walls(CORRIDOR_LINES), atol=1e-4, err_msg=what)
    assert (lay.width_m, lay.length_m) == pytest.approx((2.0, 20.0), abs=1e-4), what
    assert lay.footprint_m is None
    # levelling the camera as well: the line's points under the wall's ceiling edge tip the
    # camera by a few thousandths of a degree (the far end walls 8 and 12 m away move by up to
    # 0.25 m, as before this fit knew non-convex rooms), but the line is still dropped
    lay = estimate_layout(b, H_C)
    assert len(lay.walls) == 4 and lay.footprint_m is None, what
    assert lay.width_m == pytest.approx(2.0, abs=2e-3), what


def test_a_door_reveal_shallower_than_a_step_is_not_part_of_the_corridor():
    # a 0.9 m wide door recessed 0.25 m into the right wall, straight across from the camera
    # (y in [-0.45, 0.45]): both reveals are seen, but 0.25 m is 0.17 camera heights, under the
    # 0.2 a non-convex room's shortest wall needs; the corridor stays 2.0 m wide (2048 columns, so
    # that each reveal has the 8 points of a wall)
    door = [(1.4, -0.45), (1.65, -0.45), (1.65, 0.45), (1.4, 0.45)]
    corridor = CORRIDOR[:2] + door + CORRIDOR[2:]
    lay = estimate_layout(dense_boundaries(turned(corridor), width=2048), H_C)
    assert (lay.width_m, lay.length_m) == pytest.approx((2.0, 20.0), abs=1e-4)
    assert lay.footprint_m is None
    # the same recess 0.5 m deep (0.33 camera heights) is a recess of the room: 2.5 m across
    deep = [(1.4, -0.45), (1.9, -0.45), (1.9, 0.45), (1.4, 0.45)]
    lay = estimate_layout(dense_boundaries(turned(CORRIDOR[:2] + deep + CORRIDOR[2:]), width=2048), H_C)
    assert (lay.width_m, lay.length_m) == pytest.approx((2.5, 20.0), abs=1e-4)


def test_an_l_seen_from_its_arm_keeps_the_convex_answer():
    # a limit, kept on purpose: the L of above seen from (2.5, 0.5), in its arm x > 1.5, y < 1.5.
    # The inner corner (1.5, 1.5) hides the wall x = 1.5 (its back faces the camera), so not every
    # joining wall is seen and the points could as well be a door frame's: the fit stays with the
    # convex room as before, walls y = -1, x = -1.5, y = 1.5 and x = 3.5 (1.5, 4.0, 1.0 and 1.0 m
    # from the camera), width 2.5 (y from -1 to 1.5) and length 5.0, no footprint
    lay = estimate_layout(dense_boundaries(turned(np.asarray(L_ROOM) - [2.5, 0.5])), H_C)
    lines = [(180.0, 1.5), (-90.0, 4.0), (0.0, 1.0), (90.0, 1.0)]
    np.testing.assert_allclose(wall_set(lay), expected_walls(lines), atol=1e-4)
    assert (lay.width_m, lay.length_m) == pytest.approx((2.5, 5.0), abs=1e-4)
    assert lay.footprint_m is None
