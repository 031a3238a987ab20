"""``labels:SSSS.txt``: a KITTI tracking label file (one per sequence) as the detector of its frames."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from camrange.camera import Camera, Pinhole, Pose, save_camera
from camrange.detect import make_detector
from camrange.detect.labels_detector import LabelsDetector
from camrange.errors import CamrangeError
from tests.conftest import data_path

#: KITTI tracking rows: frame, track id, type, truncated, occluded, alpha, bbox (4), dimensions (3),
#: location (3), rotation_y (the devkit's 17 fields).
SEQUENCE = (
    "0 1 Car 0 0 -1.5 100.0 150.0 200.0 220.0 1.5 1.6 3.9 -3.0 1.6 15.0 -1.6\n"
    "0 2 Pedestrian 0 0 0.2 400.0 120.0 420.0 200.0 1.8 0.6 0.8 2.0 1.7 12.0 0.1\n"
    "2 1 Car 0 0 -1.5 110.0 150.0 210.0 225.0 1.5 1.6 3.9 -3.0 1.6 14.0 -1.6\n"
    "3 -1 DontCare -1 -1 -10 300.0 100.0 340.0 130.0 -1 -1 -1 -1000 -1000 -1000 -10\n"
)


def _sequence(tmp_path, text=SEQUENCE):
    path = tmp_path / "0001.txt"
    path.write_text(text)
    return path


def test_frames_are_numbered_by_the_image_stem_or_the_video_index(tmp_path):
    detector = LabelsDetector(_sequence(tmp_path))
    assert detector.label_format == "kitti_tracking" and detector.class_names[:2] == ("Car", "Van")
    image = np.zeros((375, 1242, 3), np.uint8)
    first = detector(image, "image_2/0001/000000.png")
    assert list(first.class_name) == ["Car", "Pedestrian"]
    np.testing.assert_allclose(first.xyxy, [[100, 150, 200, 220], [400, 120, 420, 200]])
    assert len(detector(image, "image_2/0001/000001.png")) == 0  # a frame without objects
    assert np.allclose(detector(image, "seq.mp4#2").xyxy, [[110, 150, 210, 225]])  # a video's index
    assert len(detector(image, "000003.png")) == 0  # DontCare left out by default
    assert detector.run_warnings() == []
    assert len(LabelsDetector(_sequence(tmp_path), include_dontcare=True)(image, "000003.png")) == 1


def test_images_not_named_by_frame_number_are_said_once(tmp_path):
    detector = LabelsDetector(_sequence(tmp_path))
    image = np.zeros((375, 1242, 3), np.uint8)
    assert len(detector(image, "left.png")) == 0
    (line,) = detector.run_warnings()
    assert "1 of 1 images have no frame number as their name (e.g. frame number 'left'" in line


def test_an_image_stem_of_other_digits_or_beyond_any_frame_is_no_frame_of_the_file(tmp_path):
    # '٠' (Arabic-Indic zero) was read as frame 0 (str.isdigit, int); 5000 digits were a
    # traceback (int() past Python's 4300-digit limit)
    detector = LabelsDetector(_sequence(tmp_path))
    image = np.zeros((375, 1242, 3), np.uint8)
    assert len(detector(image, "\u0660.png")) == 0
    assert len(detector(image, "0" * 30 + "2.png")) == 1  # leading zeros: frame 2
    assert len(detector(image, "1" * 5000 + ".png")) == 0  # a number, but no frame of the file
    (line,) = detector.run_warnings()
    assert "1 of 3 images have no frame number as their name (e.g. frame number '\u0660'" in line


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("0 1 Car 0 0 -1.5 100 150 200 220\n", "expected 17 fields"),
        (
            "x 1 Car 0 0 -1.5 100.0 150.0 200.0 220.0 1.5 1.6 3.9 -3.0 1.6 15.0 -1.6\n",
            "frame must be a whole number in digits, got 'x'",
        ),
    ],
)
def test_a_malformed_sequence_file_is_one_line_naming_it(tmp_path, text, message):
    with pytest.raises(CamrangeError, match=message):
        LabelsDetector(_sequence(tmp_path, text))
    with pytest.raises(CamrangeError, match="a single label file must be COCO JSON or a KITTI tracking"):
        LabelsDetector(_sequence(tmp_path), label_format="yolo")


def test_cli_measure_a_folder_of_frames_with_its_sequence_file(tmp_path, cli):
    frames = tmp_path / "image_2"
    frames.mkdir()
    for i in range(3):
        cv2.imwrite(str(frames / f"{i:06d}.png"), np.zeros((375, 1242, 3), np.uint8))
    cam = save_camera(Camera(Pinhole(721.5, 721.5, 609.6, 172.9, 1242, 375), Pose(1.65)), tmp_path / "c.json")
    out = tmp_path / "out"
    spec = f"labels:{_sequence(tmp_path)}"
    code, _, err = cli("measure", frames, "--camera", cam, "--detector", spec, "--out", out)
    assert code == 0 and err == "", err
    rows = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    assert [(r["frame"], r["class_name"]) for r in rows] == [(0, "Car"), (0, "Pedestrian"), (2, "Car")]
    assert make_detector(spec).label_format == "kitti_tracking"


def test_kitti_tracking_0001_measured_from_its_labels():
    """shared/data's tracking sequence 0001: 31 frames, every labelled object of the file read back."""
    from camrange.detect.labels.kitti import read_kitti_tracking_label

    label = data_path("kitti", "tracking", "0001", "label_2", "0001.txt")
    frames = sorted(data_path("kitti", "tracking", "0001", "image_2", "0001").glob("*.png"))
    detector = LabelsDetector(label)
    truth = read_kitti_tracking_label(label)
    image = np.zeros((375, 1242, 3), np.uint8)
    counts = [len(detector(image, path)) for path in frames]
    assert counts == [len(truth[int(p.stem)].detections) if int(p.stem) in truth else 0 for p in frames]
    assert sum(counts) > 200 and detector.run_warnings() == []


