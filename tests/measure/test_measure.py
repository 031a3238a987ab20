"""The measure pipeline: sources, incremental output, bad items, tracking on real KITTI video."""

from __future__ import annotations

import json
import os
import shutil
import time
from pathlib import Path

import cv2
import numpy as np
import pytest

from camrange.camera import Camera, Pinhole, Pose, read_kitti_calib, save_camera
from camrange.cli._output import to_jsonable
from camrange.detect import Detections
from camrange.distance import estimate_distances
from camrange.errors import CamrangeError
from camrange.measure.run import MeasureOptions, camera_for_frame, measure_source
from camrange.measure.sources import FrameClock, open_source
from camrange.measure.writers import open_writer
from tests.conftest import FIXTURES, write_cut_video

CAM = Camera(Pinhole(300.0, 300.0, 159.5, 119.5, 320, 240), Pose(1.5))


class FixedBoxes:
    """A detector that reports one fixed person box (stands in for any real model's output)."""

    def __init__(self, interrupt_at: int | None = None) -> None:
        self.calls = 0
        self.interrupt_at = interrupt_at

    def __call__(self, image, source_path=None):
        self.calls += 1
        if self.interrupt_at is not None and self.calls > self.interrupt_at:
            raise KeyboardInterrupt
        return Detections(
            np.array([[140.0, 60.0, 180.0, 180.0]]), np.array([0.9]), np.array([0]), ("person",)
        )


def _images(folder: Path, n: int, size=(320, 240)) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for i in range(n):
        p = folder / f"f{i:03d}.png"
        cv2.imwrite(str(p), np.full((size[1], size[0], 3), 40 * i % 255, np.uint8))
        paths.append(p)
    return paths


def test_folder_with_a_corrupt_image_goes_on_and_reports_it(tmp_path):
    paths = _images(tmp_path / "in", 3)
    paths[1].write_bytes(paths[1].read_bytes()[:60])  # truncated PNG
    (tmp_path / "in" / "notes.txt").write_text("not an image")  # ignored: not an image suffix
    writer = open_writer(tmp_path / "out" / "results.jsonl")
    summary = measure_source(
        open_source(tmp_path / "in"), CAM, FixedBoxes(), writer, out_dir=tmp_path / "out"
    )
    writer.close()
    assert summary.n_frames == 2
    assert [s for s, _ in summary.failures] == [str(paths[1])]
    assert "cut short" in summary.failures[0][1]  # the reason svf gives (it said "truncated")
    rows = [json.loads(line) for line in (tmp_path / "out" / "results.jsonl").read_text().splitlines()]
    assert [r["source"] for r in rows] == [str(paths[0]), str(paths[2])]
    # each model's sigma is in the rows, as the distance engine gives it
    ref = estimate_distances(CAM, [[140.0, 60.0, 180.0, 180.0]], ["person"], method="fused")
    for key in ("sigma_m", "sigma_position_m", "sigma_size_m"):
        assert rows[0][key] == pytest.approx(float(getattr(ref, key)[0]))
    assert sorted(p.name for p in (tmp_path / "out" / "annotated").iterdir()) == ["f000.png", "f002.png"]
    assert (tmp_path / "out" / "birdseye" / "f002.png").is_file()


def test_rows_are_on_disk_before_the_next_frame_and_ctrl_c_keeps_them(tmp_path):
    _images(tmp_path / "in", 5)
    path = tmp_path / "results.csv"
    writer = open_writer(path)
    lines_seen = []
    summary = measure_source(
        open_source(tmp_path / "in"),
        CAM,
        FixedBoxes(interrupt_at=3),
        writer,
        on_frame=lambda r: lines_seen.append(len(path.read_text().splitlines())),
    )
    writer.close()
    assert summary.interrupted and summary.n_frames == 3
    assert lines_seen == [2, 3, 4]  # header + one row per frame, flushed before the next frame
    assert len(path.read_text().splitlines()) == 4


