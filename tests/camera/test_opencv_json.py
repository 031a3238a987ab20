"""OpenCV ``FileStorage`` calibrations in JSON read as their YAML and XML twins are.

Before: ``cv2.FileStorage("left.json", cv2.FILE_STORAGE_WRITE)`` writes a
calibration as a JSON object whose matrices are ``{"type_id":
"opencv-matrix", "rows": 3, "cols": 3, "dt": "d", "data": [...]}``; camrange
read such a file as a camera file (camrange JSON) and refused it as ``unknown
field 'avg_reprojection_error'`` (or ``'camera_matrix'``), and ``camera
from-opencv left.json`` as ``an OpenCV calibration file ends in .xml, .yaml,
.yml``. Every file here is written by OpenCV itself (``cv2.FileStorage``),
each calibration in its three formats, and each JSON one is checked against
its YAML twin: the same ``Pinhole``, the same line for a bad value.

The calibration is a 640x480 pinhole of focal lengths 520 and 521 px with
OpenCV's five distortion coefficients (k1, k2, p1, p2, k3), as OpenCV's
calibration sample writes it (``calibrateCamera`` returns ``dist`` of shape
1x5, float64).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from camrange.camera import Pinhole, load_camera_model, read_opencv_yaml
from camrange.camera.io import read_camera_file
from camrange.errors import CamrangeError
from tests.camera.test_io_opencv_and_fifo import _fed, _json_camera, posix_only

K = [[520.0, 0.0, 319.5], [0.0, 521.0, 239.5], [0.0, 0.0, 1.0]]
DIST = [[0.1, -0.2, 0.001, 0.002, 0.05]]
EXPECTED = Pinhole(520.0, 521.0, 319.5, 239.5, 640, 480, k1=0.1, k2=-0.2, p1=0.001, p2=0.002, k3=0.05)
FORMATS = ("json", "yml", "xml")
N400 = "9" * 400


def _write(path: Path, k=K, dist=DIST, width: int = 640, height: int = 480, dtype=np.float64, **more) -> Path:
    """A calibration as OpenCV's calibration sample writes it, in the format *path*'s suffix names."""
    import cv2

    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_WRITE)
    fs.write("image_width", width)
    fs.write("image_height", height)
    fs.write("camera_matrix", np.array(k, dtype=dtype))
    fs.write("distortion_coefficients", np.array(dist, dtype=dtype))
    for name, value in more.items():
        fs.write(name, value)
    fs.release()
    return path


def _twins(folder: Path, **kwargs) -> dict[str, Path]:
    """The same calibration written by OpenCV as cal.json, cal.yml and cal.xml."""
    return {fmt: _write(folder / f"cal.{fmt}", **kwargs) for fmt in FORMATS}


def _one_line(code: int, out: str, err: str) -> str:
    assert code == 2 and out == "" and len(err.splitlines()) == 1 and "Traceback" not in err, err
    return err


# -- what OpenCV writes, read as its twins are ------------------------------------------------


def test_opencv_writes_a_json_object_of_opencv_matrices(tmp_path):
    """What cv2.FileStorage writes to a .json file: the fields camrange reads, as JSON reads them."""
    path = _write(tmp_path / "cal.json", avg_reprojection_error=0.31, nframes=12)
    doc = json.loads(path.read_text())
    assert doc["image_width"] == 640 and doc["image_height"] == 480  # plain JSON integers
    assert doc["camera_matrix"] == {
        "type_id": "opencv-matrix",
        "rows": 3,
        "cols": 3,
        "dt": "d",
        "data": [520.0, 0.0, 319.5, 0.0, 521.0, 239.5, 0.0, 0.0, 1.0],
    }
    dist = doc["distortion_coefficients"]
    assert (dist["type_id"], dist["rows"], dist["cols"], dist["dt"]) == ("opencv-matrix", 1, 5, "d")
    assert dist["data"] == [0.1, -0.2, 0.001, 0.002, 0.05]  # written to 17 digits: the same doubles


@pytest.mark.parametrize(
    ("dist", "dtype"),
    [
        (DIST, np.float64),  # calibrateCamera's 1x5
        (np.array(DIST).T, np.float64),  # 5x1
        ([[0.1, -0.2, 0.001, 0.002]], np.float64),  # four coefficients: k3 = 0
        ([[0.1, -0.2, 0.001, 0.002, 0.05, 0.0, 0.0, 0.0]], np.float64),  # CALIB_RATIONAL_MODEL, k4..k6 = 0
        ([[0.1, -0.2, 0.001, 0.002, 0.05] + [0.0] * 9], np.float64),  # all 14, the extra ones 0
        (DIST, np.float32),  # a float32 calibration (dt "f"): rounded to float32 in every format
    ],
)
def test_a_json_calibration_is_the_pinhole_of_its_yaml_and_xml_twins(tmp_path, dist, dtype):
    """It was 'cal.json: unknown field 'camera_matrix''."""
    paths = _twins(tmp_path, dist=dist, dtype=dtype)
    models = {fmt: read_camera_file(path) for fmt, path in paths.items()}
    assert models["json"] == models["yml"] == models["xml"]
    assert load_camera_model(paths["json"]) == read_opencv_yaml(paths["json"]) == models["yml"]
    model = models["json"]
    assert isinstance(model, Pinhole)
    assert (model.width, model.height) == (640, 480)
    k3 = 0.0 if len(np.ravel(dist)) == 4 else 0.05
    want = (520.0, 521.0, 319.5, 239.5, 0.1, -0.2, 0.001, 0.002, k3)
    got = (model.fx, model.fy, model.cx, model.cy, model.k1, model.k2, model.p1, model.p2, model.k3)
    rtol = 1e-7 if dtype is np.float32 else 0.0  # float32 keeps 7 digits
    assert got == pytest.approx(want, rel=rtol, abs=0.0)
    if dtype is np.float64 and len(np.ravel(dist)) == 5:
        assert model == EXPECTED


def test_the_cli_reads_a_json_calibration_wherever_it_reads_a_yaml_one(cli, tmp_path):
    """camera show, camera from-opencv, convert --from-camera; measure and range refuse it for its pose."""
    import cv2

    paths = _twins(tmp_path, avg_reprojection_error=0.31)
    shown = {}
    for fmt, path in paths.items():
        code, out, err = cli("camera", "show", path, "--height-m", "1.4", "--json")
        assert code == 0 and err == "", err
        shown[fmt] = json.loads(out)
        assert shown[fmt].pop("source") == str(path)
        said = {"json": "opencv-json", "yml": "opencv-yaml", "xml": "opencv-xml"}  # all opencv-yaml before
        assert shown[fmt].pop("format") == said[fmt]
    assert shown["json"] == shown["yml"] == shown["xml"]
    assert shown["json"]["intrinsics"]["k3"] == 0.05 and shown["json"]["intrinsics"]["width"] == 640

    for fmt in ("json", "yml"):  # a camera file made from each: the same camera
        code, _, err = cli(
            "camera", "from-opencv", paths[fmt], "--height-m", "1.4", "-o", tmp_path / f"from_{fmt}.json"
        )
        assert code == 0, err
    assert (tmp_path / "from_json.json").read_text() == (tmp_path / "from_yml.json").read_text()

    image = tmp_path / "in.png"
    cv2.imwrite(str(image), np.full((480, 640, 3), 90, np.uint8))
    for fmt in ("json", "yml"):
        args = ("convert", image, "--from", "perspective", "--from-camera", paths[fmt], "--to", "equirect")
        code, _, err = cli(*args, "--size", "64x32", "--output", tmp_path / f"out_{fmt}.png")
        assert code == 0 and err == "", err
    assert (
        cv2.imread(str(tmp_path / "out_json.png")).tobytes()
        == cv2.imread(str(tmp_path / "out_yml.png")).tobytes()
    )

    for args in (("range", "--camera"), ("measure", image, "--camera")):  # no pose in an OpenCV file
        path = paths["json"]
        err = _one_line(*cli(*args, path))
        assert err == (
            f"camrange: error: {path}: an OpenCV calibration holds no pose (camera height, pitch): make a "
            f"camera file with 'camrange camera from-opencv {path} --height-m H [--pitch-deg P] "
            "-o camera.json'\n"
        )


@posix_only
@pytest.mark.timeout(60)
def test_a_json_calibration_through_a_pipe_reads_as_the_file(cli, tmp_path):
    """bash's <(cat cal.json): no suffix, a JSON object told by its opencv-matrix."""
    path = _write(tmp_path / "cal.json")
    code, expected, err = cli("camera", "show", path, "--height-m", "1.4", "--json")
    assert code == 0, err
    with _fed(tmp_path, path.read_bytes(), "pipe") as piped:
        code, out, err = cli("camera", "show", piped, "--height-m", "1.4", "--json")
    assert code == 0 and err == "", err
    doc, want = json.loads(out), json.loads(expected)
    assert doc.pop("source") == str(piped) and want.pop("source") == str(path)
    assert doc == want
    with _fed(tmp_path, path.read_bytes(), "pipe") as piped:
        code, out, err = cli("camera", "from-opencv", piped, "--height-m", "1.4")
    assert code == 0 and json.loads(out)["intrinsics"]["fx"] == 520.0, err


