"""COCO JSON labels with integers of thousands of digits: one line naming the file and the field.

Python refuses to parse an integer of more than 4300 digits (a ``ValueError``
advising ``sys.set_int_max_str_digits``), and one beyond a float (~1.8e308)
overflowed in ``float()``: both were tracebacks of ``camrange measure
--detector labels:coco.json``.
"""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from camrange.camera import Camera, Pinhole, Pose, save_camera
from camrange.detect.labels import read_coco_json
from camrange.errors import CamrangeError

LONG = "1" + "0" * 5000  # past Python's 4300-digit limit
WIDE = "9" * 400  # parses, but no float holds it
# said as tables say a cell (shown_cell): it was 'a number of 5001 digits', '... 400 digits'
LONG_SHOWN = "'1000000000000000'... (5001 characters)"
WIDE_SHOWN = "'9999999999999999'... (400 characters)"


def _coco_text(bbox_w: str = "30", image_id: str = "1", category_id: str = "3") -> str:
    """An instances document of one image and one annotation, with some numbers as given text."""
    doc = {
        "images": [{"id": "@image", "file_name": "a.png"}],
        "categories": [{"id": 3, "name": "car"}],
        "annotations": [{"image_id": "@image", "category_id": "@category", "bbox": [10, 20, "@w", 40]}],
    }
    text = json.dumps(doc)
    for sentinel, number in (("@image", image_id), ("@category", category_id), ("@w", bbox_w)):
        text = text.replace(f'"{sentinel}"', number)
    return text


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"bbox_w": LONG}, f"annotations[0].bbox[2] is out of range, got {LONG_SHOWN}"),
        ({"bbox_w": WIDE}, f"annotations[0].bbox[2] is out of range, got {WIDE_SHOWN}"),
        (
            {"bbox_w": "-" + LONG},
            "annotations[0].bbox[2] is out of range, got '-100000000000000'... (5002 characters)",
        ),
        ({"image_id": LONG}, f"images[0].id is out of range, got {LONG_SHOWN}"),
        ({"category_id": WIDE}, f"annotations[0].category_id is out of range, got {WIDE_SHOWN}"),
    ],
)
def test_an_integer_beyond_a_float_names_its_field(tmp_path, kwargs, needle):
    path = tmp_path / "ann.json"
    path.write_text(_coco_text(**kwargs))
    with pytest.raises(CamrangeError) as info:
        read_coco_json(path)
    assert str(info.value) == f"{path}: {needle}"


def test_ordinary_integers_and_floats_are_unchanged(tmp_path):
    path = tmp_path / "ann.json"
    path.write_text(_coco_text(bbox_w="30.5", image_id=str(2**64)))  # an id past int64 is still an id
    assert read_coco_json(path)["a.png"].xyxy.tolist() == [[10.0, 20.0, 40.5, 60.0]]


def test_measure_with_such_a_coco_file_is_one_line_and_exit_2(cli, tmp_path):
    image = tmp_path / "a.png"
    cv2.imwrite(str(image), np.zeros((480, 640, 3), np.uint8))
    camera = save_camera(Camera(Pinhole(500, 500, 319.5, 239.5, 640, 480), Pose(1.5)), tmp_path / "cam.json")
    labels = tmp_path / "ann.json"
    labels.write_text(_coco_text(bbox_w=LONG))
    code, out, err = cli("measure", image, "--camera", camera, "--detector", f"labels:{labels}", "--json")
    lines = err.strip().splitlines()
    assert code == 2 and out == "" and len(lines) == 1, err
    assert f"ann.json: annotations[0].bbox[2] is out of range, got {LONG_SHOWN}" in lines[0]
    assert "set_int_max_str_digits" not in err
    labels.write_text(json.dumps(json.loads(_coco_text())))  # the same file with ordinary numbers
    code, out, err = cli("measure", image, "--camera", camera, "--detector", f"labels:{labels}", "--json")
    assert code == 0, err


@pytest.mark.parametrize("score", [1.7, -0.2])
def test_a_score_outside_0_1_is_refused_naming_the_annotation(tmp_path, score):
    # it was kept as written (Detections keeps scores), so a --confidence threshold compared a logit
    doc = json.loads(_coco_text())
    doc["annotations"][0]["score"] = score
    path = tmp_path / "results.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(CamrangeError) as refused:
        read_coco_json(path)
    assert str(refused.value) == f"{path}: annotation 0: score must be within [0, 1], got {score:g}"
    doc["annotations"][0]["score"] = 1.0  # the bounds are scores
    path.write_text(json.dumps(doc))
    assert read_coco_json(path)["a.png"].confidence.tolist() == [1.0]
