"""``--detector labels:DIR`` on a video: each frame reads its own label file (real MJPG video, real CLI)."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from camrange.camera import Camera, Pinhole, Pose, save_camera
from camrange.detect.labels_detector import LabelsDetector

# YOLO boxes "class cx cy w h" on the 320x120 frames: x 0.25 -> 80 px, 0.75 -> 240 px (centres)
LEFT = "0 0.25 0.5 0.1 0.2\n"  # xyxy 64, 48, 96, 72
RIGHT = "0 0.75 0.5 0.1 0.2\n"  # xyxy 224, 48, 256, 72


@pytest.fixture
def measure_video(cli, tmp_path):
    """``camrange measure v.avi --detector labels:DIR`` of a 4-frame video: (code, stderr, rows, summary)."""
    video = tmp_path / "v.avi"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, (320, 120))
    for _ in range(4):
        writer.write(np.zeros((120, 320, 3), np.uint8))
    writer.release()
    cam = save_camera(Camera(Pinhole(300.0, 300.0, 159.5, 59.5, 320, 120), Pose(1.65)), tmp_path / "cam.json")

    def run(labels: Path, *extra: str):
        out = tmp_path / "out"
        code, _, err = cli(
            "measure", video, "--camera", cam, "--detector", f"labels:{labels}", "--out", out, *extra
        )
        rows = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
        return code, err, rows, json.loads((out / "summary.json").read_text())

    return run


def _folder(root: Path, files: dict[str, str]) -> Path:
    root.mkdir()
    for name, text in files.items():
        (root / name).write_text(text)
    return root


def _boxes_by_frame(rows: list[dict]) -> dict[int, list[list[float]]]:
    found: dict[int, list[list[float]]] = {}
    for row in rows:
        found.setdefault(row["frame"], []).append(row["xyxy"])
    return found


def test_video_frames_read_cvat_per_frame_label_files(measure_video, tmp_path):
    """CVAT exports a video task's frame i as frame_<i:06d>.txt (i from 0); no file: no objects."""
    labels = _folder(tmp_path / "cvat", {"frame_000000.txt": LEFT, "frame_000002.txt": LEFT + RIGHT})
    code, err, rows, summary = measure_video(labels)
    assert (
        code == 0 and err == "" and summary["warnings"] == []
    )  # YOLO: a frame without objects needs no file
    assert _boxes_by_frame(rows) == {0: [[64, 48, 96, 72]], 2: [[64, 48, 96, 72], [224, 48, 256, 72]]}
    assert summary["n_frames"] == 4 and summary["n_objects"] == 3


def test_video_frames_read_ultralytics_per_frame_label_files(measure_video, tmp_path):
    """Ultralytics' predict save_txt=True writes <video stem>_<n>.txt, n counting frames from 1."""
    labels = _folder(tmp_path / "ultra", {"v_1.txt": RIGHT, "v_4.txt": LEFT})
    code, err, rows, _ = measure_video(labels)
    assert code == 0 and err == ""
    assert _boxes_by_frame(rows) == {0: [[224, 48, 256, 72]], 3: [[64, 48, 96, 72]]}
    code, err, rows, _ = measure_video(labels, "--stride", "3")  # frames 0 and 3 keep their index
    assert code == 0 and _boxes_by_frame(rows) == {0: [[224, 48, 256, 72]], 3: [[64, 48, 96, 72]]}


def test_video_with_one_label_file_for_the_whole_video_is_warned_naming_the_pattern(measure_video, tmp_path):
    """DIR/v.txt was read for every frame of v.avi; now it is not, and the end-of-run line says what is."""
    labels = _folder(tmp_path / "labels", {"v.txt": LEFT})
    code, err, rows, summary = measure_video(labels)
    expected = (
        f"labels:{labels}: no label file for 4 of 4 video frames (looked for {labels / 'frame_000000.txt'} "
        f"or {labels / 'v_1.txt'}, i.e. frame_<index:06d> as CVAT exports a video or v_<index+1> as "
        f"Ultralytics saves it); counted as video frames without objects; {labels / 'v.txt'} is not read "
        "for a video's frames"
    )
    assert code == 0 and err == f"camrange: warning: {expected}\n"  # once, not per frame
    assert rows == [] and summary["warnings"] == [expected] and summary["n_frames"] == 4


def test_video_frames_match_coco_entries_by_the_same_stems(tmp_path):
    """A COCO export of a video names its images frame_000001.jpg (CVAT) or v_2.jpg."""
    path = tmp_path / "ann.json"
    doc = {
        "images": [{"id": 1, "file_name": "frame_000001.jpg"}, {"id": 2, "file_name": "v_3.jpg"}],
        "categories": [{"id": 3, "name": "car"}],
        "annotations": [
            {"image_id": 1, "category_id": 3, "bbox": [1, 2, 3, 4]},
            {"image_id": 2, "category_id": 3, "bbox": [5, 6, 7, 8]},
        ],
    }
    path.write_text(json.dumps(doc))
    detector = LabelsDetector(path)
    image = np.zeros((120, 320, 3), np.uint8)
    found = [detector(image, f"dir/v.mp4#{i}").xyxy.tolist() for i in range(3)]
    assert found == [[], [[1, 2, 4, 6]], [[5, 6, 12, 14]]]  # bbox x, y, w, h -> xyxy
    assert detector.run_warnings() == [
        f"labels:{path}: no entry for 1 of 3 video frames in its 'images' (matched by file name or stem, "
        "e.g. frame_000000 or v_1, i.e. frame_<index:06d> as CVAT exports a video or v_<index+1> as "
        "Ultralytics saves it); counted as video frames without objects"
    ]


def test_ultralytics_style_files_counted_from_0_are_said_to_be_read_late(measure_video, tmp_path):
    """v_0.txt exists: frame i reads v_<i+1>.txt, so each frame silently got the next one's boxes."""
    labels = _folder(tmp_path / "v0", {"v_0.txt": LEFT, "v_1.txt": RIGHT, "v_2.txt": LEFT, "v_3.txt": RIGHT})
    code, err, _, summary = measure_video(labels)
    assert code == 0 and "v_0.txt exists: frame i reads v_<i+1>.txt" in err, err
    assert summary["warnings"][0].endswith("read one frame late; name them frame_<i:06d>.txt, or from 1")


def test_classes_asked_of_a_label_folder_matching_nothing_fail_no_frame(measure_video, tmp_path):
    """--classes on frames without labels: each was a failed item ('unknown class ...; classes are: ')."""
    code, err, rows, summary = measure_video(_folder(tmp_path / "empty", {}), "--classes", "fence")
    assert code == 0 and rows == [] and summary["n_failed"] == 0
    assert err.count("\n") == 1 and "no label file for 4 of 4 video frames" in err, err
