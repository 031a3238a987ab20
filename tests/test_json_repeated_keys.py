"""JSON inputs refuse a key given twice in one object: json keeps the last in silence.

Camera files already did (naming the field); COCO labels, layout annotations and
synthetic frames (whose embedded camera is a camera file) kept the last copy.
All of them go through :func:`camrange.textfiles.loads_json`, which names the
field by its path in the document (``annotations[0].bbox``), as camera files
did (``intrinsics.fx``); the other inputs said ``'bbox' is given more than
once in one object``, naming no object.
"""

from __future__ import annotations

import json
import re

import pytest

from camrange.detect.labels import read_coco_json
from camrange.errors import CamrangeError
from camrange.omni.layout_io import read_layout_json
from camrange.textfiles import LongFloat, LongInteger, loads_json


def test_loads_json_refuses_a_repeated_key_at_any_depth():
    assert loads_json('{"a": [{"b": 1}, {"b": 2}]}', "f.json") == {"a": [{"b": 1}, {"b": 2}]}  # two objects
    with pytest.raises(CamrangeError, match=r"^f\.json: a\[0\]\.b is given more than once$"):
        loads_json('{"a": [{"b": 1, "b": 2}]}', "f.json")
    with pytest.raises(
        CamrangeError, match=r"^f\.json: 'kkkk.*'\.\.\. \(500 characters\) is given more than once$"
    ):
        loads_json(json.dumps({"k": 1})[:-1] + ', "' + "k" * 500 + '": 1, "' + "k" * 500 + '": 2}', "f.json")
    with pytest.raises(CamrangeError, match=r"^f\.json: a is given more than once$"):  # the document's own
        loads_json('{"a": 1, "a": 2}', "f.json")
    with pytest.raises(CamrangeError, match=r"^f\.json: \[1\]\.c\.d is given more than once$"):
        loads_json('[{}, {"c": {"d": 1, "d": 2}}]', "f.json")


@pytest.mark.parametrize(
    ("text", "field"),
    [
        # the first in the document, not the first the parser closes (it named the inner 'b')
        ('{"x": {"a": 1, "a": 2, "y": {"b": 1, "b": 2}}}', "x.a"),
        ('{"x": [{"b": 1, "b": 2}], "x": 3}', "x"),
        ('{"p": {"b": 1, "b": 2}, "q": {"c": 1, "c": 2}}', "p.b"),
    ],
)
def test_loads_json_names_the_first_repeat_in_document_order(text, field):
    with pytest.raises(CamrangeError, match=rf"^f\.json: {re.escape(field)} is given more than once$"):
        loads_json(text, "f.json")


def test_a_repeat_and_a_long_integer_are_named_in_document_order():
    long = "9" * 5000
    with pytest.raises(CamrangeError) as info:
        loads_json('{"a": [' + long + '], "b": {"c": 1, "c": 2}}', "f.json")
    # said as tables say a cell (shown_cell): it was 'a number of 5000 digits'
    assert str(info.value) == "f.json: a[0] is out of range, got '9999999999999999'... (5000 characters)"
    with pytest.raises(CamrangeError, match=r"^f\.json: a\.c is given more than once$"):
        loads_json('{"a": {"c": 1, "c": 2}, "b": [' + long + "]}", "f.json")


def test_loads_json_keeps_long_numbers_for_a_caller_that_checks_them():
    doc = loads_json('{"w": ' + "9" * 5000 + ', "f": 1e999, "n": 2.5}', "f.json", long_numbers="keep")
    assert isinstance(doc["w"], LongInteger) and doc["w"].digits == 5000
    assert isinstance(doc["f"], LongFloat) and doc["f"].text == "1e999"
    assert doc["n"] == 2.5
    with pytest.raises(
        CamrangeError, match=r"^f\.json: w is given more than once$"
    ):  # repeats: refused still
        loads_json('{"w": 1, "w": 2}', "f.json", long_numbers="keep")


def test_a_coco_file_with_a_repeated_key_is_refused(tmp_path):
    path = tmp_path / "ann.json"
    path.write_text(
        '{"images": [{"id": 1, "file_name": "a.png", "width": 640, "height": 480}],'
        ' "annotations": [{"image_id": 1, "category_id": 1, "bbox": [1, 2, 3, 4], "bbox": [9, 9, 9, 9]}],'
        ' "categories": [{"id": 1, "name": "car"}]}'
    )
    with pytest.raises(CamrangeError, match=r"ann\.json: annotations\[0\]\.bbox is given more than once$"):
        read_coco_json(path)


def test_a_layout_annotation_with_a_repeated_key_is_refused(tmp_path):
    path = tmp_path / "room.json"
    points = [{"xyz": p} for p in ([-1, 0, -1], [1, 0, -1], [1, 0, 1], [-1, 0, 1])]
    text = json.dumps({"cameraHeight": 1.6, "layoutHeight": 2.7, "layoutPoints": {"points": points}})
    path.write_text(text.replace('"cameraHeight": 1.6', '"cameraHeight": 1.6, "cameraHeight": 2.0'))
    with pytest.raises(CamrangeError, match=r"room\.json: cameraHeight is given more than once$"):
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
    # named as the camera file's own field is named (pose.height_m), within the frame
    assert len(skipped) == 1 and skipped[0].endswith(": camera.pose.height_m is given more than once"), err
