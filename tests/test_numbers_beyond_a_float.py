"""Numbers too large or too small for a float, as every file and flag reads and says them.

* A long number's shortened form kept its first 16 characters only:
  ``1.000...(20 0s)e999`` was ``'1.00000000000000'... (26 characters)``,
  hiding the exponent that puts it out of range. It is kept in view now
  (``'1.00000000000000'...'e999' (26 characters)``); text is said as before.
* ``loads_json`` (COCO labels, layout annotations, synthetic frames, ONNX
  metadata) refused an integer beyond a float but read ``1e999`` as inf in
  silence: it is refused the same way, naming the field.
* A number not 0 as written that a float makes 0.0 (``1e-400``) was refused
  as ``got 0.0``, a value the user never wrote: a flag or a camera file's
  number (camrange JSON, OpenCV, KITTI calib) is now refused as ``too small
  to be told from 0``, said as written. ``5e-324`` is a float (the smallest
  subnormal, 2^-1074: IEEE 754 binary64), and is read.
"""

from __future__ import annotations

import json
import math

import pytest
import typer

from camrange.camera import Camera, Pinhole, Pose, camera_to_dict
from camrange.cli._flags import number_flag
from camrange.detect.labels import read_coco_json
from camrange.errors import CamrangeError
from camrange.omni.layout_io import read_layout_json
from camrange.tables import read_columns
from camrange.textfiles import TinyFloat, loads_json, shown_cell, underflows, written_number

LONG_1E999 = "1." + "0" * 20 + "e999"  # 26 characters: 1e999, too large for a float
LONG_1E999_SHOWN = "'1.00000000000000'...'e999' (26 characters)"
CAMERA_NEW = ("camera", "new", "--model", "pinhole", "--size", "640x480", "--fx", "500")
TINY = "the smallest number other than 0 is +-5e-324"


# 1. The shortened form keeps a number's exponent in view


@pytest.mark.parametrize(
    ("text", "shown"),
    [
        (LONG_1E999, LONG_1E999_SHOWN),  # was "'1.00000000000000'... (26 characters)"
        ("-1" + "0" * 30 + "E-400", "'-100000000000000'...'E-400' (37 characters)"),
        ("0." + "0" * 30 + "1e+5", "'0.00000000000000'...'e+5' (36 characters)"),
        # an exponent past 16 characters: its last 16
        ("1." + "0" * 20 + "e" + "0" * 20 + "999", "'1.00000000000000'...'0000000000000999' (46 characters)"),
        # as before: the e among the first 16 characters, a number without one, and text
        ("1e" + "9" * 14, "'1e99999999999999'"),
        ("1e" + "9" * 400, "'1e99999999999999'... (402 characters)"),
        ("1e" + "0" * 20 + "5", "'1e00000000000000'... (23 characters)"),
        ("9" * 400, "'9999999999999999'... (400 characters)"),
        ("x" * 30 + "e999", "'xxxxxxxxxxxxxxxx'... (34 characters)"),
        ("1." + "0" * 20 + "e999x", "'1.00000000000000'... (27 characters)"),  # no number
    ],
)
def test_a_shortened_number_keeps_its_exponent_in_view(text, shown):
    assert shown_cell(text) == shown


ZEROS_1 = "0." + "0" * 400 + "1"  # 403 characters: 1e-401, too small for a float