# -- the same checks, the same lines --------------------------------------------------------


def _edited(paths: dict[str, Path], edit) -> None:
    """Apply *edit* (text -> text) to the JSON and YAML twins; each must change."""
    for fmt in ("json", "yml"):
        text = paths[fmt].read_text()
        new = edit(fmt, text)
        assert new != text, fmt
        paths[fmt].write_text(new)


def _first(old: str, new: str):
    return lambda fmt, text: text.replace(old, new, 1)


def _scalar(name: str, old: str, new: str):
    """``"name": old`` in JSON, ``name: old`` in YAML, written *new*."""
    return lambda fmt, text: text.replace(
        f'"{name}": {old}' if fmt == "json" else f"{name}: {old}",
        f'"{name}": {new}' if fmt == "json" else f"{name}: {new}",
    )


def _fx(new: str):
    """fx as OpenCV writes 520 (``520.0`` in JSON, ``520.`` in YAML), written *new*."""
    return lambda fmt, text: text.replace("520.0" if fmt == "json" else "520.", new, 1)


@pytest.mark.parametrize(
    ("written", "edit", "message"),
    [
        # written by OpenCV itself
        (
            {"k": [[np.nan, 0, 319.5], [0, 521, 239.5], [0, 0, 1]]},
            None,
            "camera_matrix[0, 0] must be finite, got nan",
        ),
        (
            {"k": [[520, 0, 319.5], [0, 521, 239.5], [0, 0, 2]]},
            None,
            "camera_matrix[2, 2] must be 1, got 2 (OpenCV takes fx, fy, cx, cy as written, a homogeneous K "
            "would be divided by it: write the matrix with 1 there)",
        ),
        (
            {"k": [[520, 50, 319.5], [0, 521, 239.5], [0, 0, 1]]},
            None,
            "camera_matrix[0, 1] (skew) is 50, which moves columns by up to 23 px: camrange's pinhole model "
            "has none (calibrate without skew, as OpenCV does)",
        ),
        (
            {"dist": [[0.1, -0.2, 0.001, 0.002, 0.05, 0.01, 0.0, 0.0]]},
            None,
            "rational/thin-prism distortion (k4..) is not supported",
        ),
        ({"dist": [[0.1, -0.2, 0.001]]}, None, "distortion_coefficients has 3 values"),
        ({"width": 0}, None, "image_width must be from 1 to 65536 px, got 0"),  # was 'are missing'
        # edited by hand, in both twins alike
        ({}, _fx(N400), "camera_matrix[0, 0] is out of range, got '9999999999999999'... (400 characters)"),
        ({}, _fx("1e999"), "camera_matrix[0, 0] is out of range, got 1e999"),
        ({}, _fx("9" * 40), "fx must be a focal length from 0.001 to 1e+09 px, got 1e+40"),  # not 9.22337e+18
        (
            {},
            _fx("0x208"),
            "camera_matrix[0, 0] is written '0x208', which OpenCV reads as hexadecimal (520); write 520",
        ),
        (
            {},
            _first("0.10000000000000001", "-1e999"),
            "distortion_coefficients[0] is out of range, got -1e999",
        ),
        (
            {},
            _scalar("image_width", "640", "0640"),
            "image_width is written '0640', which OpenCV reads as octal (416); write 640",
        ),
        (
            {},
            _scalar("image_width", "640", "9" * 40),
            "image_width must be from 1 to 65536 px, got '9999999999999999'... (40 characters)",
        ),
        ({}, _scalar("image_height", "480", "1e999"), "image_height must be from 1 to 65536 px, got 1e999"),
        (
            {},
            _scalar("image_height", "480", "480.5"),
            "image_height must be a whole number of pixels, got 480.5",
        ),
    ],
)
def test_a_bad_json_calibration_is_said_as_its_yaml_twin_is(cli, tmp_path, written, edit, message):
    paths = _twins(tmp_path, **written)
    if edit is not None:
        _edited(paths, edit)
    lines = {}
    for fmt in ("json", "yml"):
        lines[fmt] = _one_line(*cli("camera", "show", paths[fmt], "--height-m", "1.4"))
        assert lines[fmt] == f"camrange: error: {paths[fmt]}: {message}\n"
        with pytest.raises(CamrangeError) as info:
            read_camera_file(paths[fmt])
        assert str(info.value) == f"{paths[fmt]}: {message}"


