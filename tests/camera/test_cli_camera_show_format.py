"""``camera show``: the ``format`` of an OpenCV calibration is the syntax it is in (XML, JSON, YAML).

It was ``opencv-yaml`` for all three. The calibrations are written by
``cv2.FileStorage`` itself (its format by the suffix), so the reference is
OpenCV's own writer; through a pipe (``/dev/fd/N``, no suffix) the text's
first character tells them, read once.
"""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from camrange.camera import Camera, Pinhole, Pose, save_camera
from camrange.camera.io import FORMAT, read_camera_file_and_format
from tests.camera.test_io_opencv_and_fifo import _fed, posix_only

K = np.array([[500.0, 0.0, 319.5], [0.0, 500.0, 239.5], [0.0, 0.0, 1.0]])


def _calibration(path: Path) -> Path:
    """An OpenCV calibration of a 640x480 camera, written by FileStorage in the syntax of *path*'s suffix."""
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_WRITE)
    fs.write("camera_matrix", K)
    fs.write("distortion_coefficients", np.zeros((1, 5)))
    fs.write("image_width", 640)
    fs.write("image_height", 480)
    fs.release()
    return path


FORMATS = [
    (".xml", "opencv-xml"),
    (".json", "opencv-json"),
    (".yml", "opencv-yaml"),
    (".yaml", "opencv-yaml"),
]


@pytest.mark.parametrize(("suffix", "fmt"), FORMATS)
def test_show_names_the_syntax_of_the_calibration(cli, tmp_path, suffix, fmt):
    path = _calibration(tmp_path / f"cal{suffix}")
    code, out, err = cli("camera", "show", path, "--json")
    assert code == 0, err
    assert json.loads(out)["format"] == fmt
    code, out, err = cli("camera", "show", path)
    assert code == 0, err
    assert out.splitlines()[0] == f"source         {path} ({fmt})"


@posix_only
@pytest.mark.timeout(60)  # a pipe never written would wait for ever
@pytest.mark.parametrize(("suffix", "fmt"), FORMATS)
def test_show_names_the_syntax_of_a_calibration_through_a_pipe(cli, tmp_path, suffix, fmt):
    """A pipe has no suffix and is read once: the format is told from the text that was read."""
    data = _calibration(tmp_path / f"cal{suffix}").read_bytes()
    with _fed(tmp_path, data, "pipe") as path:
        code, out, err = cli("camera", "show", path, "--json")
    assert code == 0 and err == "", err
    assert json.loads(out)["format"] == fmt


def test_a_yaml_calibration_without_a_header_and_a_camera_file_keep_their_formats(cli, tmp_path):
    """Text that is no XML or JSON is YAML, as OpenCV reads it; a camera file says its own format."""
    headerless = tmp_path / "cal.txt"  # a suffix that says nothing: told by the text
    headerless.write_text(
        "camera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n"
        "  data: [500., 0., 319.5, 0., 500., 239.5, 0., 0., 1.]\nimage_width: 640\nimage_height: 480\n"
    )
    assert read_camera_file_and_format(headerless)[1] == "opencv-yaml"
    camera = save_camera(
        Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(1.5)), tmp_path / "c.json"
    )
    code, out, err = cli("camera", "show", camera, "--json")
    assert code == 0, err
    assert json.loads(out)["format"] == FORMAT == "camrange-camera/1"
