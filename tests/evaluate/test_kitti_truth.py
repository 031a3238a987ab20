"""KITTI reading and the true distance to the 3D box footprint (closed forms, brute force)."""

from __future__ import annotations

import math
import shutil

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from camrange.camera import read_kitti_calib
from camrange.detect.labels.kitti import read_kitti_label
from camrange.errors import CamrangeError
from camrange.evaluate.kitti import (
    FrameSkipped,
    KittiFrame,
    footprint_distance_m,
    image_size,
    iter_kitti_frames,
    read_kitti_tracking_label,
    true_distance_m,
    visible_mask,
)
from tests.conftest import data_path


def brute_force(center_xz, size_lw, ry, origin_xz, n=4001):
    """Minimum distance from origin to points sampled densely over the rectangle (devkit corner formula)."""
    p, q = np.meshgrid(np.linspace(-0.5, 0.5, n) * size_lw[0], np.linspace(-0.5, 0.5, 3) * size_lw[1])
    p2, q2 = np.meshgrid(np.linspace(-0.5, 0.5, 3) * size_lw[0], np.linspace(-0.5, 0.5, n) * size_lw[1])
    p, q = np.concatenate([p.ravel(), p2.ravel()]), np.concatenate([q.ravel(), q2.ravel()])
    x = center_xz[0] + p * math.cos(ry) + q * math.sin(ry)
    z = center_xz[1] - p * math.sin(ry) + q * math.cos(ry)
    return float(np.min(np.hypot(x - origin_xz[0], z - origin_xz[1])))


@pytest.mark.parametrize(
    ("center", "size", "ry", "origin", "expected"),
    [
        ((0.0, 10.0), (4.0, 2.0), 0.0, (0.0, 0.0), 9.0),  # side on: near long side at z = 9
        ((0.0, 10.0), (4.0, 2.0), math.pi / 2, (0.0, 0.0), 8.0),  # driving away: rear at z = 8
        ((0.0, 10.0), (4.0, 2.0), -math.pi / 2, (0.0, 0.0), 8.0),
        ((0.0, 10.0), (2.0, 2.0), math.pi / 4, (0.0, 0.0), 10.0 - math.sqrt(2.0)),  # corner points at us
        ((3.0, 4.0), (0.0, 0.0), 0.3, (0.0, 0.0), 5.0),  # a point: 3-4-5
        ((5.0, 0.0), (4.0, 2.0), 0.0, (0.0, 0.0), 3.0),  # beside the camera, 5 - l/2
        ((0.0, 0.0), (4.0, 2.0), 1.0, (0.5, 0.2), 0.0),  # camera inside the footprint
        ((0.06, 10.0), (4.0, 2.0), 0.0, (0.06, -0.003), 9.003),  # from camera 2's centre
    ],
)
def test_nearest_point_closed_form(center, size, ry, origin, expected):
    d = footprint_distance_m([center], [size], [ry], origin)
    assert d.shape == (1,)
    assert d[0] == pytest.approx(expected, abs=1e-12)


def test_center_target():
    d = footprint_distance_m([[3.0, 4.0], [0.0, 10.0]], [[4.0, 2.0]] * 2, [0.7, 0.0], target="center")
    assert d.tolist() == [5.0, 10.0]


def test_empty_and_bad_input():
    assert footprint_distance_m(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0)).shape == (0,)
    with pytest.raises(ValueError, match="size_lw_m"):
        footprint_distance_m([[0.0, 1.0]], [[1.0, 1.0], [1.0, 1.0]], [0.0])
    with pytest.raises(ValueError, match="target"):
        footprint_distance_m([[0.0, 1.0]], [[1.0, 1.0]], [0.0], target="middle")  # type: ignore[arg-type]


