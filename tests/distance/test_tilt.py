"""Boxes of a rolled camera: the turned face inside an axis-aligned box (camrange.distance.tilt)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from camrange.camera import Camera, Fisheye, FovLinear, Pinhole, Pose
from camrange.camera.pose import rotation_ground_from_camera
from camrange.distance import estimate_distances
from camrange.distance.tilt import MAX_TILT_DEG, axis_lean, axis_tilt, pinhole_tilt, turned_face

PIN = Pinhole(700.0, 700.0, 639.5, 359.5, 1280, 720)


def _face_box(camera: Camera, lateral: float, forward: float, width_m: float, height_m: float) -> list[float]:
    """The box of an upright rectangle standing on the ground, square to the camera's heading."""
    h = camera.pose.height_m
    corners = np.array(
        [[lateral + dx, forward, z - h] for dx in (-width_m / 2, width_m / 2) for z in (0.0, height_m)]
    )
    uv = camera.model.project(corners @ camera.pose.rotation)
    return [uv[:, 0].min() + 0.5, uv[:, 1].min() + 0.5, uv[:, 0].max() + 0.5, uv[:, 1].max() + 0.5]


@settings(max_examples=80, deadline=None)
@given(
    roll=st.floats(-10.0, 10.0),
    lateral=st.floats(-3.0, 3.0),
    forward=st.floats(3.0, 30.0),
    width=st.floats(0.05, 2.5),
    height=st.floats(0.5, 2.0),
    n=st.sampled_from([1, 9]),  # the scalar engine (a few boxes) and the vectorised one
)
def test_a_face_seen_by_a_rolled_level_camera_gives_back_its_range_exactly(
    roll, lateral, forward, width, height, n
) -> None:
    """Closed form: with no pitch a face square to the heading is parallel to the image plane,
    so its image is the face turned by the roll; size and ground plane give back its range."""
    cam = Camera(PIN, Pose(1.5, roll_deg=roll), class_heights_m={"face": (height, 0.0)})
    box = _face_box(cam, lateral, forward, width, height)
    if not (2 < box[0] and box[2] < PIN.width - 3 and 2 < box[1] and box[3] < PIN.height - 3):
        return
    boxes, names = [box] * n, ["face"] * n
    size = estimate_distances(cam, boxes, names, method="size")
    assert size.distance_size_m[0] == pytest.approx(math.hypot(lateral, forward), rel=1e-9)
    for poi in ("bottom_center", "nearest_corner"):  # any point of the bottom edge is at `forward`
        pos = estimate_distances(cam, boxes, names, method="position", poi=poi)
        assert pos.forward_m[0] == pytest.approx(forward, rel=1e-9), poi
        assert abs(pos.lateral_m[0] - lateral) <= width / 2 + 1e-9


def test_the_rolled_box_bias_is_gone_on_a_fence_of_the_paper() -> None:
    """The navigation-aid paper's fence (1.42 x 0.86 m) at 8 m, camera 1.5 m high, 3 deg down, 4 deg roll.

    Read as its box, the size distance was 10 % short and the ground-plane one 3 % short.
    """
    cam = Camera(PIN, Pose(1.5, pitch_deg=3.0, roll_deg=4.0), class_heights_m={"fence": (0.86, 0.0)})
    box = _face_box(cam, 0.5, 8.0, 1.42, 0.86)
    r = estimate_distances(cam, [box], ["fence"], method="fused")
    true_m = math.hypot(0.5, 8.0)
    assert r.distance_size_m[0] == pytest.approx(true_m, rel=2e-3)
    assert r.distance_position_m[0] == pytest.approx(true_m, rel=2e-3)
    level = Camera(PIN, Pose(1.5, pitch_deg=3.0), class_heights_m={"fence": (0.86, 0.0)})
    old = estimate_distances(level, [box], ["fence"], method="size").distance_size_m[0]  # the box as is
    assert old < 0.92 * true_m


@pytest.mark.parametrize(
    "model",
    [
        PIN,
        Pinhole(700.0, 700.0, 639.5, 359.5, 1280, 720, k1=-0.3, k2=0.1),
        Fisheye.from_fov("equisolid", 180.0, 1000, 1000),
        FovLinear(60.0, 45.0, 640, 480),
    ],
    ids=["pinhole", "distorted", "fisheye", "fov_linear"],
)
@pytest.mark.parametrize("pitch_deg", [-5.0, 0.0, 3.0, 20.0])
def test_a_level_camera_has_no_tilt_and_a_rolled_one_its_roll(model, pitch_deg) -> None:
    """Roll 0: exactly 0 for every lens (so a level camera's distances are as before)."""
    level = rotation_ground_from_camera(math.radians(pitch_deg), 0.0, 0.0)
    assert axis_tilt(model, level) == 0.0
    rolled = rotation_ground_from_camera(math.radians(pitch_deg), math.radians(4.0), 0.0)
    fx_over_fy = 1.0 if not isinstance(model, FovLinear) else (640 / 60.0) / (480 / 45.0)
    expected = -math.tan(math.radians(4.0)) / fx_over_fy  # the horizon rises to the right
    if isinstance(model, Fisheye):
        expected = 0.0  # one tilt does not hold across a fisheye's view: its boxes are read as they are
    assert axis_tilt(model, rolled) == pytest.approx(expected, rel=1e-3)