ROW_AFTER_FRAME = " 1 Car 0 0 -1.5 100.0 150.0 200.0 220.0 1.5 1.6 3.9 -3.0 1.6 15.0 -1.6\n"


@pytest.mark.parametrize(
    ("frame", "shown"),
    [
        ("1e3", "'1e3'"),  # a whole number, not in digits: it was "frame '1e3' is not a whole number"
        ("0x10", "'0x10'"),
        ("1.0", "'1.0'"),
        ("1" * 30 + "e3", "'1111111111111111'...'e3' (32 characters)"),  # as tables show a number
        # a sign is no part of a frame number (the devkit writes them with %d): "+1" was refused and
        # "-0" read as 0; both are refused now, alike
        ("+1", "'+1'"),
        ("-0", "'-0'"),
        ("-000", "'-000'"),
        ("+0", "'+0'"),
        ("--1", "'--1'"),
    ],
)
def test_a_tracking_frame_not_in_digits_is_said_as_the_whole_number_flags_say_it(tmp_path, frame, shown):
    from camrange.detect.labels.kitti import read_kitti_tracking_label

    path = _sequence(tmp_path, SEQUENCE + frame + ROW_AFTER_FRAME)
    with pytest.raises(CamrangeError) as info:
        read_kitti_tracking_label(path)
    assert str(info.value) == f"{path}:5: frame must be a whole number in digits, got {shown}"


#: The largest frame: a signed 64-bit integer's, 2^63 - 1 (camrange.textfiles.MAX_WHOLE, as the
#: whole-number flags bound --frames and --seed; numpy's int64 and typed languages' JSON hold it).
INT64_MAX = "9223372036854775807"


@pytest.mark.parametrize(
    ("frame", "message"),
    [
        # said as every reader says a long number (camrange.textfiles.written_number)
        (
            "9" * 5000,
            "frame must be at most 9223372036854775807, got '9999999999999999'... (5000 characters)",
        ),
        # 4000 digits Python converts: it was accepted, an 8000-character line skipped later
        (
            "1" * 4000,
            "frame must be at most 9223372036854775807, got '1111111111111111'... (4000 characters)",
        ),
        ("9223372036854775808", "frame must be at most 9223372036854775807, got 9223372036854775808"),
        (
            "0" * 30 + "9223372036854775808",
            f"frame must be at most {INT64_MAX}, got '0000000000000000'... (49 characters)",
        ),
        # was "frame must be a whole number in digits, got '-1'": it is one
        ("-1", "frame must be 0 or more, got -1"),
        ("-" + "9" * 5000, "frame must be 0 or more, got '-999999999999999'... (5001 characters)"),
    ],
)
def test_a_tracking_frame_no_frame_index_can_be_is_said_as_such(tmp_path, frame, message):
    from camrange.detect.labels.kitti import read_kitti_tracking_label

    path = _sequence(tmp_path, SEQUENCE + frame + ROW_AFTER_FRAME)
    with pytest.raises(CamrangeError) as info:
        read_kitti_tracking_label(path)
    assert str(info.value) == f"{path}:5: {message}"


@pytest.mark.parametrize(("frame", "index"), [(INT64_MAX, 2**63 - 1), ("007", 7), ("000", 0), ("0", 0)])
def test_a_tracking_frame_up_to_the_bound_is_read(tmp_path, frame, index):
    """Digits alone, leading zeros too (as KITTI writes frames in file names)."""
    from camrange.detect.labels.kitti import read_kitti_tracking_label

    frames = read_kitti_tracking_label(_sequence(tmp_path, frame + ROW_AFTER_FRAME))
    assert list(frames) == [index] and list(frames[index].detections.class_name) == ["Car"]


def test_classes_match_the_labels_regardless_of_case_as_the_cli_does(tmp_path):
    # make_detector(..., classes=["car"]) kept the exact matches only: 0 of KITTI's Cars (sweep S5)
    image = np.zeros((375, 1242, 3), np.uint8)
    for classes, kept in ((["car"], ["Car"]), (["CAR", "pedestrian"], ["Car", "Pedestrian"])):
        detector = LabelsDetector(_sequence(tmp_path), classes=tuple(classes))
        assert list(detector(image, "000000.png").class_name) == kept
    with pytest.raises(CamrangeError, match="unknown class 'zebra'"):
        LabelsDetector(_sequence(tmp_path), classes=("zebra",))(image, "000000.png")