def test_camera_size_mismatch_scales_or_refuses():
    scaled, warning = camera_for_frame(CAM, 640, 480)
    assert scaled.model.fx == pytest.approx(600.0) and "scaled" in warning
    assert camera_for_frame(CAM, 320, 240) == (CAM, "")
    with pytest.raises(CamrangeError, match="aspect ratio"):
        camera_for_frame(CAM, 320, 320)
    with pytest.raises(CamrangeError, match="turned 90 degrees"):  # a 320x240 camera's video played upright
        camera_for_frame(CAM, 480, 640)


def test_mismatched_frame_is_a_failed_item_not_a_crash(tmp_path):
    _images(tmp_path / "in", 1)
    _images(tmp_path / "in2", 1, size=(320, 320))
    shutil.move(tmp_path / "in2" / "f000.png", tmp_path / "in" / "square.png")
    summary = measure_source(open_source(tmp_path / "in"), CAM, FixedBoxes())
    assert summary.n_frames == 1 and "aspect ratio" in summary.failures[0][1]


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        ("missing.png", "cannot read image missing.png: no such file"),  # as svf says it
        ("missing", "input not found"),  # neither an image nor a video
        ("camera:97", "cannot open camera"),
        # OpenCV's index is an int32: 2**31 was cv2.error (a traceback), more digits "int too large"
        ("camera:2147483648", "cannot open camera 2147483648: a camera index is 0 to 9999"),
        ("camera:" + "9" * 400, "cannot open camera 999999999999: a camera index is 0 to 9999"),
        ("notes.txt", "unknown input"),
    ],
)
def test_bad_sources(tmp_path, monkeypatch, spec, match):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "notes.txt").write_text("x")
    with pytest.raises(CamrangeError, match=match):
        open_source(spec)


def test_empty_folder_and_zero_detections(tmp_path):
    (tmp_path / "empty").mkdir()
    with pytest.raises(CamrangeError, match="no images"):
        open_source(tmp_path / "empty")
    _images(tmp_path / "in", 2)
    summary = measure_source(
        open_source(tmp_path / "in"), CAM, lambda image, path=None: Detections.empty(("person",))
    )
    assert summary.n_frames == 2 and summary.n_objects == 0 and not summary.failures


def _kitti_video(tmp_path: Path, data) -> tuple[Path, Path, dict]:
    from camrange.evaluate.kitti import read_kitti_tracking_label

    root = data("kitti", "tracking", "0001")
    frames = sorted((root / "image_2" / "0001").glob("*.png"))
    first = cv2.imread(str(frames[0]))
    h, w = first.shape[:2]
    video = tmp_path / "0001.avi"
    out = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, (w, h))
    for f in frames:
        out.write(cv2.imread(str(f)))
    out.release()
    labels = read_kitti_tracking_label(root / "label_2" / "0001.txt")
    return video, root / "calib" / "0001.txt", labels


class KittiLabelBoxes:
    """Frame-indexed KITTI tracking labels as detections (the measure pipeline is what is tested)."""

    def __init__(self, labels: dict) -> None:
        self.labels = labels
        self.index = 0

    def __call__(self, image, source_path=None):
        det = self.labels[self.index].detections
        self.index += 1
        return det


@pytest.mark.slow
def test_video_tracking_smooths_kitti_distances(tmp_path, data):
    """KITTI tracking 0001 (31 frames, 10 fps): per-track smoothing lowers the distance error."""
    from camrange.evaluate.kitti import true_distance_m

    video, calib, labels = _kitti_video(tmp_path, data)
    source = open_source(video)
    assert source.kind == "video" and source.n_frames == 31 and source.fps == pytest.approx(10.0)
    model, center = read_kitti_calib(calib, 1242, 375)
    camera = Camera(model, Pose(1.65))
    rows = []
    summary = measure_source(
        source, camera, KittiLabelBoxes(labels), None, MeasureOptions(), on_frame=lambda r: rows.append(r)
    )
    assert summary.n_frames == 31 and not summary.failures
    raw, smooth = [], []
    for result in rows:
        truth = true_distance_m(labels[result.frame.index], center)
        for i, row in enumerate(result.rows[: len(truth)]):
            if row["track_id"] and np.isfinite(row["distance_m"]) and np.isfinite(row["distance_smoothed_m"]):
                raw.append(abs(row["distance_m"] - truth[i]) / truth[i])
                smooth.append(abs(row["distance_smoothed_m"] - truth[i]) / truth[i])
    assert len(raw) > 150
    assert np.mean(smooth) < np.mean(raw)
    assert any(r["closing_speed_m_s"] is not None for res in rows for r in res.rows)


