"""Camera files and flags: a number too large, a non-finite KITTI translation, a value given twice.

Each is one line naming the file and field (or flag), exit 2 (sweep 11,
findings 7, 10 and 11). The calibration values are KITTI's P2 of sequence
2011_09_26 (721.5377 px focal length, rounded) and a 640x480 pinhole.
"""

from __future__ import annotations

import json

import pytest

from camrange.camera import Camera, Pinhole, Pose, camera_to_dict

P2 = "721.5 0 609.5 {t} 0 721.5 172.8 0.2 0 0 1 0.0027"
N400 = "9" * 400
YAML = (
    "%YAML:1.0\n---\nimage_width: {width}\nimage_height: 480\n{more}"
    "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
    "   data: [ 500., 0., 319.5, 0., 500., 239.5, 0., 0., 1. ]\n"
)
MATRIX_900 = (
    "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
    "   data: [ 900., 0., 319.5, 0., 900., 239.5, 0., 0., 1. ]\n"
)


def _one_line(code: int, out: str, err: str) -> None:
    assert code == 2 and len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert len(err) < 200, err


@pytest.mark.parametrize(
    ("translation", "message"),
    [
        ("nan", "P2[0, 3] must be finite, got nan"),
        ("-inf", "P2[0, 3] must be finite, got -inf"),
        ("1e999", "P2[0, 3] is out of range, got 1e999"),
        (N400, "P2[0, 3] is out of range, got '9999999999999999'... (400 characters)"),  # as tables say it
    ],
)
def test_kitti_translation_must_be_finite(cli, tmp_path, translation, message):
    """It printed 'P2 camera centre in the camera-0 frame: x +nan m, y +nan m, z +nan m', exit 0."""
    calib = tmp_path / "calib.txt"
    calib.write_text(f"P2: {P2.format(t=translation)}\n")
    out_file = tmp_path / "k.json"
    code, out, err = cli(
        "camera", "from-kitti", calib, "--size", "1242x375", "--height-m", "1.65", "-o", out_file
    )
    _one_line(code, out, err)
    assert err == f"camrange: error: {calib}: {message}\n" and not out_file.exists()


def test_kitti_finite_translation_still_reads(cli, tmp_path):
    calib = tmp_path / "calib.txt"
    calib.write_text(f"P2: {P2.format(t='44.9')}\n")
    code, out, err = cli(
        "camera", "from-kitti", calib, "--size", "1242x375", "--height-m", "1.65", "-o", tmp_path / "k.json"
    )
    assert code == 0 and "camera centre" in out and "nan" not in out, err


def _camera_json(tmp_path, old: str, new: str, name: str = "cam.json"):
    text = json.dumps(camera_to_dict(Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(1.5))))
    assert text.count(old) == 1
    path = tmp_path / name
    path.write_text(text.replace(old, new))
    return path


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        # said 'must be finite, got inf': the user wrote digits, not inf
        (
            '"fx": 500.0',
            f'"fx": {N400}.0',
            "intrinsics.fx is out of range, got '9999999999999999'... (402 characters)",
        ),
        ('"fx": 500.0', '"fx": 1e999', "intrinsics.fx is out of range, got 1e999"),
        ('"height_m": 1.5', '"height_m": -1e999', "pose.height_m is out of range, got -1e999"),
        ('"width": 640', '"width": 1e999', "intrinsics.width must be from 1 to 65536 px, got 1e999"),
        # 309 digits fit a float: they were echoed whole
        (
            '"width": 640',
            '"width": 1' + "0" * 308,
            "intrinsics.width must be from 1 to 65536 px, got '1000000000000000'... (309 characters)",
        ),
        # a string of 5000 characters was echoed whole
        (
            '"width": 640',
            '"width": "' + "9" * 5000 + '"',
            'intrinsics.width must be a whole number, got "9999999999999999999... (5002 characters)',
        ),
    ],
)
def test_camera_json_number_too_large_is_said_as_written(cli, tmp_path, old, new, message):
    path = _camera_json(tmp_path, old, new)
    code, out, err = cli("camera", "show", path)
    _one_line(code, out, err)
    assert err.startswith(f"camrange: error: {path}: {message}"), err


