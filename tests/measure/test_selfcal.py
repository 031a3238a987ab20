"""``camrange measure --selfcal``: each frame's pitch fitted to its boxes, on rendered streets.

The frames are ray-cast by ``camrange synth street`` with the ``pinhole-640``
camera, 1.5 m high and pitched 3 deg down (exact truth per object); they are
measured with a camera file that says the camera is level, the mistake
self-calibration is for.
"""

from __future__ import annotations

import json
import math
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from camrange.camera import Camera, Pinhole, Pose, load_camera, save_camera
from camrange.detect import Detections
from camrange.measure.selfcal import RunningSelfCal, selfcal_warnings

TRUE_PITCH_DEG = 3.0  # the pinhole-640 preset's pose (README, Synthetic scenes)


TRUE_ROLL_DEG = 4.0  # the rolled street's camera: the same, rolled
FISHEYE_PITCH_DEG = 5.0  # the fisheye preset (180 deg equidistant, 1.5 m), pitched down


def _render(root: Path, camera: str, frames: int = 4) -> tuple[Path, Path, Path]:
    """Render streets with *camera*; (images, truth, a camera file saying it is level)."""
    from camrange.cli import main

    truth = root / "truth"
    args = ["synth", "street", "--camera", camera, "--frames", str(frames), "--seed", "5"]
    assert main([*args, "--classes", "person,pillar,fence", "--out", str(truth)]) == 0
    images = root / "images"
    images.mkdir()
    for png in truth.glob("street_s*[0-9].png"):  # the pictures, not the label/instance masks
        shutil.copy(png, images)
    doc = json.loads(next(truth.glob("*.json")).read_text())
    assert doc["camera"]["pose"]["pitch_deg"] in (TRUE_PITCH_DEG, FISHEYE_PITCH_DEG)
    doc["camera"]["pose"]["pitch_deg"] = doc["camera"]["pose"]["roll_deg"] = 0.0  # the mistake
    level = root / "level.json"
    level.write_text(json.dumps(doc["camera"]))
    return images, truth, level


@pytest.fixture(scope="module")
def street(tmp_path_factory) -> tuple[Path, Path, Path]:
    """(images folder, truth folder, a camera file saying the camera is level)."""
    return _render(tmp_path_factory.mktemp("street"), "pinhole-640")


@pytest.fixture(scope="module")
def rolled_street(tmp_path_factory) -> tuple[Path, Path, Path]:
    """The same streets seen by the camera rolled by TRUE_ROLL_DEG."""
    from camrange.synth.generate import preset_camera

    root = tmp_path_factory.mktemp("rolled")
    camera = preset_camera("pinhole-640")
    rolled = root / "rolled.json"
    save_camera(camera.with_pose(camera.pose.replace(roll_deg=TRUE_ROLL_DEG)), rolled)
    return _render(root, str(rolled))


def _errors(out: Path, truth: Path, key: str) -> np.ndarray:
    """Relative errors of *key* against the truth, rows matched to objects by their boxes."""
    errors = []
    for line in (out / "results.jsonl").read_text().splitlines():
        row = json.loads(line)
        objects = json.loads((truth / (Path(row["source"]).stem + ".json")).read_text())["objects"]
        match = [o for o in objects if np.allclose(o["xyxy"], row["xyxy"], atol=2.0)]
        assert len(match) == 1, (row["xyxy"], [o["xyxy"] for o in objects])
        if row[key] is None:  # no estimate (a bottom beyond the wrong horizon): a miss
            errors.append(math.inf)
        else:
            errors.append(abs(row[key] - match[0]["distance_m"]) / match[0]["distance_m"])
    return np.array(errors)