def test_truncated_video_reports_the_missing_frames(tmp_path):
    video = write_cut_video(tmp_path / "v.avi")
    source = open_source(video)
    summary = measure_source(source, CAM, FixedBoxes())
    assert 0 < summary.n_frames < 20
    if source.n_frames == 20:  # the container still claims 20 frames: the cut is reported
        assert summary.failures and "could not be decoded" in summary.failures[0][1]


def test_a_video_with_no_frame_is_a_failed_item(tmp_path, cli):
    video = tmp_path / "empty.avi"
    cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, (320, 240)).release()  # header only
    summary = measure_source(open_source(video), CAM, FixedBoxes())
    assert summary.n_frames == 0 and summary.failures == [
        (f"{video}#0", "no frame could be decoded (empty or unreadable?)")
    ]
    cam = save_camera(CAM, tmp_path / "cam.json")
    code, _, err = cli("measure", video, "--camera", cam, "--detector", "synth:")
    assert code == 1 and "no frame could be decoded" in err  # was: "0 frame(s)" and exit 0


VFR_TIMES_S = [0.0, 0.1, 0.15, 0.4, 0.433, 1.0, 1.01, 1.5]


@pytest.mark.parametrize("name", ["vfr.mkv", "vfr.mp4"])
def test_variable_frame_rate_keeps_the_containers_times(name):
    source = open_source(FIXTURES / name)
    frames = list(source.frames())
    assert [f.error for f in frames] == [""] * 8  # the MKV claims 46 frames: an estimate, not a cut
    assert [f.time_s for f in frames] == pytest.approx(VFR_TIMES_S, abs=1e-9)
    if name.endswith(".mkv"):
        assert source.n_frames == 46  # duration x nominal 30 fps: why the count alone cannot tell


def test_frame_clock_falls_back_one_interval_or_on_the_wall_clock():
    clock = FrameClock(10.0)
    # starts at 0 whatever the first timestamp; a stalled, missing or backward one is +1/fps
    times = [clock(t) for t in (40.0, 140.0, 140.0, float("nan"), -1.0, 90.0, 700.0)]
    assert times == pytest.approx([0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.66])
    live = FrameClock(10.0, live=True)  # a camera whose driver gives no timestamps
    live(0.0)
    time.sleep(0.05)
    assert 0.04 < live(0.0) < 1.0  # the wall clock, not 0.1
    # a capture that ends short of its claimed count: a cut only if its time is short too
    assert clock.ended_early(7, 8) is False  # 0.66 s + 2.5 intervals >= 0.8 s
    assert clock.ended_early(7, 20) is True  # 2 s claimed
    assert clock.ended_early(8, 8) is False and FrameClock(10.0).ended_early(0, 5) is True


def test_cli_measure_image_json_and_bad_input(tmp_path, cli, data):
    root = data("kitti", "object")
    model, _ = read_kitti_calib(root / "calib" / "000001.txt", 1242, 375)
    cam = save_camera(Camera(model, Pose(1.65)), tmp_path / "cam.json")
    image = root / "image_2" / "000001.png"
    code, out, err = cli(
        "measure", image, "--camera", cam, "--detector", f"labels:{root / 'label_2'}", "--json"
    )
    assert code == 0, err
    doc = json.loads(out)
    assert [o["class_name"] for o in doc["objects"]] == ["Truck", "Car", "Cyclist"]
    assert all(o["distance_m"] > 0 for o in doc["objects"])
    code, out, err = cli("measure", image, "--camera", tmp_path / "nope.json")
    assert code == 2 and "cannot read camera file" in err and "Traceback" not in err
    code, out, err = cli("measure", image, "--camera", cam, "--method", "magic")
    assert code == 2 and "--method" in err
    bad = tmp_path / "bad.png"
    bad.write_bytes(b"\x89PNG broken")
    code, out, err = cli("measure", bad, "--camera", cam, "--detector", f"labels:{root / 'label_2'}")
    # the one input unreadable: a user's mistake, one line and exit 2 (a folder's bad image is exit 1)
    assert code == 2 and err.count("bad.png") == 1 and "not a decodable image" in err  # named once
    assert err.startswith("camrange: error: ") and len(err.strip().splitlines()) == 1