@pytest.mark.parametrize(
    ("text", "shown"),
    [
        # a fraction its first 16 characters show as 0: its last nonzero digit kept in view (it was
        # "'0.00000000000000'... (403 characters)", a 0 to read, as the exponent was before)
        (ZEROS_1, "'0.00000000000000'...'0000000000000001' (403 characters)"),
        ("-" + ZEROS_1, "'-0.0000000000000'...'0000000000000001' (404 characters)"),
        ("." + "0" * 400 + "25", "'.000000000000000'...'0000000000000025' (403 characters)"),
        # zeros after it: said to follow ("..." after the digit)
        (ZEROS_1 + "0" * 50, "'0.00000000000000'...'0000000000000001'... (453 characters)"),
        # the digit within 32 characters: one piece (the whole of it when it ends there)
        ("0." + "0" * 20 + "7", "'0.000000000000000000007'"),
        ("0." + "0" * 20 + "7" + "0" * 20, "'0.000000000000000000007'... (43 characters)"),
        # as before: a nonzero digit among the first 16 characters, an integer, a fraction of zeros
        ("-" + "9" * 400 + ".5", "'-999999999999999'... (403 characters)"),
        ("1." + "0" * 400 + "1", "'1.00000000000000'... (403 characters)"),
        ("0." + "0" * 400, "'0.00000000000000'... (402 characters)"),
        ("0" * 400, "'0000000000000000'... (400 characters)"),
    ],
)
def test_a_shortened_fraction_keeps_its_last_nonzero_digit_in_view(text, shown):
    assert shown_cell(text) == shown
    assert written_number(f" {text} ") == shown
    assert written_number(text) == (text if len(text) <= 20 else shown)


def test_a_long_number_is_said_with_its_exponent_by_a_flag_a_camera_file_and_a_table(cli, tmp_path):
    code, out, err = cli(*CAMERA_NEW, "--height-m", LONG_1E999)
    assert code == 2 and out == ""
    assert err == (
        f"camrange: error: Invalid value for '--height-m': {LONG_1E999_SHOWN} is out of range "
        "(a number must be within +-1.797e308) (see 'camrange camera new --help')\n"
    )
    camera = tmp_path / "cam.json"
    doc = json.dumps(camera_to_dict(Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(1.5))))
    camera.write_text(doc.replace('"fx": 500.0', f'"fx": {LONG_1E999}'))
    code, _, err = cli("camera", "show", camera)
    assert (
        code == 2
        and err == f"camrange: error: {camera}: intrinsics.fx is out of range, got {LONG_1E999_SHOWN}\n"
    )
    table = tmp_path / "t.csv"
    table.write_text(f"x\n{LONG_1E999}\n")
    with pytest.raises(CamrangeError) as info:
        read_columns(table, ["x"])
    assert str(info.value) == f"{table}:2: column 'x': {LONG_1E999_SHOWN} is not a finite number"


# 2. loads_json refuses a float beyond a float's range (and one too small for it), by its field


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('{"a": [1, 1e999]}', "f.json: a[1] is out of range, got 1e999"),  # was {'a': [1, inf]}
        ('{"a": {"b": -1E+999}}', "f.json: a.b is out of range, got -1E+999"),
        ('[2.5, {"c": ' + LONG_1E999 + "}]", f"f.json: [1].c is out of range, got {LONG_1E999_SHOWN}"),
        (
            "1" + "0" * 400 + ".5",
            "f.json: the document is out of range, got '1000000000000000'... (403 characters)",
        ),
        ('{"a": [1e-400]}', "f.json: a[0] is too small to be told from 0, got 1e-400"),  # was 0.0
        (  # its 1 in view: it was "'0.00000000000000'... (403 characters)", a 0 to read
            '{"a": 0.' + "0" * 400 + "1}",
            "f.json: a is too small to be told from 0, got '0.00000000000000'...'0000000000000001' "
            "(403 characters)",
        ),
    ],
)
def test_loads_json_refuses_a_float_a_float_cannot_hold_naming_its_field(text, message):
    with pytest.raises(CamrangeError) as info:
        loads_json(text, "f.json")
    assert str(info.value) == message


def test_loads_json_reads_the_floats_a_float_holds():
    doc = loads_json('{"a": [5e-324, 1.7976931348623157e308, 0e-400, -0.0, 1e-300, 1e+99, 2.5]}', "f.json")
    assert doc["a"] == [5e-324, 1.7976931348623157e308, 0.0, -0.0, 1e-300, 1e99, 2.5]
    assert all(type(v) is float for v in doc["a"])
    # JSON's Infinity (no number written) is left to the caller, as before
    assert loads_json('{"a": Infinity}', "f.json") == {"a": math.inf}
    # a document whose floats Python's json reads itself (no exponent of 3 digits, no 200 digits)
    assert loads_json('{"e100": "e-400", "a": [1.5e-99]}', "f.json") == {"e100": "e-400", "a": [1.5e-99]}


