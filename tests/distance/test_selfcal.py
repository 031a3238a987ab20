"""Pitch/height self-calibration from boxes of known classes."""

from __future__ import annotations

import numpy as np
import pytest

from camrange.camera import Camera, Pinhole, Pose
from camrange.distance import (
    CLASS_HEIGHTS_M,
    SELFCAL_CHOICES,
    estimate_distances,
    estimate_pitch,
    estimate_pose,
    selfcal_fits,
)
from camrange.errors import CamrangeError

PIN = Pinhole(720.0, 720.0, 639.5, 359.5, 1280, 720)


def _simulate(truth: Camera, rng: np.random.Generator, n: int, noise_px: float = 0.5):
    """Boxes of people and cars (heights drawn from the priors) seen by *truth*."""
    names, boxes = [], []
    while len(boxes) < n:
        name = ["person", "car"][len(boxes) % 2]
        prior = CLASS_HEIGHTS_M[name]
        height = rng.normal(prior.mean_m, prior.sd_m)
        lateral, forward = rng.uniform(-6, 6), rng.uniform(4, 40)
        h = truth.pose.height_m
        pts = np.array([[lateral, forward, -h], [lateral, forward, height - h]])
        (u_b, v_b), (u_t, v_t) = truth.model.project(pts @ truth.pose.rotation)
        half = 0.25 * (v_b - v_t)
        u = (u_b + u_t) / 2 + 0.5
        box = np.array([u - half, v_t + 0.5, u + half, v_b + 0.5]) + rng.normal(0, noise_px, 4)
        if box[0] > 2 and box[1] > 2 and box[2] < PIN.width - 2 and box[3] < PIN.height - 2:
            boxes.append(box)
            names.append(name)
    return np.array(boxes), names


def test_recovers_3_degree_pitch() -> None:
    rng = np.random.default_rng(3)
    truth = Camera(PIN, Pose(1.5, pitch_deg=3.0))
    boxes, names = _simulate(truth, rng, 40)
    level = Camera(PIN, Pose(1.5))
    before = estimate_distances(level, boxes, names, method="position")
    fit = estimate_pitch(level, boxes, names)
    assert fit.pitch_deg == pytest.approx(3.0, abs=0.3)
    assert fit.n_used == 40 and fit.height_m == 1.5
    assert fit.camera.pose.pitch_deg == fit.pitch_deg and fit.residual_rms < 0.2
    after = estimate_distances(fit.camera, boxes, names, method="position")
    truth_r = estimate_distances(truth, boxes, names, method="position")
    err_before = np.nanmedian(np.abs(before.distance_m / truth_r.distance_m - 1))
    err_after = np.nanmedian(np.abs(after.distance_m / truth_r.distance_m - 1))
    assert err_after < 0.3 * err_before


def test_robust_to_wrong_classes_and_fits_height() -> None:
    rng = np.random.default_rng(7)
    truth = Camera(PIN, Pose(1.8, pitch_deg=-2.0))
    boxes, names = _simulate(truth, rng, 60, noise_px=0.3)
    names[:5] = ["bus"] * 5  # five boxes with a wrong label (far too tall a prior)
    fit = estimate_pitch(Camera(PIN, Pose(1.8)), boxes, names)  # known height, pitch only
    assert fit.pitch_deg == pytest.approx(-2.0, abs=0.3)
    start = Camera(PIN, Pose(1.5))  # wrong height: fit both
    fit_h = estimate_pitch(start, boxes, names, fit_height=True)
    assert fit_h.pitch_deg == pytest.approx(-2.0, abs=0.5)
    assert fit_h.height_m == pytest.approx(1.8, rel=0.1)


def test_needs_known_boxes() -> None:
    cam = Camera(PIN, Pose(1.5))
    with pytest.raises(CamrangeError, match="at least 1"):
        estimate_pitch(cam, [[10.0, 10.0, 50.0, 90.0]], ["zebra"])
    with pytest.raises(CamrangeError, match="at least 2"):
        estimate_pitch(cam, [[600.0, 300.0, 640.0, 400.0]], ["person"], fit_height=True)
    with pytest.raises(CamrangeError, match="at least 2"):
        estimate_pitch(cam, [[600.0, 300.0, 640.0, 400.0]], ["person"], fit_roll=True)
    with pytest.raises(CamrangeError, match="at least 3"):
        boxes = [[600.0, 300.0, 640.0, 400.0], [100.0, 300.0, 140.0, 400.0]]
        estimate_pitch(cam, boxes, ["person"] * 2, fit_roll=True, fit_height=True)


def test_fits_roll_from_boxes_across_the_image() -> None:
    """A camera rolled 3 deg: pitch only is biased by it; pitch + roll recovers both."""
    rng = np.random.default_rng(11)
    truth = Camera(PIN, Pose(1.5, pitch_deg=2.0, roll_deg=3.0))
    boxes, names = _simulate(truth, rng, 40, noise_px=0.3)
    start = Camera(PIN, Pose(1.5))
    fit = estimate_pitch(start, boxes, names, fit_roll=True)
    assert fit.roll_deg == pytest.approx(3.0, abs=0.3) and fit.camera.pose.roll_deg == fit.roll_deg
    assert fit.pitch_deg == pytest.approx(2.0, abs=0.3)
    truth_r = estimate_distances(truth, boxes, names, method="position").distance_m
    errors = {}
    for label, cam in (("pitch", estimate_pitch(start, boxes, names).camera), ("pitch_roll", fit.camera)):
        got = estimate_distances(cam, boxes, names, method="position").distance_m
        errors[label] = np.nanmedian(np.abs(got / truth_r - 1))
    assert errors["pitch_roll"] < 0.3 * errors["pitch"], errors
    # with the height too (boxes at 4-40 m)
    fit_h = estimate_pitch(Camera(PIN, Pose(1.3)), boxes, names, fit_roll=True, fit_height=True)
    assert fit_h.roll_deg == pytest.approx(3.0, abs=0.5) and fit_h.height_m == pytest.approx(1.5, rel=0.1)


