"""OpenCV calibrations read as camera files (JSON) are: repeats at any depth, long numbers, FIFOs.

Before: a key repeated inside a map (``camera_matrix``'s ``data`` given twice)
was read from its first copy in silence (only the top level was checked); an
integer of 40 digits was read by OpenCV's parser as 9223372036854775807
(``strtoll`` saturates) and said ``got 9.22337e+18``, where a camera file says
``got 1e+40``; one of 400 digits the same. A camera file given as a FIFO: a
named one ``cam.yml`` was "no such file" (``is_file()``), and bash's
``<(cat cam.yml)``, ``/dev/fd/63``, has no suffix and was read as JSON ("not
valid JSON"); a JSON camera FIFO was read once to its end, as ``cat`` reads it.

The calibration is a 640x480 pinhole of focal length 500 px (OpenCV's
calibration sample writes the file in this form).
"""

from __future__ import annotations

import contextlib
import json
from pathlib import Path

import pytest

from camrange.camera import Camera, Pinhole, Pose, camera_to_dict, load_camera, read_opencv_yaml
from camrange.camera.io import read_camera_file
from tests.fed_paths import fed, posix_only

DATA = "[ {fx}, 0., 319.5, 0., 500., 239.5, 0., 0., 1. ]"
YAML = (
    "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
    "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: {data}\n{more}"
    "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
    "   data: [ {k1}, 0., 0., 0., 0. ]\n"
)
XML = (
    '<?xml version="1.0"?>\n<opencv_storage>\n<image_width>640</image_width>\n'
    "<image_height>480</image_height>\n"
    '<camera_matrix type_id="opencv-matrix">\n  <rows>3</rows>\n  <cols>3</cols>\n  <dt>d</dt>\n'
    "  <data>{fx} 0. 319.5 0. 500. 239.5 0. 0. 1.</data>{more}</camera_matrix>\n"
    '<distortion_coefficients type_id="opencv-matrix">\n  <rows>5</rows>\n  <cols>1</cols>\n  <dt>d</dt>\n'
    "  <data>{k1} 0. 0. 0. 0.</data></distortion_coefficients>\n</opencv_storage>\n"
)
N40 = "9" * 40
N400 = "9" * 400


def _yaml(fx: str = "500.", k1: str = "0.", more: str = "") -> str:
    return YAML.format(data=DATA.format(fx=fx), more=more, k1=k1)


def _xml(fx: str = "500.", k1: str = "0.", more: str = "") -> str:
    return XML.format(fx=fx, more=more, k1=k1)


def _one_line(code: int, out: str, err: str) -> str:
    assert code == 2 and out == "" and len(err.splitlines()) == 1 and "Traceback" not in err, err
    return err


# -- a key given twice in a nested map ------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "text", "field"),
    [
        # FileStorage read the first copy: fx 500, in silence
        ("cv.yml", _yaml(more=f"   data: {DATA.format(fx='900.')}\n"), "camera_matrix.data"),
        ("cv.yml", _yaml().replace("   dt: d\n", "   dt: d\n   dt: f\n", 1), "camera_matrix.dt"),
        ("cv.xml", _xml(more="<data>900. 0. 319.5 0. 900. 239.5 0. 0. 1.</data>"), "camera_matrix.data"),
        ("cv.yml", _yaml() + "views:\n   - { n: 1, n: 2 }\n", "views[0].n"),  # in a list, too
    ],
)
def test_an_opencv_key_given_twice_in_a_map_is_refused_naming_its_field(cli, tmp_path, name, text, field):
    path = tmp_path / name
    path.write_text(text)
    err = _one_line(*cli("camera", "show", path, "--height-m", "1.5"))
    assert err == f"camrange: error: {path}: {field} is given more than once\n"


def test_the_json_camera_file_says_its_repeat_the_same_way(cli, tmp_path):
    """The form the OpenCV message follows (tests/camera/test_camera_files_bad_values.py)."""
    path = tmp_path / "cam.json"
    text = json.dumps(camera_to_dict(Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(1.5))))
    path.write_text(text.replace('"fx": 500.0', '"fx": 500.0, "fx": 900.0'))
    err = _one_line(*cli("camera", "show", path))
    assert err == f"camrange: error: {path}: intrinsics.fx is given more than once\n"