def test_measure_selfcal_recovers_the_pitch_a_level_camera_file_got_wrong(street, tmp_path, cli):
    images, truth, level = street
    plain, fitted = tmp_path / "plain", tmp_path / "fitted"
    args = ("measure", images, "--camera", level, "--detector", "synth:")
    assert cli(*args, "--out", plain)[0] == 0
    code, stdout, err = cli(*args, "--selfcal", "pitch", "--out", fitted)
    assert code == 0, err
    assert "pitch fitted in 4 frame(s)" in stdout
    # the ground-plane model is the one a wrong pitch ruins (measured: 90 % -> 1.2 % here)
    assert np.median(_errors(plain, truth, "distance_position_m")) > 0.3
    assert np.median(_errors(fitted, truth, "distance_position_m")) < 0.03
    rows = [json.loads(line) for line in (fitted / "results.jsonl").read_text().splitlines()]
    assert all(abs(r["pitch_deg"] - TRUE_PITCH_DEG) < 0.3 for r in rows)
    assert all(r["camera_height_m"] == 1.5 for r in rows)  # not fitted with "pitch"
    plain_rows = [json.loads(line) for line in (plain / "results.jsonl").read_text().splitlines()]
    assert {r["pitch_deg"] for r in plain_rows} == {0.0}  # without --selfcal: the file's pose
    summary = json.loads((fitted / "summary.json").read_text())["selfcal"]
    assert summary["selfcal"] == "pitch" and summary["selfcal_frames"] == 1
    assert summary["n_frames_fitted"] == 4 and summary["n_frames_reduced"] == 0
    assert summary["pitch_deg_min"] <= summary["pitch_deg_mean"] <= summary["pitch_deg_max"]
    assert abs(summary["pitch_deg_mean"] - TRUE_PITCH_DEG) < 0.3
    assert json.loads((plain / "summary.json").read_text())["selfcal"] is None


def test_measure_selfcal_pooled_over_frames_and_in_csv(street, tmp_path, cli):
    images, _, level = street
    code, stdout, err = cli(
        "measure", images, "--camera", level, "--detector", "synth:", "--selfcal", "pitch",
        "--selfcal-frames", "4", "--csv",
    )  # fmt: skip
    assert code == 0, err
    header, *lines = stdout.strip().splitlines()
    names = header.split(",")
    assert names[:6] == ["frame", "time_s", "source", "pitch_deg", "roll_deg", "camera_height_m"]
    pitches = [float(line.split(",")[3]) for line in lines if line.count(",") == len(names) - 1]
    assert pitches and all(abs(p - TRUE_PITCH_DEG) < 0.3 for p in pitches)


def _measure(cli, images: Path, truth: Path, level: Path, out: Path, selfcal: str) -> tuple[float, list]:
    """``camrange measure`` with *selfcal*: the ground-plane model's median error, and the rows."""
    code, _, err = cli(
        "measure", images, "--camera", level, "--detector", "synth:", "--selfcal", selfcal, "--out", out
    )
    assert code == 0, err
    rows = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    return float(np.median(_errors(out, truth, "distance_position_m"))), rows


def test_measure_selfcal_through_a_fisheye(tmp_path, cli):
    """The fit works through any camera model: a 180 deg fisheye pitched 5 deg, its file level."""
    from camrange.synth.generate import preset_camera

    camera = preset_camera("fisheye")
    pitched = tmp_path / "fisheye.json"
    save_camera(camera.with_pose(camera.pose.replace(pitch_deg=FISHEYE_PITCH_DEG)), pitched)
    images, truth, level = _render(tmp_path, str(pitched), frames=2)
    plain, _ = _measure(cli, images, truth, level, tmp_path / "none", "none")
    fitted, rows = _measure(cli, images, truth, level, tmp_path / "pitch", "pitch")
    # benchmarks/selfcal_streets.py, 12 such frames: 220 % -> 1.8 %, pitch 4.86-5.49 deg
    assert plain > 0.5 and fitted < 0.05, (plain, fitted)
    assert all(abs(r["pitch_deg"] - FISHEYE_PITCH_DEG) < 0.3 for r in rows)