def test_size_flag_of_thousands_of_digits_is_not_echoed(cli):
    """A 5000-digit --size was a 5078-character line."""
    args = ("--model", "pinhole", "--fx", "500", "--height-m", "1.5")
    code, out, err = cli("camera", "new", *args, "--size", "9" * 5000 + "x480")
    _one_line(code, out, err)
    shown = "'9999999999999999'... (5000 characters)"  # as tables say a cell: was 'a number of 5000 digits'
    assert err == f"camrange: error: --size: width must be at most 65536 px, got {shown}\n"
    code, out, err = cli("camera", "new", *args, "--size", "480x" + "9" * 400)
    shown = "'9999999999999999'... (400 characters)"
    assert err == f"camrange: error: --size: height must be at most 65536 px, got {shown}\n"
    code, out, err = cli("camera", "new", *args, "--size", "9" * 5000 + "y480")
    _one_line(code, out, err)
    assert "(5004 characters)" in err


@pytest.mark.parametrize(
    ("width", "shown"),
    [("9" * 5000, "'9999999999999999'... (5000 characters)"), ("1e999", "1e999"), ("100000", "100000")],
)
def test_opencv_image_width_too_large_is_said_as_written(cli, tmp_path, width, shown):
    """A 5000-digit image_width was OpenCV's saturated 'got 9223372036854775808'; 1e999 'got inf'."""
    path = tmp_path / "cv.yaml"
    path.write_text(YAML.format(width=width, more=""))
    code, out, err = cli("camera", "show", path, "--height-m", "1.5")
    _one_line(code, out, err)
    assert err == f"camrange: error: {path}: image_width must be from 1 to 65536 px, got {shown}\n"


def test_camera_json_key_given_twice_is_refused(cli, tmp_path):
    """JSON kept the last "fx" in silence (fx 900)."""
    path = _camera_json(tmp_path, '"fx": 500.0,', '"fx": 500.0, "fx": 900.0,')
    code, out, err = cli("camera", "show", path)
    _one_line(code, out, err)
    assert err == f"camrange: error: {path}: intrinsics.fx is given more than once\n"
    path = _camera_json(tmp_path, '"format"', '"model": "fisheye", "format"', "top.json")
    code, out, err = cli("range", "--camera", path)
    assert code == 2 and err == f"camrange: error: {path}: model is given more than once\n", err


@pytest.mark.parametrize(
    ("more", "key"),
    [("image_width: 1280\n", "image_width"), (MATRIX_900, "camera_matrix")],
)
def test_opencv_key_given_twice_is_refused(cli, tmp_path, more, key):
    """FileStorage read the first in silence (pinhole 640x480, fx 500); its keys list shows both."""
    path = tmp_path / "cv.yaml"
    text = YAML.format(width=640, more="")
    path.write_text(text + more)
    code, out, err = cli("camera", "show", path, "--height-m", "1.5")
    _one_line(code, out, err)
    assert err == f"camrange: error: {path}: {key} is given more than once\n"
    path.write_text(text)
    code, out, err = cli("camera", "show", path, "--height-m", "1.5")
    assert code == 0 and "640x480" in out, err


@pytest.mark.parametrize("token", ["4.4_85", "\u0664.485", "0x10"])
def test_kitti_values_are_ascii_numbers(cli, tmp_path, token):
    """float() read "4.4_85" as 4.485 and Arabic-Indic digits as numbers (sweep 12)."""
    calib = tmp_path / "calib.txt"
    calib.write_text(f"P2: 721.5 0 609.6 {token} 0 721.5 172.9 0.2 0 0 1 0.003\n", encoding="utf-8")
    code, out, err = cli("camera", "from-kitti", calib, "--size", "1242x375", "--height-m", "1.65")
    assert code == 2 and out == ""
    assert err == f"camrange: error: {calib}: P2 has a non-numeric value ({token!r})\n"