def test_loads_json_keeps_a_float_too_small_for_a_caller_that_checks_it():
    doc = loads_json('{"a": 1e-400, "b": 5e-324}', "f.json", long_numbers="keep")
    assert isinstance(doc["a"], TinyFloat) and doc["a"].text == "1e-400" and doc["a"] == 0.0
    assert type(doc["b"]) is float and doc["b"] == 5e-324


def test_a_coco_file_and_a_layout_file_refuse_1e999_by_its_field(tmp_path):
    coco = tmp_path / "ann.json"
    coco.write_text(
        '{"images": [{"id": 1, "file_name": "a.png", "width": 640, "height": 480}],'
        ' "annotations": [{"image_id": 1, "category_id": 1, "bbox": [1, 2, 1e999, 4]}],'
        ' "categories": [{"id": 1, "name": "car"}]}'
    )
    with pytest.raises(CamrangeError) as info:
        read_coco_json(coco)
    assert str(info.value) == f"{coco}: annotations[0].bbox[2] is out of range, got 1e999"
    layout = tmp_path / "room.json"
    layout.write_text('{"layoutHeight": 1e999, "cameraHeight": 1.6}')
    with pytest.raises(CamrangeError) as info:
        read_layout_json(layout)
    assert str(info.value) == f"{layout}: layoutHeight is out of range, got 1e999"


# 4. A number too small to be told from 0: refused as written, not as the 0.0 it became


@pytest.mark.parametrize(
    ("text", "expected"),
    [("1e-400", True), ("-2e-324", True), ("0." + "0" * 400 + "1", True), ("5e-324", False),
     ("3e-324", False), ("0e-400", False), ("-0.0", False), ("1", False)],
)  # fmt: skip
def test_underflows_says_a_number_not_0_as_written_that_is_0_as_a_float(text, expected):
    """2e-324 is below half of 2^-1074 (4.94e-324) and rounds to 0; 3e-324 rounds to 2^-1074."""
    assert underflows(text) is expected


@pytest.mark.parametrize(
    ("value", "shown"),
    [("1e-400", "'1e-400'"), ("-1E-400", "'-1E-400'"), ("2e-324", "'2e-324'"),
     ("1." + "0" * 20 + "e-400", "'1.00000000000000'...'e-400' (27 characters)")],
)  # fmt: skip
def test_a_flag_too_small_to_be_told_from_0_is_said_as_written(cli, value, shown):
    code, out, err = cli(*CAMERA_NEW, "--height-m", value)  # was "--height-m must be ..., got 0.0"
    assert code == 2 and out == ""
    assert err == (
        f"camrange: error: Invalid value for '--height-m': {shown} is too small to be told from 0 "
        f"({TINY}) (see 'camrange camera new --help')\n"
    )


def test_the_smallest_float_and_a_zero_with_an_exponent_are_read():
    assert number_flag("5e-324") == 5e-324 == 2.0**-1074  # IEEE 754 binary64's smallest subnormal
    assert number_flag("3e-324") == 2.0**-1074  # rounds to it
    assert number_flag("0e-400") == 0.0 and number_flag("-0e-400") == 0.0
    with pytest.raises(typer.BadParameter, match="too small to be told from 0"):
        number_flag("-1e-400")