@pytest.mark.parametrize(
    ("old", "new", "field"),
    [
        ('"dt": "d",', '"dt": "d", "dt": "f",', "camera_matrix.dt"),  # in the matrix
        ('"image_width": 640,', '"image_width": 640, "image_width": 320,', "image_width"),  # at the top
    ],
)
@pytest.mark.parametrize("nan", [False, True], ids=["json", "opencv-json"])
def test_a_key_given_twice_in_a_json_calibration_is_refused_naming_it(cli, tmp_path, old, new, field, nan):
    """As in a YAML one (tests/camera/test_io_opencv_and_fifo.py); with a NaN OpenCV writes ``.Nan``,
    which JSON has not: the file is then read by OpenCV's reader, and the repeat refused the same way."""
    more = {"avg_reprojection_error": float("nan")} if nan else {}
    path = _write(tmp_path / "cal.json", **more)
    text = path.read_text()
    assert (".Nan" in text) is nan
    path.write_text(text.replace(old, new, 1))
    err = _one_line(*cli("camera", "show", path, "--height-m", "1.4"))
    assert err == f"camrange: error: {path}: {field} is given more than once\n"


def test_a_dropped_skew_is_said_as_for_the_yaml_twin(cli, tmp_path):
    paths = _twins(tmp_path, k=[[520, 0.5, 319.5], [0, 521, 239.5], [0, 0, 1]])
    for fmt in ("json", "yml"):
        code, out, err = cli("camera", "from-opencv", paths[fmt], "--height-m", "1.4")
        assert code == 0 and json.loads(out)["intrinsics"]["fx"] == 520.0, err
        assert err == (
            f"camrange: warning: {paths[fmt]}: camera_matrix[0, 1] (skew) 0.5 dropped: the pinhole model "
            "has none (columns move by up to 0.23 px)\n"
        )


