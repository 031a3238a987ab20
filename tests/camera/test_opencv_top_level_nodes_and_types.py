"""OpenCV calibrations: the numbers checked as written are the nodes read; a zero width; integer matrices.

Before: the "as written" checks (a leading 0, hexadecimal, a number beyond a
float) looked at the first ``camera_matrix`` / ``image_width`` anywhere in
the text, also inside a nested map that ``cv2.FileStorage`` writes before the
top-level one (``nested: {deep: {camera_matrix: ...}}``): a top-level
``0500`` was read as octal (fx 320) in silence, a nested ``image_width: 640``
before a top-level ``0640`` gave 416x480, and a nested ``0640`` (never read)
refused the top-level 640. ``image_width: 0`` (or ``-0``) was said as
"missing". And a matrix of ``dt: u`` holding 500 was read as fx 255:
OpenCV reads the data into its declared type (``dt: i`` rounds 319.5 to 320),
in silence.

Every file is written by ``cv2.FileStorage`` (in its YAML, XML and JSON),
then edited by hand where the edit is the point. The calibration is a 640x480
pinhole of focal length 500 px, as OpenCV's calibration sample writes it; the
values OpenCV reads for another ``dt`` (255, 127, 320, ...) are OpenCV 5.1's.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

from camrange.camera import Pinhole, read_opencv_yaml
from camrange.camera.io import read_camera_file
from camrange.errors import CamrangeError

K = [[500.0, 0.0, 319.5], [0.0, 500.0, 239.5], [0.0, 0.0, 1.0]]
DIST = [[0.1, -0.05, 0.001, 0.002, 0.01]]
FORMATS = ("yml", "xml", "json")
#: 500 as FileStorage writes a double: ``500.`` in YAML and XML, ``500.0`` in JSON.
FX = {"yml": "500.", "xml": "500.", "json": "500.0"}
#: The data of the nested map's identity matrix as FileStorage writes it (the top-level K begins with 500).
IDENTITY = {"yml": "[ 1., 0., 0.,", "xml": "<data>\n        1. 0. 0.", "json": "[ 1.0, 0.0, 0.0,"}


def _write(path: Path, k=K, dist=DIST, width: int = 640, nested: bool = False, before=None) -> Path:
    """A calibration as OpenCV's calibration sample writes it, in the format of *path*'s suffix.

    *nested*: a map written first holding an ``image_width`` and a
    ``camera_matrix`` (the identity) of its own; *before*: more written first.
    """
    import cv2

    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_WRITE)
    if nested:
        fs.startWriteStruct("nested", cv2.FileNode_MAP)
        fs.write("image_width", 640)
        fs.startWriteStruct("deep", cv2.FileNode_MAP)
        fs.write("camera_matrix", np.eye(3))
        fs.endWriteStruct()
        fs.endWriteStruct()
    if before is not None:
        before(fs)
    fs.write("image_width", width)
    fs.write("image_height", 480)
    fs.write("camera_matrix", np.asarray(k))
    fs.write("distortion_coefficients", np.asarray(dist))
    fs.release()
    return path


def _scalar(fmt: str, name: str, value: str) -> str:
    """*name*: *value* as FileStorage writes a scalar in *fmt*."""
    return {"yml": f"{name}: {value}", "xml": f"<{name}>{value}</{name}>", "json": f'"{name}": {value}'}[fmt]


def _dt(fmt: str, dt: str) -> str:
    return {"yml": f"dt: {dt}", "xml": f"<dt>{dt}</dt>", "json": f'"dt": "{dt}"'}[fmt]


def _replace(text: str, old: str, new: str, nth: int = 1) -> str:
    """*text* with the *nth* occurrence of *old* (which must be there) replaced by *new*."""
    at = -1
    for _ in range(nth):
        at = text.index(old, at + 1)
    return text[:at] + new + text[at + len(old) :]


def _one_line(code: int, out: str, err: str) -> str:
    assert code == 2 and out == "" and len(err.splitlines()) == 1 and "Traceback" not in err, err
    return err


# -- the nodes camrange reads, not a nested map's of the same name -----------------------------


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize(
    ("edit", "message"),
    [
        # read as octal in silence: fx 320 (the check looked at the nested camera_matrix)
        (
            lambda fmt, text: _replace(text, FX[fmt], "0500"),
            "camera_matrix[0, 0] is written '0500', which OpenCV reads as octal (320); write 500",
        ),
        # read as 416x480 in silence (the check looked at the nested image_width: 640)
        (
            lambda fmt, text: _replace(
                text, _scalar(fmt, "image_width", "640"), _scalar(fmt, "image_width", "0640"), 2
            ),
            "image_width is written '0640', which OpenCV reads as octal (416); write 640",
        ),
        # was 'camera_matrix[0, 0] is out of range, got 1.': the nested identity's number at that place
        (
            lambda fmt, text: _replace(text, FX[fmt], "1e999"),
            "camera_matrix[0, 0] is out of range, got 1e999",
        ),
        # was 'got 640', the nested image_width's
        (
            lambda fmt, text: _replace(
                text, _scalar(fmt, "image_width", "640"), _scalar(fmt, "image_width", "1e999"), 2
            ),
            "image_width must be from 1 to 65536 px, got 1e999",
        ),
    ],
    ids=["octal-fx", "octal-width", "fx-beyond-a-float", "width-beyond-a-float"],
)
def test_the_top_level_node_is_checked_as_written_after_a_nested_one(cli, tmp_path, fmt, edit, message):
    path = _write(tmp_path / f"cal.{fmt}", nested=True)
    text = path.read_text()
    assert text.count(_scalar(fmt, "image_width", "640")) == 2  # the nested one first
    path.write_text(edit(fmt, text))
    err = _one_line(*cli("camera", "show", path, "--height-m", "1.4"))
    assert err == f"camrange: error: {path}: {message}\n"


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize(
    "edit",
    [
        # was refused: 'image_width is written '0640', ...' of a map camrange never reads
        lambda fmt, text: _replace(
            text, _scalar(fmt, "image_width", "640"), _scalar(fmt, "image_width", "0640")
        ),
        # was refused: 'camera_matrix[0, 0] is written '010', ...' of the nested identity
        lambda fmt, text: _replace(text, IDENTITY[fmt], IDENTITY[fmt].replace("1.", "010", 1)),
    ],
    ids=["nested-width", "nested-matrix"],
)
def test_a_nested_node_camrange_does_not_read_is_not_checked(tmp_path, fmt, edit):
    path = _write(tmp_path / f"cal.{fmt}", nested=True)
    path.write_text(edit(fmt, path.read_text()))
    model = read_camera_file(path)
    assert isinstance(model, Pinhole)
    assert (model.fx, model.cx, model.width, model.height) == (500.0, 319.5, 640, 480)


@pytest.mark.parametrize(
    ("text", "written"),
    [
        # YAML: a map in a list of maps, a map in braces, a list over lines, a comment
        (
            "v:\n   - image_width: 5\n   -\n      image_width: 6\n   - { image_width: 7 }\n"
            "w: [ { image_width: 8 },\n   { image_width: 9 } ]\n# image_width: 10\nimage_width: 0640\n",
            {"image_width": ["0640"]},
        ),
        (
            "%YAML:1.0\n---\n{ image_width: 640, image_height: 0480 }\n",
            {"image_width": ["640"], "image_height": ["0480"]},
        ),
        ("   image_width: 1\n   n:\n      image_width: 2\n", {"image_width": ["1"]}),  # indented by hand
        ('s: "a [ {"\nt: a[b\nimage_width: 3\n', {"image_width": ["3"]}),  # brackets in strings
        # a matrix's own data, not a map's inside it
        (
            "camera_matrix: !!opencv-matrix\n   extra: { data: [ 1 ] }\n   rows: 1\n   cols: 2\n   dt: d\n"
            "   data:\n      [ 2.,\n        3. ]\n",
            {"camera_matrix": ["2.", "3."]},
        ),
        # JSON: strings and comments that hold keys
        (
            '{ "s": "{\\"image_width\\": 1}", // "image_width": 2,\n'
            ' /* "image_width": 3 */ "image_width": 4 }',
            {"image_width": ["4"]},
        ),
        ('{ "seq": [ 3, { "image_width": 5 } ], "image_width": 6 }', {"image_width": ["6"]}),
        # XML: a comment, an element inside another
        (
            '<?xml version="1.0"?>\n<opencv_storage>\n<!-- <image_width>1</image_width> -->\n'
            "<n><image_width>2</image_width></n>\n<image_width>3</image_width>\n</opencv_storage>\n",
            {"image_width": ["3"]},
        ),
    ],
    ids=[
        "yaml-lists",
        "yaml-braces",
        "yaml-indented",
        "yaml-strings",
        "yaml-matrix",
        "json-text",
        "json-list",
        "xml",
    ],
)
def test_the_numbers_as_written_are_those_of_the_top_level(text, written):
    from camrange.camera._opencv_text import written_nodes as _written_nodes

    assert _written_nodes(text) == written


def test_the_scan_for_the_numbers_as_written_is_linear(tmp_path):
    """A calibration after 200,000 numbers (an opencv-matrix, a list one a line) scans in well under 1 s.

    About 0.15 s in each format (a 4.5 MB YAML file); one pass of regular
    expressions, not a search per node, and the YAML list is skipped a run at a time.
    """
    import cv2

    from camrange.camera._opencv_text import written_nodes as _written_nodes

    def points(fs) -> None:
        fs.write("points", np.arange(100_000, dtype=np.float64).reshape(-1, 1) * 0.5)
        fs.startWriteStruct("more_points", cv2.FileNode_SEQ)  # written one a line in YAML
        for i in range(100_000):
            fs.write("", i * 0.25)
        fs.endWriteStruct()

    for fmt in FORMATS:
        path = _write(tmp_path / f"cal.{fmt}", nested=True, before=points)
        text = path.read_text()
        start = time.perf_counter()
        written = _written_nodes(text)
        elapsed = time.perf_counter() - start
        assert written["camera_matrix"][0] == FX[fmt] and written["image_width"] == ["640"]
        assert elapsed < 10.0, f"{fmt}: {elapsed:.2f} s"  # linear: 0.1-0.2 s; quadratic: minutes
        assert read_camera_file(path) == read_camera_file(_write(tmp_path / f"plain.{fmt}"))


# -- image_width: 0 ------------------------------------------------------------------------------


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize(
    ("name", "value"),
    [("image_width", "0"), ("image_width", "-0"), ("image_height", "0"), ("image_width", "-640")],
)
def test_a_zero_size_is_said_as_a_negative_one_is(cli, tmp_path, fmt, name, value):
    """It was 'image_width / image_height are missing'; -640 said this already."""
    path = _write(tmp_path / f"cal.{fmt}")
    old = _scalar(fmt, name, "640" if name == "image_width" else "480")
    path.write_text(_replace(path.read_text(), old, _scalar(fmt, name, value)))
    err = _one_line(*cli("camera", "show", path, "--height-m", "1.4"))
    assert err == f"camrange: error: {path}: {name} must be from 1 to 65536 px, got {value}\n"


def test_a_size_written_by_opencv_as_0_is_said_so_and_a_missing_one_as_missing(tmp_path):
    path = _write(tmp_path / "cal.yml", width=0)
    with pytest.raises(CamrangeError, match=r"cal\.yml: image_width must be from 1 to 65536 px, got 0$"):
        read_opencv_yaml(path)
    path.write_text(path.read_text().replace("image_width: 0\n", ""))
    with pytest.raises(CamrangeError, match=r"cal\.yml: image_width / image_height are missing$"):
        read_opencv_yaml(path)


# -- a matrix of another type than float: read only as written ---------------------------------


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize(
    ("dt", "fx", "read", "holds"),
    [
        ("u", None, "255", "8-bit unsigned integers"),  # saturated: the review's fx 255
        ("c", None, "127", "8-bit integers"),
        ("w", "70000", "65535", "16-bit unsigned integers"),
        ("s", "40000", "32767", "16-bit integers"),
        ("i", "3000000000", "-1294967296", "32-bit integers"),  # wrapped around
        ("n", "-1", "0", "32-bit unsigned integers"),
        ("I", "-1.5", "0", "64-bit integers"),
        ("h", "721.5377", "721.5", "16-bit floats"),  # rounded to float16
    ],
)
def test_a_matrix_whose_type_does_not_hold_a_value_is_refused_naming_it(
    cli, tmp_path, fmt, dt, fx, read, holds
):
    path = _write(tmp_path / f"cal.{fmt}")
    text = _replace(path.read_text(), _dt(fmt, "d"), _dt(fmt, dt))  # the camera_matrix's, written first
    if fx is not None:
        text = _replace(text, FX[fmt], fx)
    path.write_text(text)
    err = _one_line(*cli("camera", "show", path, "--height-m", "1.4"))
    assert err == (
        f"camrange: error: {path}: camera_matrix[0, 0] is written '{fx or FX[fmt]}', which OpenCV reads as "
        f"{read} (dt '{dt}': {holds}); write the matrix with dt: d\n"
    )


@pytest.mark.parametrize("fmt", FORMATS)
def test_an_integer_matrix_rounds_and_is_refused_where_it_does(tmp_path, fmt):
    """``dt: i`` holds 500 but rounds cx 319.5 to 320; ``dt: u`` distortion makes k1 0.1 a 0."""
    path = _write(tmp_path / f"cal.{fmt}")
    text = path.read_text()
    path.write_text(_replace(text, _dt(fmt, "d"), _dt(fmt, "i")))
    with pytest.raises(CamrangeError) as info:
        read_camera_file(path)
    assert str(info.value) == (
        f"{path}: camera_matrix[0, 2] is written '319.5', which OpenCV reads as 320 "
        "(dt 'i': 32-bit integers); write the matrix with dt: d"
    )
    path.write_text(_replace(text, _dt(fmt, "d"), _dt(fmt, "u"), 2))  # the distortion's
    with pytest.raises(CamrangeError) as info:
        read_camera_file(path)
    assert str(info.value) == (
        f"{path}: distortion_coefficients[0] is written '0.10000000000000001', which OpenCV reads as 0 "
        "(dt 'u': 8-bit unsigned integers); write the matrix with dt: d"
    )


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize(
    ("k", "dist"),
    [
        # numpy's default integers, as a K typed by hand: FileStorage writes dt: i
        ([[500, 0, 320], [0, 500, 240], [0, 0, 1]], DIST),
        (np.array([[500, 0, 320], [0, 500, 240], [0, 0, 1]], np.int32), np.zeros((1, 5), np.int32)),
        (np.array([[200, 0, 100], [0, 200, 120], [0, 0, 1]], np.uint8), DIST),  # all fit in 8 bits
        (np.array(K, np.float16), DIST),  # 500, 319.5 and 239.5 are float16s
        (np.array(K, np.float32), np.array(DIST, np.float32)),  # dt f: read as before, rounded
    ],
    ids=["int64", "int32", "uint8", "float16", "float32"],
)
def test_a_matrix_of_a_type_that_holds_its_values_still_reads(tmp_path, fmt, k, dist):
    path = _write(tmp_path / f"cal.{fmt}", k=k, dist=dist)
    model = read_camera_file(path)
    want = np.asarray(k, dtype=np.float64)
    assert isinstance(model, Pinhole)
    assert (model.fx, model.fy, model.cx, model.cy) == (want[0, 0], want[1, 1], want[0, 2], want[1, 2])
    assert model.k1 == pytest.approx(float(np.ravel(dist)[0]), rel=1e-7)


def test_an_integer_matrix_as_a_yaml_block_list_is_read_as_written(tmp_path):
    """Its data as a YAML list one a line (FileStorage reads it): found, and checked, as written."""
    path = _write(tmp_path / "cal.yml", k=np.array([[500, 0, 320], [0, 500, 240], [0, 0, 1]], np.int32))
    text = path.read_text()
    data = "data: [ 500, 0, 320, 0, 500, 240, 0, 0, 1 ]"
    assert data in text
    path.write_text(text.replace(data, "data:\n" + "".join(f"      - {v}\n" for v in data[7:-2].split(", "))))
    assert read_camera_file(path).fx == 500
    path.write_text(path.read_text().replace("- 320", "- 319.5", 1))
    with pytest.raises(CamrangeError) as info:
        read_camera_file(path)
    assert str(info.value) == (
        f"{path}: camera_matrix[0, 2] is written '319.5', which OpenCV reads as 320 "
        "(dt 'i': 32-bit integers); write the matrix with dt: d"
    )
