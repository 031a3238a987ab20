"""An OpenCV calibration's image size that holds no number is said as such.

OpenCV's ``FileNode.real()`` of a string, a list, a map or nothing is 1.8e308
(``DBL_MAX``), and its JSON reader takes ``true`` as 1: the sizes were said as
out of range (``image_width must be from 1 to 65536 px, got "640"``, ``got
1.79769e+308``) or read as a 1 px wide image. Files are written by
``cv2.FileStorage`` and one value is edited by hand.
"""

from __future__ import annotations

import re

import cv2
import numpy as np
import pytest

from camrange.camera.io import read_camera_file
from camrange.errors import CamrangeError

K = np.array([[500.0, 0, 320], [0, 500.0, 240], [0, 0, 1]])


def _written(tmp_path, ext: str) -> str:
    path = str(tmp_path / f"base.{ext}")
    fs = cv2.FileStorage(path, cv2.FILE_STORAGE_WRITE)
    fs.write("image_width", 640)
    fs.write("image_height", 480)
    fs.write("camera_matrix", K)
    fs.write("distortion_coefficients", np.zeros((1, 5)))
    fs.release()
    with open(path, encoding="utf-8") as f:
        return f.read()


@pytest.mark.parametrize(
    ("ext", "width", "what"),
    [
        ("yml", '"640"', "the text '640'"),
        ("yml", "[640]", "a list"),
        ("yml", "{a: 640}", "a map"),
        ("xml", "", "nothing"),
        ("xml", "640 480", "a list"),
        ("json", "true", "true"),
    ],
)
def test_a_size_that_holds_no_number_is_said_so(tmp_path, ext, width, what):
    text = _written(tmp_path, ext)
    text, n = re.subn(r"(image_width(?:\": |: |>))640", lambda m: m.group(1) + width, text)
    assert n == 1
    path = tmp_path / f"cal.{ext}"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(CamrangeError) as info:
        read_camera_file(path)
    assert str(info.value) == f"{path}: image_width must be a whole number of pixels, got {what}"


@pytest.mark.parametrize("ext", ["yml", "xml", "json"])
def test_a_size_written_as_opencv_writes_it_still_reads(tmp_path, ext):
    path = tmp_path / f"cal.{ext}"
    path.write_text(_written(tmp_path, ext), encoding="utf-8")
    model = read_camera_file(path)
    assert (model.width, model.height) == (640, 480)