def test_cli_measure_refuses_an_unknown_class_before_the_first_frame(tmp_path, cli):
    folder = tmp_path / "in"
    _images(folder, 3)
    cam = save_camera(CAM, tmp_path / "cam.json")
    args = ("measure", folder, "--camera", cam, "--detector", "synth:", "--json", "--out", tmp_path / "out")
    code, out, err = cli(*args, "--classes", "person,unicorn")
    assert code == 2 and out == "" and err.count("\n") == 1 and "'unicorn'" in err, err
    assert not (tmp_path / "out" / "results.jsonl").exists()  # nothing measured
    code, out, err = cli(*args, "--classes", "person")
    assert code == 0, err


class _InferenceWatch:
    """A video source whose reads note whether the detector's network was running meanwhile."""

    def __init__(self, source, detector) -> None:
        self.source, self.running, self.overlaps, self.reads = source, False, 0, 0
        self.kind, self.name, self.n_frames, self.fps = source.kind, source.name, source.n_frames, source.fps
        infer = detector.infer

        def watched(blob):
            self.running = True
            try:
                time.sleep(0.003)  # a slow network: a read beside it would be seen
                return infer(blob)
            finally:
                self.running = False

        detector.infer = watched

    def frames(self):
        it = self.source.frames()
        while True:
            before = self.running
            frame = next(it, None)
            if frame is None:
                return
            self.reads += 1
            self.overlaps += before or self.running
            yield frame


def test_video_frames_are_decoded_ahead_but_never_beside_the_inference(tmp_path):
    """Real ONNX detector, real MJPG video: read-ahead keeps the rows identical and off the inference."""
    from camrange.detect.onnx_yolo import OnnxYoloDetector
    from camrange.measure.run import measure_frame
    from tests.detect.conftest import build_const_model

    out = np.zeros((1, 2, 6), np.float32)  # yolov5 layout: cx, cy, w, h, objectness, class
    out[0, 0] = [32, 30, 8, 20, 0.9, 1.0]
    model = build_const_model(tmp_path / "one_box.onnx", [out], (1, 3, 64, 64))
    video = tmp_path / "v.avi"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, (320, 240))
    for i in range(12):
        writer.write(np.full((240, 320, 3), 20 * i, np.uint8))
    writer.release()

    detector = OnnxYoloDetector(model, class_names=["person"])
    watch = _InferenceWatch(open_source(video), detector)
    rows_path = tmp_path / "rows.jsonl"
    rows_writer = open_writer(rows_path)
    summary = measure_source(watch, CAM, detector, rows_writer, MeasureOptions(track=False))  # type: ignore[arg-type]
    rows_writer.close()
    assert summary.n_frames == 12 and watch.reads == 12 and watch.overlaps == 0
    got = [json.loads(line) for line in rows_path.read_text().splitlines()]
    for frame in open_source(video).frames():  # the same frames measured one at a time
        detections, distances = measure_frame(frame.image, CAM, detector)
        row = got[frame.index]
        assert row["frame"] == frame.index and row["xyxy"] == pytest.approx(detections.xyxy[0].tolist())
        assert row["distance_m"] == pytest.approx(float(distances.distance_m[0]))