def test_beyond_the_largest_tilt_nothing_is_corrected() -> None:
    steep = rotation_ground_from_camera(0.0, math.radians(MAX_TILT_DEG + 1.0), 0.0)
    assert pinhole_tilt(700.0, 700.0, tuple(steep[2])) == 0.0
    assert pinhole_tilt(700.0, 700.0, (0.0, 0.0, 1.0)) == 0.0  # looking straight down: undefined
    assert pinhole_tilt(700.0, 700.0, (0.0, 1.0, 0.0)) == 0.0  # upside down


@settings(max_examples=100, deadline=None)
@given(
    a=st.floats(0.0, 300.0),
    b=st.floats(5.0, 300.0),
    psi_deg=st.floats(-30.0, 30.0),
)
def test_turned_face_inverts_the_box_of_a_turned_rectangle(a, b, psi_deg) -> None:
    psi = math.radians(psi_deg)
    c, s = math.cos(psi), abs(math.sin(psi))
    w, h = 2 * (a * c + b * s), 2 * (a * s + b * c)
    got_a, got_b, _, _ = turned_face(np.array([w]), np.array([h]), math.tan(psi), np.array([-math.tan(psi)]))
    if a * s <= h / 4:  # within the clip on the inset (a quarter of the box's height)
        assert got_a[0] == pytest.approx(a, abs=1e-6 * (a + b))
        assert got_b[0] == pytest.approx(b, abs=1e-6 * (a + b))
    else:
        assert got_a[0] * s == pytest.approx(h / 4)


def test_a_thin_pole_has_no_face_and_keeps_its_box() -> None:
    """A box no wider than its axis' lean: nothing to take off, whatever the pitch."""
    cam = Camera(PIN, Pose(1.5, pitch_deg=15.0, roll_deg=3.0), class_heights_m={"pole": (2.0, 0.0)})
    box = _face_box(cam, 2.5, 6.0, 0.0, 2.0)
    box[2] = max(box[2], box[0] + 1e-9)
    lean = axis_lean(
        PIN, cam.pose.rotation, np.array([[(box[0] + box[2]) / 2 - 0.5, (box[1] + box[3]) / 2 - 0.5]])
    )
    a, _, _, _ = turned_face(np.array([box[2] - box[0]]), np.array([box[3] - box[1]]), -0.0524, lean)
    assert a[0] == pytest.approx(0.0, abs=1e-6)
    r = estimate_distances(cam, [box], ["pole"], method="size")
    assert r.distance_size_m[0] == pytest.approx(math.hypot(2.5, 6.0), rel=1e-9)


def test_upright_roll_decides_what_is_turned_and_a_fitted_roll_turns_nothing() -> None:
    """``upright_roll_deg=0``: the boxes are read as they are, whatever the pose's (fitted) roll."""
    from camrange.distance import size_distances

    cam = Camera(PIN, Pose(1.5, pitch_deg=3.0, roll_deg=4.0), class_heights_m={"fence": (0.86, 0.0)})
    box = np.array([_face_box(cam, 0.5, 8.0, 1.42, 0.86)])
    as_is = estimate_distances(cam, box, ["fence"], method="size", upright_roll_deg=0.0)
    x1, y1, x2, y2 = box[0]
    u = (x1 + x2) / 2 - 0.5
    expected = size_distances(cam, np.array([[u, y1 - 0.5]]), np.array([[u, y2 - 0.5]]), np.array([0.86]))
    assert as_is.distance_size_m[0] == pytest.approx(expected[0], rel=1e-12)
    turned = estimate_distances(cam, box, ["fence"], method="size", upright_roll_deg=4.0)
    assert (
        turned.distance_size_m[0] == estimate_distances(cam, box, ["fence"], method="size").distance_size_m[0]
    )
    for bad in (math.nan, 180.0, 1e6):  # as Pose.roll_deg
        with pytest.raises(ValueError, match="upright_roll_deg must be within"):
            estimate_distances(cam, box, ["fence"], upright_roll_deg=bad)


def test_self_calibration_of_a_rolled_camera_reads_its_turned_boxes() -> None:
    """Fences and people seen 4 deg rolled, 3 deg down; the file knows the roll, not the pitch."""
    from camrange.distance import estimate_pitch

    truth = Camera(PIN, Pose(1.5, pitch_deg=3.0, roll_deg=4.0))
    boxes = [_face_box(truth, x, d, 1.42, 0.86) for x, d in ((-2.0, 6.0), (1.0, 9.0), (2.5, 14.0))]
    boxes += [_face_box(truth, x, d, 0.45, 1.68) for x, d in ((-1.0, 7.0), (1.5, 11.0))]
    names = ["fence"] * 3 + ["person"] * 2
    start = truth.with_pose(truth.pose.replace(pitch_deg=0.0))
    fit = estimate_pitch(start, boxes, names)
    assert fit.pitch_deg == pytest.approx(3.0, abs=0.02)
    assert fit.residual_rms < 2e-3