def test_what_opencv_writes_and_json_has_not_is_read_by_opencv(tmp_path):
    """OpenCV's JSON writer writes comments and ``.Nan``/``.Inf``; its reader reads them, as camrange does."""
    import cv2

    path = tmp_path / "cal.json"
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_WRITE)
    fs.write("calibration_time", "Mon Jan  6 10:00:00 2025")
    fs.write("image_width", 640)
    fs.write("image_height", 480)
    fs.writeComment("flags: +fix_principal_point")  # OpenCV's calibration sample writes its flags so
    fs.write("camera_matrix", np.array(K))
    fs.write("distortion_coefficients", np.array(DIST))
    fs.write("per_view_reprojection_errors", np.array([[0.2], [np.inf]]))
    fs.release()
    text = path.read_text()
    assert "// flags" in text and ".Inf" in text
    with pytest.raises(json.JSONDecodeError):
        json.loads(text)
    assert read_camera_file(path) == EXPECTED
    # a comma lost by hand: OpenCV refuses it too; JSON stopped at OpenCV's comment, which it reads
    path.write_text(text.replace('"rows": 3,', '"rows": 3', 1))
    with pytest.raises(CamrangeError) as info:
        read_camera_file(path)
    assert str(info.value) == f"{path}: not an OpenCV FileStorage file (JSON that OpenCV cannot read)"
    path.write_text(text.replace("// flags: +fix_principal_point", "").replace('"rows": 3,', '"rows": 3', 1))
    with pytest.raises(CamrangeError) as info:  # JSON stops where it goes wrong: its line said
        read_camera_file(path)
    assert str(info.value) == f"{path}: not valid JSON (Expecting ',' delimiter at line 10)"  # at "cols"