def _camera_file(tmp_path, old, new):
    text = json.dumps(camera_to_dict(Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(1.5))))
    assert text.count(old) == 1
    path = tmp_path / "cam.json"
    path.write_text(text.replace(old, new))
    return path


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ('"fx": 500.0', '"fx": 1e-400', "intrinsics.fx is too small to be told from 0, got 1e-400"),
        ('"k1": 0.0', '"k1": -1e-400', "intrinsics.k1 is too small to be told from 0, got -1e-400"),
        ('"height_m": 1.5', '"height_m": 1e-400', "pose.height_m is too small to be told from 0, got 1e-400"),
        ('"width": 640', '"width": 1e-400', "intrinsics.width must be from 1 to 65536 px, got 1e-400"),
    ],
)
def test_a_camera_file_number_too_small_to_be_told_from_0_is_said_as_written(
    cli, tmp_path, old, new, message
):
    path = _camera_file(tmp_path, old, new)
    code, _, err = cli("camera", "show", path)  # was "intrinsics.fx must be a positive ..., got 0.0"
    assert code == 2 and err == f"camrange: error: {path}: {message}\n"


def test_a_camera_file_of_the_smallest_float_is_read(cli, tmp_path):
    path = _camera_file(tmp_path, '"k1": 0.0', '"k1": 5e-324')
    code, _, err = cli("camera", "show", path)
    assert code == 0, err


OPENCV_YAML = (
    "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
    "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
    "   data: [ {fx}, 0., 319.5, 0., 500., 239.5, 0., 0., 1. ]\n"
    "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
    "   data: [ {k1}, 0., 0., 0., 0. ]\n"
)


@pytest.mark.parametrize(
    ("fx", "k1", "message"),
    [
        (
            "1e-400",
            "0.",
            "camera_matrix[0, 0] is too small to be told from 0, got 1e-400",
        ),  # was fx ... got 0.0
        (
            "500.",
            "-1e-400",
            "distortion_coefficients[0] is too small to be told from 0, got -1e-400",
        ),  # was read as 0
    ],
)
def test_an_opencv_number_too_small_to_be_told_from_0_is_said_as_written(cli, tmp_path, fx, k1, message):
    path = tmp_path / "cv.yml"
    path.write_text(OPENCV_YAML.format(fx=fx, k1=k1))
    code, _, err = cli("camera", "show", path)
    assert code == 2 and err == f"camrange: error: {path}: {message}\n"


def test_a_kitti_calib_number_too_small_to_be_told_from_0_is_said_as_written(cli, tmp_path):
    """KITTI's P2 of 2011_09_26 (721.5377 px focal length, rounded), its fx written 1e-400."""
    calib = tmp_path / "calib.txt"
    calib.write_text("P2: 1e-400 0 609.5 44.9 0 721.5 172.8 0.2 0 0 1 0.0027\n")
    code, _, err = cli(
        "camera", "from-kitti", calib, "--size", "1242x375", "--height-m", "1.65", "-o", tmp_path / "k.json"
    )
    assert (
        code == 2
        and err == f"camrange: error: {calib}: P2[0, 0] is too small to be told from 0, got 1e-400\n"
    )


def test_a_table_cell_and_a_label_field_too_small_to_be_told_from_0_are_said_as_written(tmp_path):
    # a CSV table (tables.read_columns) and a YOLO label (labels._fields) read 1e-400 as 0.0 in silence
    from camrange.detect.labels import read_yolo_txt

    table = tmp_path / "t.csv"
    table.write_text("truth,est\n5,1e-400\n5,4.5\n")
    with pytest.raises(CamrangeError) as refused:
        read_columns(table, ["truth", "est"])
    assert str(refused.value) == f"{table}:2: column 'est': '1e-400' is too small to be told from 0"
    table.write_text("truth,est\n5,5e-324\n")  # the smallest float: read
    assert read_columns(table, ["truth", "est"])["est"][0] == 5e-324
    label = tmp_path / "a.txt"
    label.write_text("0 0.5 0.5 1e-400 0.2\n")
    with pytest.raises(CamrangeError) as refused:
        read_yolo_txt(label, (640, 480), ["car"])
    assert str(refused.value) == f"{label}:1: w '1e-400' is too small to be told from 0"