def test_video_that_does_not_fit_the_camera_stops_with_one_error(tmp_path, cli):
    video = tmp_path / "v.avi"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, (320, 320))
    for _ in range(20):
        writer.write(np.zeros((320, 320, 3), np.uint8))
    writer.release()
    detector = FixedBoxes()
    with pytest.raises(CamrangeError, match=r"v\.avi: frame size 320x320 .* aspect ratio"):
        measure_source(open_source(video), CAM, detector)
    assert detector.calls == 0
    camera_file = tmp_path / "cam.json"
    save_camera(CAM, camera_file)
    code, _, err = cli("measure", str(video), "--camera", str(camera_file), "--detector", "synth:")
    assert code == 2 and err.count("aspect ratio") == 1 and "Traceback" not in err


def _camera_on_a_file(monkeypatch, video: Path) -> list[int]:
    """Make ``camera:N`` open *video* through OpenCV's real capture (CI has no camera device).

    Only the device index is redirected: frames are decoded by the real
    ``cv2.VideoCapture``, and camrange's camera branch (``kind == "camera"``:
    tracking on, times from the capture's timestamps) runs unchanged. A file
    is read faster than a camera sends, so these tests use ``every_frame``;
    tests/measure/test_live.py reads a real paced stream for the default.
    """
    real, opened = cv2.VideoCapture, []

    def capture(target, *args):
        if isinstance(target, int):
            opened.append(target)
            return real(str(video), *args)
        return real(target, *args)

    monkeypatch.setattr(cv2, "VideoCapture", capture)
    return opened


def _mjpg(path: Path, n: int, fps: float = 10.0) -> Path:
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), fps, (320, 240))
    for i in range(n):
        writer.write(np.full((240, 320, 3), 10 * i, np.uint8))
    writer.release()
    return path


def test_live_camera_every_frame_is_read_synchronously_tracked_and_ctrl_c_keeps_rows(tmp_path, monkeypatch):
    opened = _camera_on_a_file(monkeypatch, _mjpg(tmp_path / "device.avi", 12))
    source = open_source("camera:3")
    assert (source.kind, source.n_frames, source.fps) == ("camera", None, 10.0)
    threads: list[set[str]] = []

    class Watching(FixedBoxes):
        def __call__(self, image, source_path=None):
            import threading

            threads.append({t.name for t in threading.enumerate()})
            return super().__call__(image, source_path)

    path = tmp_path / "rows.jsonl"
    writer = open_writer(path)
    summary = measure_source(source, CAM, Watching(interrupt_at=8), writer, MeasureOptions(every_frame=True))
    writer.close()
    assert opened == [3]  # opened once: open_source's probe is the capture read
    assert summary.interrupted and summary.n_frames == 8
    assert not any({"camrange-readahead", "camrange-latest-frame"} & names for names in threads)
    rows = [json.loads(line) for line in path.read_text().splitlines()]
    assert [r["frame"] for r in rows] == list(range(8))
    assert [r["time_s"] for r in rows] == pytest.approx([i / 10.0 for i in range(8)])
    assert rows[0]["source"] == "camera:3#0"
    # tracked by default: the fixed box is confirmed after the tracker's first hits
    assert rows[-1]["track_id"] == 1 and np.isfinite(rows[-1]["distance_smoothed_m"])


def test_cli_measure_camera_writes_videos_and_summary(tmp_path, monkeypatch, cli):
    _camera_on_a_file(monkeypatch, _mjpg(tmp_path / "device.avi", 6))
    camera_file = tmp_path / "cam.json"
    save_camera(CAM, camera_file)
    out = tmp_path / "out"
    code, stdout, err = cli(
        "measure", "camera:0", "--camera", camera_file, "--detector", "synth:", "--every-frame", "--out", out
    )
    # the file ends: for a camera, that is the camera stopping (only Ctrl-C ends a live run on purpose)
    assert code == 1 and err.strip() == (
        "camrange: skipped camera:0#6: the camera stopped sending frames after 6 (disconnected?)\n"
        "camrange: 6 frame(s) measured, 1 failed"
    )
    summary = json.loads((out / "summary.json").read_text())
    assert summary["n_frames"] == 6 and summary["n_failed"] == 1 and summary["n_dropped"] == 0
    assert "dropped" not in stdout  # --every-frame drops nothing
    for name in ("annotated.mp4", "birdseye.mp4"):
        capture = cv2.VideoCapture(str(out / name))
        assert capture.isOpened() and int(capture.get(cv2.CAP_PROP_FRAME_COUNT)) == 6, name
        capture.release()