def test_a_fitted_roll_turns_the_boxes_only_when_it_is_the_cameras() -> None:
    """``selfcal_roll``: a walker's rolled camera ("camera") against a road's sideways tilt ("ground")."""
    from camrange.distance import estimate_pitch

    truth = Camera(PIN, Pose(1.5, pitch_deg=3.0, roll_deg=4.0))
    places = ((-2.0, 6.0), (1.0, 9.0), (2.5, 14.0), (-3.0, 11.0))
    boxes = [_face_box(truth, x, d, 1.42, 0.86) for x, d in places]
    boxes += [_face_box(truth, x, d, 0.45, 1.68) for x, d in ((-1.0, 7.0), (1.5, 11.0))]
    names = ["fence"] * 4 + ["person"] * 2
    level = truth.with_pose(Pose(1.5))
    camera_roll = estimate_pitch(level, boxes, names, fit_roll=True, selfcal_roll="camera")
    assert camera_roll.pitch_deg == pytest.approx(3.0, abs=0.02)
    assert camera_roll.roll_deg == pytest.approx(4.0, abs=0.1)  # the 10 deg roll prior pulls a little
    assert camera_roll.upright_roll_deg == camera_roll.roll_deg
    ground = estimate_pitch(level, boxes, names, fit_roll=True)  # the default: the boxes as they are
    assert ground.upright_roll_deg == 0.0
    assert ground.residual_rms > 5 * camera_roll.residual_rms
    with pytest.raises(ValueError, match="selfcal_roll"):
        estimate_pitch(level, boxes, names, selfcal_roll="wall")


def test_the_papers_models_read_the_box_as_it_is() -> None:
    """``position_model="paper"`` is eq. 4-6 and eq. 11 literally: no turned-face reading."""
    from camrange.distance import size_distances

    cam = Camera(PIN, Pose(1.5, roll_deg=4.0), class_heights_m={"fence": (0.86, 0.0)})
    box = np.array([_face_box(cam, 0.5, 8.0, 1.42, 0.86)])
    paper = estimate_distances(cam, box, ["fence"], method="size", position_model="paper")
    x1, y1, x2, y2 = box[0]
    u = (x1 + x2) / 2 - 0.5
    eq11 = size_distances(
        cam, np.array([[u, y1 - 0.5]]), np.array([[u, y2 - 0.5]]), np.array([0.86]), "paper"
    )
    assert paper.distance_size_m[0] == pytest.approx(eq11[0], rel=1e-12)  # f H / h_px of the whole box


def test_measure_warns_about_a_roll_beyond_what_a_box_can_tell(tmp_path, cli):
    """Measured: 6 rendered streets rolled 38 deg give fused AbsRel 0.27 (0.027 at 30 deg)."""
    import cv2

    from camrange.camera import save_camera

    image = tmp_path / "street.png"
    cv2.imwrite(str(image), np.zeros((720, 1280, 3), np.uint8))
    for roll, warned in ((MAX_TILT_DEG, False), (38.0, True), (-38.0, True)):
        cam = save_camera(Camera(PIN, Pose(1.5, roll_deg=roll)), tmp_path / "cam.json")
        code, _, err = cli("measure", image, "--camera", cam, "--detector", "synth:")
        assert code == 0
        assert ("a box no longer tells an upright object's top and bottom" in err) is warned, err
        assert len(err.strip().splitlines()) == int(warned)


def test_wide_lenses_read_their_boxes_as_they_are():
    """A rolled panorama: one tilt does not hold across it (at a bearing of 90 deg under a 10 deg roll,
    the turned-face reading put a face 8 m away at 13.6 m by its size; read as is the box gives 8 m)."""
    from camrange.camera import Equirectangular

    pano = Equirectangular(2048, 1024)
    cam = Camera(pano, Pose(1.5, roll_deg=10.0), class_heights_m={"face": (1.0, 0.0)})
    # a 1.4 x 1 m face 8 m to the right, facing the camera (the plane x = 8)
    corners = np.array([[8.0, y, z - 1.5] for y in (-0.7, 0.7) for z in (0.0, 1.0)])
    uv = pano.project(corners @ cam.pose.rotation)
    box = [[uv[:, 0].min() + 0.5, uv[:, 1].min() + 0.5, uv[:, 0].max() + 0.5, uv[:, 1].max() + 0.5]]
    r = estimate_distances(cam, box, ["face"], method="size")
    assert r.distance_size_m[0] == pytest.approx(8.0, rel=0.01)  # the turned-face reading gave 13.6 m
    assert axis_tilt(pano, cam.pose.rotation) == 0.0