def test_measure_selfcal_pitch_roll_on_a_rolled_camera(rolled_street, tmp_path, cli):
    images, truth, level = rolled_street
    pitch_only, rows_p = _measure(cli, images, truth, level, tmp_path / "pitch", "pitch")
    with_roll, rows_r = _measure(cli, images, truth, level, tmp_path / "pitch_roll", "pitch_roll")
    # benchmarks/selfcal_streets.py, 12 frames: 14.0 % -> 4.2 % (the rest: the size model on rolled boxes)
    assert with_roll < 0.5 * pitch_only, (pitch_only, with_roll)
    assert {r["roll_deg"] for r in rows_p} == {0.0}
    assert all(abs(r["roll_deg"] - TRUE_ROLL_DEG) < 1.0 for r in rows_r)


def test_selfcal_roll_camera_reads_the_boxes_as_turned_by_the_fitted_roll(rolled_street, tmp_path, cli):
    """A walker's rolled camera: ``--selfcal-roll camera`` (the fitted roll is the camera's) turns boxes."""
    images, truth, level = rolled_street
    args = ("measure", images, "--camera", level, "--detector", "synth:", "--selfcal", "pitch_roll")
    ground, camera = tmp_path / "ground", tmp_path / "camera"
    assert cli(*args, "--out", ground)[0] == 0
    code, stdout, err = cli(*args, "--selfcal-roll", "camera", "--out", camera)
    assert code == 0 and err == "", err
    assert re.search(r", roll 3\.\d\d to [34]\.\d\d deg;", stdout), stdout  # the summary line's fitted rolls
    # benchmarks/selfcal_streets.py, 12 frames: fused 4.7 -> 2.2 %, ground plane 4.2 -> 1.0 %
    for key in ("distance_m", "distance_size_m"):
        assert np.mean(_errors(camera, truth, key)) < 0.7 * np.mean(_errors(ground, truth, key)), key
    summary = json.loads((camera / "summary.json").read_text())["selfcal"]
    assert summary["selfcal_roll"] == "camera"
    # the fitted roll is summarised as the pitch is (the file said 0)
    assert 3.0 < summary["roll_deg_min"] <= summary["roll_deg_mean"] <= summary["roll_deg_max"] < 5.0
    assert summary["camera_height_m_min"] == summary["camera_height_m_max"] == 1.5  # not fitted
    assert json.loads((ground / "summary.json").read_text())["selfcal"]["selfcal_roll"] == "ground"


def test_selfcal_roll_flag_is_checked_and_said_when_it_does_nothing(street, cli):
    images, _, level = street
    args = ("measure", images, "--camera", level, "--detector", "synth:")
    code, _, err = cli(*args, "--selfcal", "pitch", "--selfcal-roll", "wall")
    assert code == 2 and "--selfcal-roll must be one of ground, camera, got 'wall'" in err
    code, _, err = cli(*args, "--selfcal", "pitch", "--selfcal-roll", "camera")
    assert code == 0 and "--selfcal-roll has no effect without a roll fit" in err
    assert len(err.strip().splitlines()) == 1


def _person_at(truth: Camera, x_m: float, d_m: float, height_m: float = 1.68) -> list[float]:
    """The box of a person *height_m* tall, *d_m* ahead and *x_m* right, as *truth* sees it."""
    h = truth.pose.height_m
    feet, head = np.array([x_m, d_m, -h]), np.array([x_m, d_m, height_m - h])
    (u1, v1), (_, v0) = truth.model.project(np.stack([feet, head]) @ truth.pose.rotation)
    half = 0.2 * (v1 - v0)
    return [u1 - half, v0 + 0.5, u1 + half, v1 + 0.5]


