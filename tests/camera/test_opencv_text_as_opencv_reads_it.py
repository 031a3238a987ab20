"""The numbers of an OpenCV calibration as written, found as ``cv2.FileStorage`` reads its text.

Reference: OpenCV 5.1's ``persistence_yml.cpp`` (a key is any printable text up
to ':'; a bracket opens a collection only where a value begins) and cv2's own
readings of each file below (``cv2.FileStorage(...).getNode(...)``).
"""

from __future__ import annotations

import time

import cv2
import pytest

from camrange.camera._opencv_text import written_nodes
from camrange.camera.io import read_camera_file
from camrange.errors import CamrangeError

K_INT = "[ 500, 0, 320, 0, 500, 240, 0, 0, 1 ]"
DIST = "[ 0.1, -0.05, 0.001, 0.002, 0.01 ]"


def _yaml(before: str = "", width: str = "640", dt: str = "i", data: str = f"data: {K_INT}") -> str:
    return (
        f"%YAML:1.0\n---\n{before}image_width: {width}\nimage_height: 480\n"
        f"camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: {dt}\n   {data}\n"
        f"distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: {DIST}\n"
    )


def _cv2_reads(path) -> tuple[list[float], float]:
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_READ)
    try:
        return fs.getNode("camera_matrix").mat().ravel().tolist(), fs.getNode("image_width").real()
    finally:
        fs.release()


NESTED_K = (
    "   camera_matrix: !!opencv-matrix\n      rows: 3\n      cols: 3\n      dt: d\n"
    "      data: [ 1400.5, 0., 640., 0., 1400.5, 360., 0., 0., 1. ]\n"
)


@pytest.mark.parametrize(
    "text",
    [
        _yaml(before="left camera:\n" + NESTED_K),  # as fs.startWriteStruct('left camera', MAP) writes it
        _yaml(before="ключ:\n" + NESTED_K),
        _yaml(before="$x:\n" + NESTED_K),
        _yaml(before="a b # c:\n   image_width: 1280\n"),
        _yaml(data=f"data: # the matrix\n      {K_INT}"),
        _yaml(data=f"data: !!seq {K_INT}"),
        _yaml(data="data:\n" + "".join(f"      - {v}  # k\n" for v in K_INT[2:-2].split(", "))),
        _yaml(data="data: [ 500, 0, 320, # row 0\n      0, 500, 240, 0, 0, 1 ]"),
        _yaml(before="url: http://a:b\na: [ x[y, 2, {b: 'c]' } ]\n"),
    ],
    ids=[
        "space-key",
        "unicode-key",
        "dollar-key",
        "hash-key",
        "data-comment",
        "data-tag",
        "block-list",
        "comment-in-data",
        "colons-and-brackets",
    ],
)
def test_a_yaml_file_opencv_reads_right_is_read_as_it_does(tmp_path, text):
    path = tmp_path / "cal.yml"
    path.write_text(text)
    k, width = _cv2_reads(path)
    assert (k[0], k[2], width) == (500, 320, 640)
    model = read_camera_file(path)
    assert (model.fx, model.cx, model.width) == (500, 320, 640)
    assert written_nodes(text)["camera_matrix"] == K_INT[2:-2].split(", ")


XML = (
    '<?xml version="1.0"?>\n<opencv_storage>\n'
    "<image_width>640</image_width>\n<image_height>480</image_height>\n"
    '<camera_matrix type_id="opencv-matrix">\n  <rows>3</rows>\n  <cols>3</cols>\n  <dt>i</dt>\n'
    "  <data><!-- K -->\n    500 0 320 0 500 240 0 0 1</data></camera_matrix>\n</opencv_storage>\n"
)
JSON = (
    '{\n "image_width": 640,\n "image_height": 480,\n "camera_matrix": { "type_id": "opencv-matrix",\n'
    '  "rows": 3, "cols": 3, "dt": "i",\n'
    '  "data": [ 500, 0, 320, // row 0 /* 0640\n 0, 500, 240, 0, 0, 1 ] }\n}\n'
)


