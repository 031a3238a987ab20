"""JSON inputs refuse a key given twice in one object: json keeps the last in silence.

Camera files already did (naming the field); COCO labels, layout annotations and
synthetic frames (whose embedded camera is a camera file) kept the last copy.
"""

from __future__ import annotations

import json

import pytest

from camrange.detect.labels import read_coco_json
from camrange.errors import CamrangeError
from camrange.omni.layout_io import read_layout_json
from camrange.textfiles import loads_json


def test_loads_json_refuses_a_repeated_key_at_any_depth():
    assert loads_json('{"a": [{"b": 1}, {"b": 2}]}', "f.json") == {"a": [{"b": 1}, {"b": 2}]}  # two objects
    with pytest.raises(CamrangeError, match=r"^f\.json: 'b' is given more than once in one object$"):
        loads_json('{"a": [{"b": 1, "b": 2}]}', "f.json")
    with pytest.raises(CamrangeError, match=r"\.\.\. \(500 characters\) is given more than once"):
        loads_json(json.dumps({"k": 1})[:-1] + ', "' + "k" * 500 + '": 1, "' + "k" * 500 + '": 2}', "f.json")


def test_a_coco_file_with_a_repeated_key_is_refused(tmp_path):
    path = tmp_path / "ann.json"
    path.write_text(
        '{"images": [{"id": 1, "file_name": "a.png", "width": 640, "height": 480}],'
        ' "annotations": [{"image_id": 1, "category_id": 1, "bbox": [1, 2, 3, 4], "bbox": [9, 9, 9, 9]}],'
        ' "categories": [{"id": 1, "name": "car"}]}'
    )
    with pytest.raises(CamrangeError, match=r"ann\.json: 'bbox' is given more than once in one object"):
        read_coco_json(path)


def test_a_layout_annotation_with_a_repeated_key_is_refused(tmp_path):
    path = tmp_path / "room.json"
    points = [{"xyz": p} for p in ([-1, 0, -1], [1, 0, -1], [1, 0, 1], [-1, 0, 1])]
    text = json.dumps({"cameraHeight": 1.6, "layoutHeight": 2.7, "layoutPoints": {"points": points}})
    path.write_text(text.replace('"cameraHeight": 1.6', '"cameraHeight": 1.6, "cameraHeight": 2.0'))
    with pytest.raises(CamrangeError, match=r"room\.json: 'cameraHeight' is given more than once"):
        read_layout_json(path)


def test_eval_synth_skips_a_frame_whose_camera_repeats_a_key(cli, tmp_path):
    code, _, err = cli("synth", "street", "--out", tmp_path / "f", "--frames", "1", "--objects", "2")
    assert code == 0, err
    frame = next((tmp_path / "f").glob("*.json"))
    text = frame.read_text()
    frame.write_text(text.replace('"height_m":', '"height_m": 9.0, "height_m":', 1))
    code, _, err = cli("eval", "synth", tmp_path / "f")
    assert code == 1
    skipped = [line for line in err.splitlines() if line.startswith("camrange: skipped")]
    assert len(skipped) == 1 and "'height_m' is given more than once in one object" in skipped[0], err