def test_running_selfcal_window_fallbacks_and_summary():
    cam = Camera(Pinhole(700.0, 700.0, 639.5, 359.5, 1280, 720), Pose(1.6))
    truth = cam.with_pose(Pose(1.6, pitch_deg=2.0))
    person = Detections(np.array([_person_at(truth, 0.5, 10.0)]), np.array([0.9]), np.array([0]), ("person",))
    unknown = Detections(np.array([[100.0, 100.0, 200.0, 300.0]]), np.array([0.9]), np.array([0]), ("thing",))
    fits = RunningSelfCal("pitch", n_frames=2)
    assert fits(cam, unknown) is cam and fits.camera is cam  # nothing to fit yet: the file's camera
    assert math.isnan(fits.summary()["pitch_deg_mean"]) and fits.summary()["n_frames_fitted"] == 0
    first = fits(cam, person)
    assert first.pose.pitch_deg == pytest.approx(2.0, abs=0.05) and fits.camera is first
    # the window still holds the person: fitted again from it
    assert fits(cam, unknown).pose.pitch_deg == pytest.approx(2.0, abs=0.05)
    # two frames without it: the window has none, the last fit is kept
    assert fits(cam, unknown) is fits.camera and fits.camera.pose.pitch_deg == pytest.approx(2.0, abs=0.05)
    assert fits.n_fitted == 2 and fits.n_reduced == 0
    # pitch and roll asked, one box: the pitch only, counted as reduced
    one = RunningSelfCal("pitch_roll")
    assert one(cam, person).pose.pitch_deg == pytest.approx(2.0, abs=0.05)
    assert one.n_reduced == 1 and one.summary()["n_frames_reduced"] == 1
    s = fits.summary()
    assert s["n_frames_fitted"] == 2 and s["pitch_deg_min"] <= s["pitch_deg_mean"] <= s["pitch_deg_max"]
    with pytest.raises(ValueError, match="selfcal"):
        RunningSelfCal("none")
    with pytest.raises(ValueError, match="n_frames"):
        RunningSelfCal("pitch", n_frames=0)


def test_running_selfcal_fits_height_too():
    cam = Camera(Pinhole(700.0, 700.0, 639.5, 359.5, 1280, 720), Pose(1.3))
    truth = cam.with_pose(Pose(1.6, pitch_deg=2.0))
    boxes = [_person_at(truth, x, d) for x, d in ((-2.0, 6.0), (1.0, 9.0), (2.5, 14.0), (-1.0, 20.0))]
    people = Detections(np.array(boxes), np.full(4, 0.9), np.zeros(4, int), ("person",))
    fitted = RunningSelfCal("pitch_height")(cam, people)
    assert fitted.pose.pitch_deg == pytest.approx(2.0, abs=0.2)
    assert fitted.pose.height_m == pytest.approx(1.6, rel=0.05)


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--selfcal", "roll"], "--selfcal must be one of none, pitch, pitch_height"),
        (["--selfcal", "pitch", "--selfcal-frames", "0"], "--selfcal-frames must be from 1 to 1000000"),
    ],
)
def test_measure_selfcal_bad_flags_are_one_line_exit_2(tmp_path, cli, flags, message):
    camera_file = tmp_path / "cam.json"
    save_camera(Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(1.5)), camera_file)
    image = tmp_path / "x.png"
    import cv2

    cv2.imwrite(str(image), np.zeros((480, 640, 3), np.uint8))
    code, _, err = cli("measure", image, "--camera", camera_file, "--detector", "synth:", *flags)
    assert code == 2 and err.strip().splitlines() == [f"camrange: {err.strip().split(': ', 1)[1]}"]
    assert message in err
    assert load_camera(camera_file).pose.pitch_deg == 0.0  # nothing written back


