"""Size model: eq. 11 and the angular-extent form, priors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from camrange.camera import Camera, Fisheye, Pinhole, Pose
from camrange.distance import CLASS_HEIGHTS_M, class_priors, estimate_distances

PIN = Pinhole(700.0, 700.0, 639.5, 359.5, 1280, 720)


def _project_box(cam: Camera, lateral: float, forward: float, height_m: float, half_w: float = 15.0):
    """Box edges (Detections convention) of a vertical segment standing on the ground."""
    pts = np.array([[lateral, forward, -cam.pose.height_m], [lateral, forward, height_m - cam.pose.height_m]])
    (u_b, v_b), (u_t, v_t) = cam.model.project(pts @ cam.pose.rotation)
    u = (u_b + u_t) / 2
    return [u + 0.5 - half_w, v_t + 0.5, u + 0.5 + half_w, v_b + 0.5]


def test_eq11_level_pinhole_centre_column() -> None:
    # eq. 11: D = f H / h_px; person prior 1.68 m, 100 px tall -> 700 * 1.68 / 100
    cam = Camera(PIN, Pose(1.6))
    box = [600.0, 300.0, 680.0, 400.0]
    for model in ("exact", "paper"):
        r = estimate_distances(cam, [box], ["person"], method="size", position_model=model)
        assert r.distance_size_m[0] == pytest.approx(700 * 1.68 / 100, rel=1e-9)


@pytest.mark.parametrize("pitch", [0.0, 8.0, 20.0])
def test_angular_extent_exact_for_pitched_camera(pitch: float) -> None:
    cam = Camera(PIN, Pose(1.6, pitch_deg=pitch))
    box = _project_box(cam, 2.0, 9.0, 1.68)
    r = estimate_distances(cam, [box], ["person"], method="size")
    assert r.distance_size_m[0] == pytest.approx(math.hypot(2.0, 9.0), rel=1e-7)  # Newton converged
    paper = estimate_distances(cam, [box], ["person"], method="size", position_model="paper")
    if pitch >= 8.0:
        # eq. 11 ignores the foreshortening of a pitched camera (and gives depth, not range)
        assert abs(paper.distance_size_m[0] - math.hypot(2.0, 9.0)) > 0.1


def test_angular_extent_for_fisheye() -> None:
    fish = Fisheye.from_fov("equidistant", 180.0, 1000, 1000)
    cam = Camera(fish, Pose(1.2, pitch_deg=5.0))
    box = _project_box(cam, -4.0, 6.0, 1.68)
    r = estimate_distances(cam, [box], ["Person"], method="size")
    assert r.distance_size_m[0] == pytest.approx(math.hypot(4.0, 6.0), rel=1e-7)


def test_priors_table_aliases_and_user_override() -> None:
    assert CLASS_HEIGHTS_M["car"].mean_m == pytest.approx(1.53)
    assert CLASS_HEIGHTS_M["long_fence"].mean_m == 0.86  # the paper, eq. 13
    assert CLASS_HEIGHTS_M["motorbike"] is CLASS_HEIGHTS_M["motorcycle"]
    for name in (
        "person",
        "pedestrian",
        "cyclist",
        "car",
        "van",
        "truck",
        "bus",
        "bicycle",
        "bench",
        "fire hydrant",
        "stop sign",
        "traffic light",
        "tram",
        "short_fence",
        "pillar",
        "person_sitting",
        "misc",
    ):
        assert name in CLASS_HEIGHTS_M and CLASS_HEIGHTS_M[name].source
    cam = Camera(PIN, Pose(1.6), class_heights_m={"Car": (2.0, 0.1), "kerb": (0.15, 0.01)})
    p = class_priors(cam.class_heights_m)
    assert p["car"].mean_m == 2.0 and p["kerb"].mean_m == 0.15
    box = [600.0, 300.0, 680.0, 400.0]
    r = estimate_distances(cam, [box, box, box], ["CAR", "kerb", "zebra"], method="size")
    np.testing.assert_allclose(r.distance_size_m[:2], [700 * 2.0 / 100, 700 * 0.15 / 100])
    assert np.isnan(r.distance_size_m[2]) and np.isnan(r.distance_m[2])
    # no size estimate for the asked method: not "ok", which promises a finite distance_m, nor
    # "invalid_box" (the box is fine)
    assert str(r.status[2]) == "no_estimate"
    fused = estimate_distances(cam, [box], ["zebra"])  # fused falls back on the position estimate
    assert str(fused.status[0]) == "ok" and np.isfinite(fused.distance_m[0])


def test_size_sigma_closed_form() -> None:
    # relative sigma sqrt((sd/H)^2 + 2 (box_px/h_px)^2)
    cam = Camera(PIN, Pose(1.6))
    r = estimate_distances(cam, [[600.0, 300.0, 680.0, 400.0]], ["car"], method="size")
    rel = math.sqrt((0.14 / 1.53) ** 2 + 2 * (1.0 / 100) ** 2)
    assert r.sigma_size_m[0] == pytest.approx(r.distance_size_m[0] * rel)


CAMERAS = {
    "pinhole": Pinhole(700.0, 700.0, 639.5, 359.5, 1280, 720),
    "distorted": Pinhole(700.0, 700.0, 639.5, 359.5, 1280, 720, k1=-0.2, k2=0.05),
    "fisheye": Fisheye.from_fov("equisolid", 180.0, 1000, 1000),
}


@settings(max_examples=60, deadline=None)
@given(
    name=st.sampled_from(sorted(CAMERAS)),
    pitch=st.floats(-5.0, 25.0),
    roll=st.floats(-5.0, 5.0),
    lateral=st.floats(-4.0, 4.0),
    forward=st.floats(3.0, 40.0),
    height=st.floats(0.5, 3.5),
)
def test_angular_extent_round_trip(name, pitch, roll, lateral, forward, height) -> None:
    # a thin vertical segment of the prior's height: its box gives back its range (any pose and lens)
    cam = Camera(
        CAMERAS[name], Pose(1.5, pitch_deg=pitch, roll_deg=roll), class_heights_m={"pole": (height, 0.0)}
    )
    pts = np.array([[lateral, forward, -1.5], [lateral, forward, height - 1.5]])
    uv = cam.model.project(pts @ cam.pose.rotation)
    assume(np.all(np.isfinite(uv)) and uv[:, 0].min() > 2 and uv[:, 0].max() < cam.width - 3)
    assume(uv[:, 1].min() > 2 and uv[:, 1].max() < cam.height - 3)
    box = [uv[:, 0].min() + 0.5, uv[:, 1].min() + 0.5, uv[:, 0].max() + 0.5, uv[:, 1].max() + 0.5]
    if box[2] - box[0] < 1e-6:  # a zero-width box is invalid: widen it symmetrically
        box[0] -= 1.0
        box[2] += 1.0
    r = estimate_distances(cam, [box], ["pole"], method="size")
    # a rolled lens that bends lines bows the pole: the bulge reads as the width of a
    # turned face (distance.tilt), up to 4e-4 of the range over 4000 random cases
    bent = roll != 0.0 and name != "pinhole"
    assert r.distance_size_m[0] == pytest.approx(math.hypot(lateral, forward), rel=1e-3 if bent else 1e-6)