def test_roll_held_near_its_start_where_the_boxes_cannot_tell() -> None:
    """Boxes all in the centre column say nothing of the roll: the weak prior keeps the start."""
    truth = Camera(PIN, Pose(1.5, pitch_deg=2.0))
    boxes = []
    for d in (6.0, 9.0, 14.0):
        pts = np.array([[0.0, d, -1.5], [0.0, d, CLASS_HEIGHTS_M["person"].mean_m - 1.5]])
        (u_b, v_b), (_, v_t) = truth.model.project(pts @ truth.pose.rotation)
        half = 0.25 * (v_b - v_t)
        boxes.append([u_b + 0.5 - half, v_t + 0.5, u_b + 0.5 + half, v_b + 0.5])
    fit = estimate_pitch(Camera(PIN, Pose(1.5, roll_deg=1.0)), boxes, ["person"] * 3, fit_roll=True)
    assert fit.roll_deg == pytest.approx(1.0, abs=0.5)
    assert fit.pitch_deg == pytest.approx(2.0, abs=0.2)


@pytest.mark.parametrize(
    ("choice", "flags"),
    [
        ("pitch", {"fit_roll": False, "fit_height": False}),
        ("pitch_height", {"fit_roll": False, "fit_height": True}),
        ("pitch_roll", {"fit_roll": True, "fit_height": False}),
        ("pitch_roll_height", {"fit_roll": True, "fit_height": True}),
    ],
)
def test_selfcal_choices(choice, flags) -> None:
    assert selfcal_fits(choice) == flags
    assert choice in SELFCAL_CHOICES


@pytest.mark.parametrize("bad", ["none", "roll", ""])
def test_selfcal_fits_refuses_what_fits_nothing(bad) -> None:
    with pytest.raises(ValueError, match="selfcal"):
        selfcal_fits(bad)


def test_estimate_pose_drops_roll_then_height_when_the_boxes_are_too_few() -> None:
    rng = np.random.default_rng(5)
    truth = Camera(PIN, Pose(1.5, pitch_deg=2.0, roll_deg=3.0))
    boxes, names = _simulate(truth, rng, 3, noise_px=0.2)
    start = Camera(PIN, Pose(1.5))
    for n, choice, reduced, roll_fitted in (
        (3, "pitch_roll_height", False, True),  # three boxes: all three parameters
        (2, "pitch_roll_height", True, False),  # two: pitch and height, the roll dropped
        (2, "pitch_roll", False, True),
        (1, "pitch_roll", True, False),  # one: the pitch only
    ):
        got = estimate_pose(start, boxes[:n], names[:n], choice)
        assert got is not None
        fit, was_reduced = got
        assert was_reduced is reduced, (n, choice)
        assert (fit.roll_deg != 0.0) is roll_fitted, (n, choice, fit.roll_deg)
    assert estimate_pose(start, boxes[:0], [], "pitch") is None
    with pytest.raises(ValueError, match="selfcal"):
        estimate_pose(start, boxes, names, "none")


def test_a_start_beyond_the_search_bounds_starts_on_them_and_a_fit_there_is_flagged():
    """A camera file rolled 60 deg (or pitched 89.5) with a roll fit: least_squares refused the start."""
    from camrange.camera import Camera, Pinhole, Pose
    from camrange.distance import estimate_pitch

    cam = Camera(Pinhole(700.0, 700.0, 639.5, 359.5, 1280, 720), Pose(1.6, roll_deg=60.0))
    # people 6-14 m away as that camera sees them: the roll the search can reach stops at 45 deg
    boxes = [[535.5, 508.1, 684.7, 581.6], [661.4, 296.6, 780.7, 355.4], [705.3, 228.1, 790.5, 270.1]]
    boxes.append([617.3, 355.3, 816.2, 453.3])
    fit = estimate_pitch(cam, boxes, ["person"] * 4, fit_roll=True)
    assert fit.roll_deg == pytest.approx(45.0) and fit.at_bound == ("roll_deg",)
    steep = cam.with_pose(Pose(1.6, pitch_deg=89.5))
    assert abs(estimate_pitch(steep, boxes, ["person"] * 4).pitch_deg) <= 89.0
    person = [[600.0, 300.0, 640.0, 420.0]]
    assert estimate_pitch(cam.with_pose(Pose(1.6)), person, ["person"]).at_bound == ()


@pytest.mark.parametrize(
    "xyxy, names, error, match",
    [
        ([600.0, 300.0, 640.0, 420.0], ["person"], ValueError, r"xyxy: expected shape \(N, 4\), got \(4,\)"),
        ([[600.0, 300.0, 640.0, 420.0] * 2], ["person"] * 2, ValueError, r"xyxy: expected shape"),
        ([[600.0, 300.0, 640.0, 420.0]], "person", TypeError, "class_names: expected a sequence"),
        ([[600.0, 300.0, 640.0, 420.0]], ["person", "car"], ValueError, "class_names: expected 1 names"),
    ],
)
def test_estimate_pitch_refuses_what_estimate_distances_refuses(xyxy, names, error, match):
    cam = Camera(PIN, Pose(1.6))
    with pytest.raises(error, match=match):
        estimate_pitch(cam, xyxy, names)
    with pytest.raises(error, match=match):
        estimate_distances(cam, xyxy, names)