@pytest.mark.parametrize(("name", "text"), [("cal.xml", XML), ("cal.json", JSON)])
def test_comments_in_xml_or_json_data_are_no_entries(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    assert _cv2_reads(path)[0][:3] == [500, 0, 320]
    assert (read_camera_file(path).fx, read_camera_file(path).cx) == (500, 320)
    assert written_nodes(text)["camera_matrix"] == "500 0 320 0 500 240 0 0 1".split()


def test_an_octal_entry_after_a_json_comment_is_named_by_its_row_and_column(tmp_path):
    path = tmp_path / "cal.json"
    path.write_text(JSON.replace('"i"', '"d"').replace(" 0, 500, 240", " 0, 0500, 240"))
    with pytest.raises(CamrangeError) as info:
        read_camera_file(path)
    assert (
        str(info.value)
        == f"{path}: camera_matrix[1, 1] is written '0500', which OpenCV reads as octal (320); write 500"
    )


def test_an_octal_width_after_a_bracket_inside_a_word_is_refused(tmp_path):
    """``a: [ x[y, 2 ]`` is two items to OpenCV; the calibration after it is still the top level."""
    path = tmp_path / "cal.yml"
    path.write_text(_yaml(before="a: [ x[y, 2 ]\n", width="0640", dt="d"))
    assert _cv2_reads(path)[1] == 416
    with pytest.raises(CamrangeError) as info:
        read_camera_file(path)
    assert (
        str(info.value)
        == f"{path}: image_width is written '0640', which OpenCV reads as octal (416); write 640"
    )


def test_an_integer_matrix_not_found_as_written_is_read_unless_saturated(tmp_path, monkeypatch):
    """Where the text is not found, an entry at the type's limit (``dt: u`` reads 500 as 255) is refused."""
    import camrange.camera.io as io

    monkeypatch.setattr(io, "written_nodes", lambda text: {})
    path = tmp_path / "cal.yml"
    path.write_text(_yaml())
    assert read_camera_file(path).fx == 500
    path.write_text(_yaml(dt="u"))
    with pytest.raises(CamrangeError) as info:
        read_camera_file(path)
    assert str(info.value) == (
        f"{path}: camera_matrix[0, 0] is read by OpenCV as 255, "
        "the limit of dt 'u': 8-bit unsigned integers, "
        "which may not be the number written; write the matrix with dt: d"
    )


def test_a_long_integer_in_an_integer_matrix_is_not_said_as_a_reading(tmp_path):
    """cv2 reads 41 digits in a ``dt: i`` as -1, camrange (as a float) as 2^31-1: neither is said."""
    path = tmp_path / "cal.yml"
    path.write_text(_yaml(data="data: [ 1" + "0" * 40 + ", 0, 320, 0, 500, 240, 0, 0, 1 ]"))
    with pytest.raises(CamrangeError) as info:
        read_camera_file(path)
    assert str(info.value) == (
        f"{path}: camera_matrix[0, 0] is written '1000000000000000'... (41 characters), "
        "which dt 'i' does not hold (32-bit integers); write the matrix with dt: d"
    )


def test_a_bool_matrix_is_described_and_a_listed_width_said_as_a_list(tmp_path):
    path = tmp_path / "cal.yml"
    path.write_text(_yaml(dt="b"))
    with pytest.raises(CamrangeError) as info:
        read_camera_file(path)
    assert str(info.value) == (
        f"{path}: camera_matrix[0, 0] is written '500', which OpenCV reads as 1 (dt 'b': booleans); "
        "write the matrix with dt: d"
    )
    path = tmp_path / "cal.json"
    path.write_text(JSON.replace('"image_width": 640', '"image_width": [640]'))
    with pytest.raises(CamrangeError) as info:
        read_camera_file(path)
    # a list is no number (OpenCV's real() of it is 1.8e308: it was said out of range)
    assert str(info.value) == f"{path}: image_width must be a whole number of pixels, got a list"


@pytest.mark.parametrize(
    "text",
    [
        "a: [" + " x[" * 500_000 + "\nimage_width: 0640\n",
        "a: {" + " k: {" * 200_000 + "\n",
        "a: [" + "'x'" * 400_000 + "\n",
        "k" * 2_000_000 + "\n",
        "a" + " " * 2_000_000 + "b\n",
        "camera_matrix:\n   data:\n" + "      - 1 # c\n" * 200_000,
        "camera_matrix:\n   data: [" + " 1, # c\n" * 300_000,
        '{"camera_matrix": {"data": [' + " 1, /* c */" * 300_000,
        "<opencv_storage><camera_matrix><data>" + "1 <!-- c -->" * 300_000,
    ],
    ids=[
        "brackets-in-words",
        "open-braces",
        "quotes",
        "one-word",
        "spaces",
        "block-list",
        "yaml-comments",
        "json-comments",
        "xml-comments",
    ],
)
def test_adversarial_texts_scan_in_linear_time(text):
    # 0.1-0.3 s here when linear; a quadratic scan of these 1-2 million characters takes
    # hours, so a bound of 10 s tells them apart without flaking on a loaded machine (1 s did)
    start = time.perf_counter()
    written_nodes(text)
    assert time.perf_counter() - start < 10.0
    assert len(text) > 1_000_000