# -- a camera file is still a camera file ---------------------------------------------------


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        # a typo: the field named, as before
        (lambda doc: doc.update(intrinsic=doc.pop("intrinsics")), "unknown field 'intrinsic'"),
        # an opencv-matrix pasted into a camera file: it is a camera file (it has intrinsics)
        (
            lambda doc: doc.update(
                camera_matrix={"type_id": "opencv-matrix", "rows": 3, "cols": 3, "dt": "d", "data": [0] * 9}
            ),
            "unknown field 'camera_matrix'",
        ),
        # a matrix in a plain list is no opencv-matrix: a camera file's unknown field, as before
        (lambda doc: doc.update(camera_matrix=K), "unknown field 'camera_matrix'"),
    ],
)
def test_a_camera_file_with_a_stray_field_is_told_of_it(cli, tmp_path, edit, message):
    doc = json.loads(_json_camera())
    edit(doc)
    path = tmp_path / "cam.json"
    path.write_text(json.dumps(doc))
    for args in (("camera", "show", path), ("range", "--camera", path)):
        err = _one_line(*cli(*args))
        assert err == f"camrange: error: {path}: {message}\n"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        # it was 'an OpenCV calibration file ends in .xml, .yaml, .yml'
        (_json_camera(), "a camrange camera file, not an OpenCV calibration: needs no conversion"),
        ("[1, 2]", "an OpenCV calibration is a JSON object (with a camera_matrix)"),
        (
            '{"camera_matrix": [[520, 0, 319.5], [0, 521, 239.5], [0, 0, 1]]}',
            "camera_matrix is not a well-formed opencv-matrix",
        ),
        ('{"image_width": 640}', "camera_matrix is missing or not 3x3"),
        # Python's json reads NaN, OpenCV's reader does not (it writes .Nan)
        (
            '{"camera_matrix": {"type_id": "opencv-matrix", "rows": 1, "cols": 1, "dt": "d", "data": [NaN]}}',
            "not an OpenCV FileStorage file (JSON that OpenCV cannot read)",
        ),
        (
            '{"image_width": 640,}',
            "not valid JSON (Expecting property name enclosed in double quotes at line 1)",
        ),
    ],
)
def test_from_opencv_says_what_a_json_file_that_is_no_calibration_is(cli, tmp_path, text, message):
    path = tmp_path / "cal.json"
    path.write_text(text)
    err = _one_line(*cli("camera", "from-opencv", path, "--height-m", "1.4"))
    assert err == f"camrange: error: {path}: {message}\n"


def test_from_opencv_names_the_json_suffix_among_those_it_reads(cli, tmp_path):
    path = _write(tmp_path / "cal.yml")
    txt = tmp_path / "cal.txt"
    txt.write_text(path.read_text())
    err = _one_line(*cli("camera", "from-opencv", txt, "--height-m", "1.4"))
    assert err == f"camrange: error: {txt}: an OpenCV calibration file ends in .json, .xml, .yaml, .yml\n"


# -- one wording for a number too large, in every camera input ------------------------------


def test_a_number_too_large_is_said_alike_in_camera_files_opencv_files_and_kitti_calibs(cli, tmp_path):
    """A JSON camera file said 'a number of 401 digits' where a KITTI calib said it as tables do."""
    big = "1" + "0" * 400
    shown = "'1000000000000000'... (401 characters)"  # tables.shown_cell(big)
    cam = tmp_path / "cam.json"
    cam.write_text(_json_camera().replace('"fx": 500.0', f'"fx": {big}'))
    paths = _twins(tmp_path)
    _edited(paths, _fx(big))
    calib = tmp_path / "calib.txt"
    calib.write_text(f"P2: {big} 0 609.5 44.9 0 721.5 172.8 0.2 0 0 1 0.0027\n")
    lines = [
        _one_line(*cli("camera", "show", cam)),
        _one_line(*cli("camera", "show", paths["json"], "--height-m", "1.4")),
        _one_line(*cli("camera", "show", paths["yml"], "--height-m", "1.4")),
        _one_line(*cli("camera", "from-kitti", calib, "--size", "1242x375", "--height-m", "1.65")),
    ]
    assert lines == [
        f"camrange: error: {cam}: intrinsics.fx is out of range, got {shown}\n",
        f"camrange: error: {paths['json']}: camera_matrix[0, 0] is out of range, got {shown}\n",
        f"camrange: error: {paths['yml']}: camera_matrix[0, 0] is out of range, got {shown}\n",
        f"camrange: error: {calib}: P2[0, 0] is out of range, got {shown}\n",
    ]