def test_birdseye_range_is_the_fitted_poses(street, tmp_path, monkeypatch):
    """With --selfcal, each bird's-eye view draws the effective range its rows' in_range used."""
    import camrange.viz.birdseye as viz
    from camrange.detect import make_detector
    from camrange.distance.effective_range import camera_effective_range_m
    from camrange.measure.run import MeasureOptions, measure_source
    from camrange.measure.sources import open_source
    from camrange.measure.writers import open_writer

    images, _, level = street
    drawn: list[tuple[float, float]] = []
    real = viz.birdseye

    def recording(*args, **kwargs):
        drawn.append(kwargs["effective_range_m"])
        return real(*args, **kwargs)

    monkeypatch.setattr(viz, "birdseye", recording)
    camera = load_camera(level)
    writer = open_writer(tmp_path / "rows.jsonl")
    options = MeasureOptions(selfcal="pitch")
    measure_source(open_source(images), camera, make_detector("synth:"), writer, options, out_dir=tmp_path)
    writer.close()
    pitch_of_frame: dict[str, float] = {}
    for line in (tmp_path / "rows.jsonl").read_text().splitlines():
        row = json.loads(line)
        pitch_of_frame.setdefault(row["source"], row["pitch_deg"])
    assert len(drawn) == len(pitch_of_frame) == 4
    for pitch, shown in zip(pitch_of_frame.values(), drawn, strict=True):  # both in frame order
        assert shown == camera_effective_range_m(camera.with_pose(camera.pose.replace(pitch_deg=pitch)))
    assert len(set(drawn)) > 1  # each frame its own pose


def test_tracker_keeps_objects_by_the_fitted_pose_s_blind_area(street, monkeypatch):
    """With --selfcal, the tracker's 'walked into the blind area' limit follows each frame's fitted pose."""
    import camrange.measure.run as run
    from camrange.detect import make_detector
    from camrange.measure.sources import open_source

    images, _, level = street
    limits: list[float] = []

    class Recording(run.TrackedDistances):
        def update(self, *args, **kwargs):
            limits.append(self.keep_within_m)
            return super().update(*args, **kwargs)

    monkeypatch.setattr(run, "TrackedDistances", Recording)
    camera = load_camera(level)
    fits: list[float] = []
    options = run.MeasureOptions(selfcal="pitch", track=True)
    real = RunningSelfCal.__call__

    def noting(self, cam, detections):
        fitted = real(self, cam, detections)
        fits.append(1.5 * fitted.blind_area_m())
        return fitted

    monkeypatch.setattr(RunningSelfCal, "__call__", noting)
    run.measure_source(open_source(images), camera, make_detector("synth:"), None, options)
    assert limits == pytest.approx(fits) and len(limits) == 4
    assert all(limit != pytest.approx(1.5 * camera.blind_area_m()) for limit in limits)  # not the file's


def test_a_fit_on_a_bound_or_beyond_the_box_reading_is_said_at_the_end(rolled_street, tmp_path, cli):
    """A file rolled 60 deg with a roll fit: a traceback (the start was outside the search) before."""
    images, _, level = rolled_street
    doc = json.loads(level.read_text())
    doc["pose"]["roll_deg"] = 60.0
    rolled60 = tmp_path / "roll60.json"
    rolled60.write_text(json.dumps(doc))
    args = ("measure", images, "--camera", rolled60, "--detector", "synth:", "--selfcal", "pitch_roll")
    code, _, err = cli(*args, "--out", tmp_path / "out")
    assert code == 0 and "Traceback" not in err, err
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())["selfcal"]
    # started on the 45 deg bound, the fit still finds the streets' 4 deg
    assert summary["n_frames_at_bound"] == 0 and abs(summary["roll_deg_mean"] - TRUE_ROLL_DEG) < 1.0
    # people as a camera really rolled 60 deg sees them: the search's roll stops at 45 deg, and says so
    cam = Camera(Pinhole(700.0, 700.0, 639.5, 359.5, 1280, 720), Pose(1.6, roll_deg=60.0))
    boxes = np.array(
        [[535.5, 508.1, 684.7, 581.6], [661.4, 296.6, 780.7, 355.4], [705.3, 228.1, 790.5, 270.1]]
    )
    people = Detections(boxes, np.ones(3), np.zeros(3, int), ("person",))
    fits = RunningSelfCal("pitch_roll", selfcal_roll="camera")
    fits(cam, people)
    assert fits.n_at_bound == 1 and fits.n_beyond_tilt == 1
    lines = selfcal_warnings(fits.summary())
    assert lines[0].startswith("self-calibration: the fit ended on a bound of its search in 1 of 1 frame(s)")
    assert lines[1].startswith("self-calibration: the fitted roll is at or beyond 30 deg in 1 of 1 frame(s)")