def test_maps_and_lists_without_repeats_still_read(cli, tmp_path):
    path = tmp_path / "cv.yml"
    path.write_text(_yaml() + "views:\n   - { n: 1 }\n   - { n: 1 }\n")  # the same key in two maps
    code, out, err = cli("camera", "show", path, "--height-m", "1.5")
    assert code == 0 and "fx 500" in out, err


# -- integers too long for OpenCV's parser -------------------------------------------------


@pytest.mark.parametrize("fmt", ["yml", "xml"])
def test_a_40_digit_focal_length_is_its_value_as_in_a_json_camera_file(cli, tmp_path, fmt):
    """It said 'got 9.22337e+18' (int64's largest, where strtoll saturates); JSON says 1e+40."""
    path = tmp_path / f"cv.{fmt}"
    path.write_text(_yaml(fx=N40) if fmt == "yml" else _xml(fx=N40))
    err = _one_line(*cli("camera", "show", path, "--height-m", "1.5"))
    assert err == f"camrange: error: {path}: fx must be a focal length from 0.001 to 1e+09 px, got 1e+40\n"
    cam = tmp_path / "cam.json"
    text = json.dumps(camera_to_dict(Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(1.5))))
    cam.write_text(text.replace('"fx": 500.0', f'"fx": {N40}'))
    err = _one_line(*cli("camera", "show", cam))
    assert err.endswith(": intrinsics.fx must be a focal length from 0.001 to 1e+09 px, got 1e+40\n"), err


@pytest.mark.parametrize("fmt", ["yml", "xml"])
@pytest.mark.parametrize(
    ("fx", "k1", "message"),
    [
        # as a camera file says 'intrinsics.fx is out of range, got ...'; it was 'got 9.22337e+18'
        (N400, "0.", "camera_matrix[0, 0] is out of range, got '9999999999999999'... (400 characters)"),
        ("-" + N400, "0.", "camera_matrix[0, 0] is out of range, got '-999999999999999'... (401 characters)"),
        ("1e999", "0.", "camera_matrix[0, 0] is out of range, got 1e999"),  # was 'must be finite, got inf'
        (
            "500.",
            N400,
            "distortion_coefficients[0] is out of range, got '9999999999999999'... (400 characters)",
        ),
        ("500.", "-1e999", "distortion_coefficients[0] is out of range, got -1e999"),
        (".inf", "0.", "camera_matrix[0, 0] must be finite, got inf"),  # inf as written: unchanged
    ],
)
def test_a_number_beyond_a_float_is_out_of_range_as_written(cli, tmp_path, fmt, fx, k1, message):
    path = tmp_path / f"cv.{fmt}"
    path.write_text(_yaml(fx=fx, k1=k1) if fmt == "yml" else _xml(fx=fx, k1=k1))
    err = _one_line(*cli("camera", "show", path, "--height-m", "1.5"))
    assert err == f"camrange: error: {path}: {message}\n"


@pytest.mark.parametrize(
    ("width", "shown"),
    [
        ("9223372036854775807", "9223372036854775807"),  # int64's largest: read by strtoll, as before
        ("9223372036854775808", "9223372036854775808"),  # one more: was saturated, the same text
        (N40, "'9999999999999999'... (40 characters)"),
    ],
)
def test_an_image_width_past_64_bits_is_said_as_written(cli, tmp_path, width, shown):
    path = tmp_path / "cv.yml"
    path.write_text(_yaml().replace("image_width: 640", f"image_width: {width}"))
    err = _one_line(*cli("camera", "show", path, "--height-m", "1.5"))
    assert err == f"camrange: error: {path}: image_width must be from 1 to 65536 px, got {shown}\n"


def test_numbers_of_19_digits_or_fewer_are_read_as_before(tmp_path):
    """Only integers beyond 64 bits are given to OpenCV as floats; a long fraction is untouched."""
    path = tmp_path / "cv.yml"
    path.write_text(_yaml(fx="500.00000000000000000000000", k1="-0.1000000000000000000001"))
    model = read_opencv_yaml(path)
    assert (model.fx, model.k1, model.width) == (500.0, -0.1, 640)


