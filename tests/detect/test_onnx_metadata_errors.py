"""Malformed metadata in an ONNX model: one line naming the model and the key."""

from __future__ import annotations

import numpy as np
import pytest

from camrange.detect.onnx_yolo import OnnxYoloDetector
from camrange.errors import CamrangeError

ROWS = np.array([[[32, 32, 20, 10, 0.9, 0.8, 0.1]]], np.float32)  # one YOLOv5 row, 2 classes


@pytest.mark.parametrize(
    ("metadata", "words"),
    [
        # was ValueError "invalid literal for int() with base 10: 'a'" (a traceback)
        ({"names": "{'a': 'x', 'b': 'y'}"}, "metadata 'names' is neither a list of class names nor a dict"),
        # was read as no names: the classes numbered in silence, or a confusing layout error
        ({"names": "{" + "9" * 5000 + ": 'x', 1: 'y'}"}, "metadata 'names' is neither"),
        ({"names": "person, car"}, "metadata 'names' is neither"),
        # ids used only to sort: classes renumbered in silence (a class's name gives its height)
        ({"names": "{0: 'a', 5: 'b'}"}, "a dict of class ids 0 to N-1 to names"),
        ({"names": "{1: 'a', 2: 'b'}"}, "metadata 'names' is neither"),
        ({"names": '{"0": "a", "00": "b"}'}, "metadata 'names' is neither"),
        ({"names": "{0: 'a', 1: None}"}, "metadata 'names' is neither"),
        ({"names": "{0: 'a', True: 'b'}"}, "metadata 'names' is neither"),
        ({"names": "[1, 2]"}, "metadata 'names' is neither"),
        # was Python's "use sys.set_int_max_str_digits() to increase the limit"
        (
            {"names": '["a", "b"]', "anchors": "[[" + "9" * 5000 + ", 2]]"},
            "metadata 'anchors': [0][0] is out of range, got '9999999999999999'... (5000 characters)",
        ),
        ({"names": '["a", "b"]', "anchors": "[[1, 2"}, "metadata 'anchors' is not JSON (Expecting"),
    ],
)
def test_malformed_metadata_is_one_error_naming_the_key(const_model, metadata, words):
    path = const_model([ROWS], metadata=metadata)
    with pytest.raises(CamrangeError) as info:
        OnnxYoloDetector(path)
    assert str(info.value).startswith(f"{path}: ") and words in str(info.value), str(info.value)
    assert "set_int_max_str_digits" not in str(info.value)


def test_well_formed_names_still_read(const_model):
    for names in ('["a", "b"]', "{0: 'a', 1: 'b'}", '{"1": "b", "0": "a"}'):
        assert OnnxYoloDetector(const_model([ROWS], metadata={"names": names})).class_names == ("a", "b")