def test_stride_keeps_every_nth_frame_with_its_index_and_time():
    source = open_source(FIXTURES / "vfr.mp4", stride=3)
    assert (source.kind, source.n_frames) == ("video", 3)  # 8 frames: 0, 3, 6
    assert source.fps == pytest.approx(open_source(FIXTURES / "vfr.mp4").fps / 3)
    frames = list(source.frames())
    assert [f.index for f in frames] == [0, 3, 6]
    assert [f.time_s for f in frames] == pytest.approx([VFR_TIMES_S[i] for i in (0, 3, 6)], abs=1e-9)
    assert [f.source for f in frames] == [f"{FIXTURES / 'vfr.mp4'}#{i}" for i in (0, 3, 6)]
    full = {f.index: f.image for f in open_source(FIXTURES / "vfr.mp4").frames()}
    assert all(np.array_equal(f.image, full[f.index]) for f in frames)  # the same pixels
    assert open_source(FIXTURES / "vfr.mp4", stride=20).n_frames == 1


def test_video_source_reads_the_same_frames_on_every_pass():
    """The first pass reads open_source's probe capture, later ones open their own: same frames."""
    source = open_source(FIXTURES / "vfr.mp4")
    passes = [list(source.frames()) for _ in range(2)]
    assert [len(p) for p in passes] == [8, 8]
    for a, b in zip(*passes, strict=True):
        assert (a.index, a.time_s) == (b.index, b.time_s) and np.array_equal(a.image, b.image)
    strided = open_source(FIXTURES / "vfr.mp4", stride=3)  # replace() shares the probe: taken once
    assert [f.index for f in strided.frames()] == [f.index for f in strided.frames()] == [0, 3, 6]


def test_stride_on_folders_cut_videos_cameras_and_bad_values(tmp_path, monkeypatch):
    paths = _images(tmp_path / "in", 5)
    source = open_source(tmp_path / "in", stride=2)
    assert source.n_frames == 3
    assert [(f.index, f.source) for f in source.frames()] == [(i, str(paths[i])) for i in (0, 2, 4)]
    # a cut video is still reported as cut, at the frame where decoding stopped
    cut = write_cut_video(tmp_path / "cut.avi", n_frames=20)
    frames = list(open_source(cut, stride=4).frames())
    assert frames[-1].image is None and "truncated video?" in frames[-1].error
    assert all(f.index % 4 == 0 for f in frames[:-1]) and len(frames) > 1
    assert open_source(paths[0], stride=7).n_frames == 1  # one image: nothing to skip
    with pytest.raises(CamrangeError, match="stride must be at least 1"):
        open_source(tmp_path / "in", stride=0)
    _camera_on_a_file(monkeypatch, _mjpg(tmp_path / "device.avi", 4))
    with pytest.raises(CamrangeError, match="newest frame is measured"):
        open_source("camera:0", stride=2)


def test_cli_measure_stride(tmp_path, cli):
    video = _mjpg(tmp_path / "clip.avi", 10)
    camera_file = tmp_path / "cam.json"
    save_camera(CAM, camera_file)
    out = tmp_path / "out"
    code, _, err = cli(
        "measure", video, "--camera", camera_file, "--detector", "synth:", "--stride", "4", "--out", out
    )
    assert code == 0, err
    assert json.loads((out / "summary.json").read_text())["n_frames"] == 3  # frames 0, 4, 8
    code, _, err = cli("measure", video, "--camera", camera_file, "--stride", "0")
    assert code == 2 and err.strip() == "camrange: error: --stride must be from 1 to 1000000, got 0"