coord = st.floats(-40, 40, allow_nan=False)
length = st.floats(0.1, 15, allow_nan=False)
angle = st.floats(-math.pi, math.pi, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(coord, st.floats(2, 80), length, length, angle, coord, coord)
def test_nearest_matches_brute_force_and_bounds(cx, cz, length_m, w, ry, ox, oz):
    l = length_m  # noqa: E741
    origin = (ox / 20, oz / 20)
    d = footprint_distance_m([[cx, cz]], [[l, w]], [ry], origin)[0]
    centre = footprint_distance_m([[cx, cz]], [[l, w]], [ry], origin, target="center")[0]
    assert d <= centre + 1e-12
    assert d >= centre - math.hypot(l, w) / 2 - 1e-9
    # the devkit's box is symmetric: turning by pi changes nothing
    assert footprint_distance_m([[cx, cz]], [[l, w]], [ry + math.pi], origin)[0] == pytest.approx(d, abs=1e-9)
    if d > 0:
        assert d == pytest.approx(brute_force((cx, cz), (l, w), ry, origin), abs=max(l, w) / 4000 + 1e-9)


@pytest.mark.data
def test_true_distance_of_a_real_label_from_camera_2():
    # 000000: one pedestrian, h w l = 1.89 0.48 1.20, x y z = 1.84 1.47 8.41, ry = 0.01
    labels = read_kitti_label(data_path("kitti", "object", "label_2", "000000.txt"))
    _, center = read_kitti_calib(data_path("kitti", "object", "calib", "000000.txt"), 1242, 375)
    # c = -K^-1 p4, P2 of calib/000000.txt: fx 707.0493, cx 604.0814, p4 = (45.75831, -0.3454157,
    # 0.004981016): camera 2 is 6 cm left of camera 0
    assert center[0] == pytest.approx(-(45.75831 - 604.0814 * 0.004981016) / 707.0493, rel=1e-6)
    assert center[2] == pytest.approx(-0.004981016)
    d = true_distance_m(labels, center)
    assert d[0] == pytest.approx(brute_force((1.84, 8.41), (1.20, 0.48), 0.01, center[[0, 2]]), abs=1e-3)
    assert true_distance_m(labels, center, "center")[0] == pytest.approx(
        math.hypot(1.84 - center[0], 8.41 - center[2])
    )
    assert 8.0 < d[0] < math.hypot(1.84, 8.41)


@pytest.mark.data
def test_tracking_labels():
    per_frame = read_kitti_tracking_label(data_path("kitti", "tracking", "0001", "label_2", "0001.txt"))
    assert sorted(per_frame) == list(range(31))
    assert sum(len(v) for v in per_frame.values()) == 247  # 463 lines, 216 DontCare
    first = per_frame[0]
    # line "0 0 Car 0 0 -1.983535 776.295323 167.346734 1241 374 1.509920 1.85 4.930564 2.921483 ..."
    assert first.detections.class_name[0] == "Car"
    assert first.detections.xyxy[0].tolist() == pytest.approx([776.295323, 167.346734, 1241.0, 374.0])
    assert first.location_xyz_m[0].tolist() == pytest.approx([2.921483, 1.510843, 6.348542])
    assert first.dimensions_hwl_m[0].tolist() == pytest.approx([1.509920, 1.85, 4.930564])
    assert first.rotation_y_rad[0] == pytest.approx(-1.570796)
    assert visible_mask(first).dtype == bool


@pytest.mark.parametrize(
    ("line", "match"),
    [
        ("0 0 Car 0 0 -1.9 1 2 3 4 1.5 1.8 4.9 2.9 1.5 6.3\n", "expected 17 fields"),
        ("0 0 Bus 0 0 -1.9 1 2 3 4 1.5 1.8 4.9 2.9 1.5 6.3 0.1\n", "unknown KITTI class"),
        (
            "x 0 Car 0 0 -1.9 1 2 3 4 1.5 1.8 4.9 2.9 1.5 6.3 0.1\n",
            "frame must be a whole number in digits, got 'x'",
        ),
        ("0 0 Car 0 0 -1.9 1 2 3 4 1.5 abc 4.9 2.9 1.5 6.3 0.1\n", ":1: w 'abc' is not a number"),
    ],
)
def test_tracking_labels_bad(tmp_path, line, match):
    p = tmp_path / "0001.txt"
    p.write_text(line)
    with pytest.raises(CamrangeError, match=match):
        read_kitti_tracking_label(p)


@pytest.mark.data
def test_image_size_from_png_header_and_by_decoding(tmp_path):
    png = data_path("kitti", "object", "image_2", "000000.png")
    image = cv2.imread(str(png))
    assert image_size(png) == (image.shape[1], image.shape[0])
    jpg = tmp_path / "a.jpg"
    cv2.imwrite(str(jpg), image[:100, :50])
    assert image_size(jpg) == (50, 100)
    bad = tmp_path / "bad.png"
    bad.write_bytes(b"not an image")
    with pytest.raises(CamrangeError, match="not a readable image"):
        image_size(bad)
    with pytest.raises(CamrangeError, match="cannot read image"):
        image_size(tmp_path / "missing.png")


@pytest.mark.data
def test_object_and_tracking_layouts():
    obj = list(iter_kitti_frames(data_path("kitti", "object")))
    assert [f.frame for f in obj] == ["000000", "000001", "000002", "000003", "000004", "000005", "000114"]
    assert all(isinstance(f, KittiFrame) for f in obj)
    trk = list(iter_kitti_frames(data_path("kitti", "tracking", "0001")))
    assert len(trk) == 31 and trk[3].frame == "0001/000003"
    assert all(isinstance(f, KittiFrame) and f.calib_path.name == "0001.txt" for f in trk)


@pytest.mark.data
def test_missing_image_and_calib_are_skipped_with_a_reason(tmp_path):
    src = data_path("kitti", "object")
    root = tmp_path / "object"
    for sub in ("image_2", "label_2", "calib"):
        (root / sub).mkdir(parents=True)
        for name in ("000000", "000001", "000002"):
            ext = "png" if sub == "image_2" else "txt"
            if (sub, name) in {("image_2", "000001"), ("calib", "000002")}:
                continue
            shutil.copy(src / sub / f"{name}.{ext}", root / sub / f"{name}.{ext}")
    frames = list(iter_kitti_frames(root))
    assert isinstance(frames[0], KittiFrame)
    assert isinstance(frames[1], FrameSkipped) and "no image" in frames[1].reason
    assert isinstance(frames[2], FrameSkipped) and "no calib" in frames[2].reason
    # one calib for all frames
    fixed = list(iter_kitti_frames(root, calib=src / "calib" / "000000.txt"))
    assert isinstance(fixed[2], KittiFrame)


def test_not_a_kitti_folder(tmp_path):
    with pytest.raises(CamrangeError, match="not a KITTI"):
        list(iter_kitti_frames(tmp_path))