# -- FIFOs and pipes --------------------------------------------------------------------


def _fed(
    tmp_path: Path, data: bytes, how: str, name: str = "cam.yml"
) -> contextlib.AbstractContextManager[Path]:
    """:func:`tests.fed_paths.fed`, a FIFO named as a calibration (``cam.yml``) unless told."""
    return fed(tmp_path, data, how, name)


def _json_camera() -> str:
    return json.dumps(camera_to_dict(Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(1.5))))


@posix_only
@pytest.mark.timeout(60)  # a FIFO never written would wait for ever
@pytest.mark.parametrize("how", ["fifo", "pipe"])
@pytest.mark.parametrize(("name", "text"), [("cam.yml", _yaml()), ("cam.xml", _xml()), ("cam.json", None)])
def test_camera_show_reads_a_fifo_as_a_regular_file(cli, tmp_path, how, name, text):
    """A named FIFO cam.yml was 'no such file'; a pipe (no suffix) of YAML 'not valid JSON'."""
    text = _json_camera() if text is None else text
    regular = tmp_path / "regular" / name
    regular.parent.mkdir()
    regular.write_text(text)
    opencv = name != "cam.json"
    pose = ("--height-m", "1.5") if opencv else ()
    code, expected, err = cli("camera", "show", regular, *pose, "--json")
    assert code == 0, err
    with _fed(tmp_path, text.encode(), how, name) as path:
        code, out, err = cli("camera", "show", path, *pose, "--json")
    assert code == 0 and err == "", err
    doc, want = json.loads(out), json.loads(expected)
    assert doc.pop("source") == str(path) and want.pop("source") == str(regular)
    assert doc == want


@posix_only
@pytest.mark.timeout(60)
@pytest.mark.parametrize("how", ["fifo", "pipe"])
def test_range_refuses_a_fifo_of_yaml_as_it_refuses_the_file(cli, tmp_path, how):
    """No pose in an OpenCV calibration: the same line as for cam.yml (the FIFO was 'no such file')."""
    with _fed(tmp_path, _yaml().encode(), how) as path:
        err = _one_line(*cli("range", "--camera", path))
    assert err.startswith(f"camrange: error: {path}: an OpenCV calibration holds no pose"), err
    with _fed(tmp_path, _json_camera().encode(), how, "cam.json") as path:
        code, out, err = cli("range", "--camera", path)
    assert code == 0 and "blind area" in out, err


@posix_only
@pytest.mark.timeout(60)
def test_from_opencv_reads_a_pipe(cli, tmp_path):
    """It said '/dev/fd/N: an OpenCV calibration file ends in .xml, .yaml, .yml'."""
    with _fed(tmp_path, _yaml().encode(), "pipe") as path:
        code, out, err = cli("camera", "from-opencv", path, "--height-m", "1.5")
    assert code == 0 and json.loads(out)["intrinsics"]["fx"] == 500.0, err
    (tmp_path / "cam.json").write_text(_json_camera())
    err = _one_line(*cli("camera", "from-opencv", tmp_path / "cam.json", "--height-m", "1.5"))
    # was 'an OpenCV calibration file ends in .xml, .yaml, .yml': an OpenCV calibration may be JSON
    assert "a camrange camera file, not an OpenCV calibration: needs no conversion" in err


def test_a_file_named_neither_way_is_read_by_its_text(tmp_path):
    """Named without .yml/.yaml/.xml/.json: %YAML or < begins an OpenCV file; else the suffix decides."""
    for name, text in (("calib", _yaml()), ("calib.txt", _xml()), ("cam", _json_camera())):
        (tmp_path / name).write_text(text)
    assert isinstance(read_camera_file(tmp_path / "calib"), Pinhole)
    assert isinstance(read_camera_file(tmp_path / "calib.txt"), Pinhole)
    assert load_camera(tmp_path / "cam").model.fx == 500.0
    (tmp_path / "yaml.json").write_text(_yaml())
    with pytest.raises(ValueError, match=r"yaml\.json: not valid JSON"):  # .json: read as JSON
        read_camera_file(tmp_path / "yaml.json")