def test_summary_json_records_the_run_settings(tmp_path, cli):
    video = _mjpg(tmp_path / "clip.avi", 4)
    camera_file = tmp_path / "cam.json"
    save_camera(CAM, camera_file)
    out = tmp_path / "out"
    args = ("--detector", "synth:", "--stride", "2", "--method", "position", "--classes", "person")
    code, _, err = cli("measure", video, "--camera", camera_file, *args, "--selfcal", "pitch", "--out", out)
    assert code == 0, err
    run = json.loads((out / "summary.json").read_text())["run"]
    from camrange import __version__

    assert run == {
        "camrange": __version__,
        "input": str(video),
        "camera": str(camera_file),
        "detector": "synth:",
        "confidence": 0.25,
        "input_size": None,
        "stride": 2,
        "fps": None,  # a folder's --fps
        "every_frame": False,
        "method": "position",
        "position_model": "exact",
        "poi": "bottom_center",
        "max_error_pct": 5.0,
        "classes": ["person"],
        "track": None,
        "keep_frames": 30,
        "selfcal": "pitch",
        "selfcal_frames": 1,
        "selfcal_roll": "ground",
    }


def test_flags_without_effect_are_warned_once(tmp_path, cli):
    video = _mjpg(tmp_path / "clip.avi", 3)
    camera_file = tmp_path / "cam.json"
    save_camera(CAM, camera_file)
    flags = ("--detector", "synth:", "--selfcal-frames", "5", "--every-frame")
    code, _, err = cli("measure", video, "--camera", camera_file, *flags)
    assert code == 0
    assert err.splitlines() == [
        "camrange: warning: --selfcal-frames has no effect without --selfcal",
        "camrange: warning: --every-frame is for cameras and streams; "
        "every frame of a video is measured anyway",
    ]


def test_summary_fps_leaves_out_the_first_frames_warm_up(tmp_path):
    """A detector whose first call is slow (onnxruntime's first run): fps is the running rate."""

    class WarmingUp(FixedBoxes):
        def __call__(self, image, source_path=None):
            time.sleep(0.4 if self.calls == 0 else 0.02)
            return super().__call__(image, source_path)

    summary = measure_source(open_source(_mjpg(tmp_path / "clip.avi", 6)), CAM, WarmingUp())
    assert summary.n_frames == 6
    assert summary.first_frame_s >= 0.4
    # 5 frames of 20 ms after the first: about 50 fps (the whole run's 6 / 0.5 s would be 12)
    assert 5 / summary.fps == pytest.approx(summary.last_frame_s - summary.first_frame_s)
    # faster than the whole run's rate however slow the host (it was "> 25 fps": 21.6 on a busy CI)
    assert summary.fps > summary.n_frames / summary.elapsed_s
    doc = summary.as_dict()
    assert doc["first_frame_s"] == summary.first_frame_s and doc["fps"] == summary.fps
    one = measure_source(open_source(_images(tmp_path / "one", 1)[0]), CAM, FixedBoxes())
    assert one.fps == pytest.approx(1 / one.elapsed_s)  # one frame: the whole run's rate
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "broken.png").write_bytes(b"not a png")
    empty = measure_source(open_source(tmp_path / "bad"), CAM, FixedBoxes())
    assert empty.n_frames == 0 and np.isnan(empty.first_frame_s) and empty.fps == 0.0
    assert json.loads(json.dumps(to_jsonable(empty.as_dict())))["first_frame_s"] is None  # null, not NaN


def test_cli_measure_option_bounds_and_folders_of_odd_entries(tmp_path, cli):
    image = _images(tmp_path / "one", 1)[0]
    cam = save_camera(CAM, tmp_path / "cam.json")
    base = ("measure", image, "--camera", cam, "--detector", "synth:")
    for flags, needle in (
        (("--max-error-pct", "0"), "--max-error-pct must be a positive number"),
        (("--confidence", "2"), "--confidence must be within 0 to 1"),
        (("--confidence", "nan"), "--confidence must be within 0 to 1"),
        (("--input-size", "32000"), "at most 2048 px a side"),
        (("--input-size", "4096"), "at most 2048 px a side"),
        (("--stride", str(2**63 - 1)), "--stride must be from 1 to 1000000"),
        (("--stride", str(2**64)), "Invalid value for '--stride': '18446744073709551616' is out of range"),
    ):
        code, out, err = cli(*base, *flags)
        assert code == 2 and needle in err and len(err.strip().splitlines()) == 1, (flags, err)
    # a sub-folder whose name ends in .png is not an image of the folder
    folder = tmp_path / "in"
    _images(folder, 2)
    (folder / "b.png").mkdir()
    code, out, err = cli("measure", folder, "--camera", cam, "--detector", "synth:", "--json")
    assert code == 0 and "b.png" not in err + out, err
    wide = save_camera(
        Camera(Pinhole(300.0, 300.0, 319.5, 159.5, 640, 320), Pose(1.5)), tmp_path / "wide.json"
    )
    code, _, err = cli(*base[:2], "--camera", wide, "--detector", "synth:")  # 2:1 camera, 4:3 image
    assert code == 2 and "aspect" in err and len(err.strip().splitlines()) == 1, err


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="FIFOs need a POSIX system")
def test_an_image_that_is_a_fifo_is_named_as_one_and_not_read(tmp_path, cli):
    """A FIFO named like an image is refused at once (it used to say "no such file")."""
    fifo = tmp_path / "pipe.png"
    os.mkfifo(fifo)
    cam = save_camera(CAM, tmp_path / "cam.json")
    code, _, err = cli("measure", fifo, "--camera", cam, "--detector", "synth:")
    assert code == 2 and "not a regular file" in err and str(fifo) in err, err
    assert len(err.strip().splitlines()) == 1
    missing = tmp_path / "missing.png"
    code, _, err = cli("measure", missing, "--camera", cam, "--detector", "synth:")
    assert code == 2 and f"cannot read image {missing}: no such file" in err, err  # as svf says it


def test_an_image_that_gives_none_is_said_as_svf_and_convert_say_it(cli, tmp_path):
    """measure had its own reason ("truncated or wrong format") for every kind of bad file."""
    cam = save_camera(Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(1.5)), tmp_path / "cam.json")
    folder = tmp_path / "frames"
    folder.mkdir()
    cv2.imwrite(str(folder / "a.png"), np.full((480, 640, 3), 90, np.uint8))
    jpeg = cv2.imencode(".jpg", np.full((480, 640, 3), 90, np.uint8))[1].tobytes()
    (folder / "b.jpg").write_bytes(jpeg[: len(jpeg) // 2])
    (folder / "c.jpg").write_text("not an image")
    (folder / "d.png").write_bytes(b"")
    code, _, err = cli("measure", folder, "--camera", cam, "--detector", "synth:")
    assert code == 1
    assert [line for line in err.splitlines() if "skipped" in line] == [
        f"camrange: skipped {folder / 'b.jpg'}: cannot read image: not a decodable image (a JPEG file, "
        "damaged or cut short)",
        f"camrange: skipped {folder / 'c.jpg'}: cannot read image: not a decodable image (not in a "
        "format OpenCV reads)",
        f"camrange: skipped {folder / 'd.png'}: cannot read image: an empty file (0 bytes)",
    ]
    code, _, err = cli("measure", folder / "b.jpg", "--camera", cam, "--detector", "synth:")
    assert code == 2
    assert err == (
        f"camrange: error: cannot read image {folder / 'b.jpg'}: not a decodable image (a JPEG file, "
        "damaged or cut short)\n"
    )


def test_labels_on_a_live_camera_are_refused_before_the_first_frame(tmp_path, monkeypatch, cli):
    """A live frame has no file name, so labels:DIR found no file for any of them: all empty."""
    _camera_on_a_file(monkeypatch, _mjpg(tmp_path / "device.avi", 6))
    camera_file = save_camera(CAM, tmp_path / "cam.json")
    labels = tmp_path / "labels"
    labels.mkdir()
    code, stdout, err = cli("measure", "camera:0", "--camera", camera_file, "--detector", f"labels:{labels}")
    assert code == 2 and stdout == ""
    assert err == (
        f"camrange: error: --detector labels:{labels}: label files name images and video frames; a live "
        "camera or stream (camera:0) has none (measure a recording of it, or use a model)\n"
    )
