"""``camrange camera new / from-kitti / show``, and bad camera files through the CLI."""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from camrange.camera import (
    Camera,
    Equirectangular,
    Fisheye,
    FovLinear,
    Pinhole,
    Pose,
    camera_to_dict,
    load_camera,
    read_kitti_calib,
)
from camrange.errors import CamrangeError
from tests.conftest import data_path

POSE = ["--height-m", "1.65", "--pitch-deg", "2", "--roll-deg", "-1"]


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (
            [
                "--model",
                "pinhole",
                "--fx",
                "721.5",
                "--fy",
                "720",
                "--cx",
                "609.6",
                "--cy",
                "172.9",
                "--size",
                "1242x375",
                "--k1",
                "-0.1",
                "--k2",
                "0.01",
                "--p1",
                "0.001",
                "--p2",
                "-0.002",
                "--k3",
                "0.003",
            ],
            Pinhole(721.5, 720.0, 609.6, 172.9, 1242, 375, -0.1, 0.01, 0.001, -0.002, 0.003),
        ),
        (
            ["--model", "pinhole", "--fx", "500", "--size", "640x480"],
            Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480),
        ),
        (
            ["--model", "pinhole", "--horizontal-fov-deg", "90", "--size", "640x480"],
            Pinhole(320.0, 320.0, 319.5, 239.5, 640, 480),
        ),
        (
            [
                "--model",
                "fov_linear",
                "--horizontal-fov-deg",
                "49.61",
                "--vertical-fov-deg",
                "53.07",
                "--size",
                "416x416",
            ],
            FovLinear(49.61, 53.07, 416, 416),
        ),
        (
            ["--model", "fov_linear", "--horizontal-fov-deg", "60", "--size", "641x481"],
            FovLinear(60.0, 45.0, 641, 481),
        ),
        (
            ["--model", "fisheye", "--projection", "equisolid", "--fov-deg", "180", "--size", "1000x1000"],
            Fisheye.from_fov("equisolid", 180.0, 1000, 1000),
        ),
        (
            [
                "--model",
                "fisheye",
                "--projection",
                "kannala_brandt",
                "--fx",
                "300",
                "--cx",
                "500",
                "--cy",
                "400",
                "--fov-deg",
                "200",
                "--size",
                "1000x800",
                "--k1",
                "0.01",
                "--k2",
                "-0.002",
                "--k3",
                "0.0003",
                "--k4",
                "-1e-5",
            ],
            Fisheye(
                "kannala_brandt", 300.0, 300.0, 500.0, 400.0, 1000, 800, 200.0, 0.01, -0.002, 0.0003, -1e-5
            ),
        ),
        (["--model", "equirectangular", "--size", "2048x1024"], Equirectangular(2048, 1024)),
    ],
)
def test_new_round_trips_every_model(cli, tmp_path, args, expected):
    out = tmp_path / "cam.json"
    code, stdout, err = cli("camera", "new", *args, *POSE, "-o", out)
    assert code == 0, err
    assert f"wrote {out}" in stdout
    camera = load_camera(out)
    assert type(camera.model) is type(expected)
    got, want = dataclasses.asdict(camera.model), dataclasses.asdict(expected)
    assert got.pop("projection", None) == want.pop("projection", None)
    assert got == pytest.approx(want, rel=1e-12)
    assert camera.pose == Pose(1.65, 2.0, -1.0)


def test_new_without_out_prints_the_camera_file(cli):
    code, out, _ = cli(
        "camera",
        "new",
        "--model",
        "pinhole",
        "--fx",
        "500",
        "--size",
        "640x480",
        "--height-m",
        "1.5",
        "--sigma-height-m",
        "0.05",
        "--sigma-pitch-deg",
        "1",
        "--sigma-box-px",
        "2",
        "--sigma-ground-slope-deg",
        "0",
    )
    assert code == 0
    doc = json.loads(out)
    assert doc["format"] == "camrange-camera/1" and doc["model"] == "pinhole"
    assert doc["uncertainty"] == {"height_m": 0.05, "pitch_deg": 1.0, "box_px": 2.0, "ground_slope_deg": 0.0}


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--model", "pinhole", "--fx", "-5", "--size", "640x480"], "--fx must be a positive"),
        (["--model", "pinhole", "--fx", "500", "--fy", "0", "--size", "640x480"], "--fy must be a positive"),
        (["--model", "pinhole", "--fx", "500", "--cx", "nan", "--size", "640x480"], "--cx must be finite"),
        (["--model", "pinhole", "--size", "640x480"], "needs --fx"),
        (["--model", "pinhole", "--fx", "5", "--horizontal-fov-deg", "60", "--size", "640x480"], "not both"),
        (["--model", "pinhole", "--horizontal-fov-deg", "180", "--size", "640x480"], "--horizontal-fov-deg"),
        (["--model", "pinhole", "--fx", "500", "--k4", "0.1", "--size", "640x480"], "--k4 does not apply"),
        (["--model", "pinhole", "--fx", "500", "--size", "640by480"], "--size must be WxH"),
        (
            ["--model", "pinhole", "--fx", "500", "--size", "0x480"],
            "--size must be WxH in whole pixels of at least 1, e.g. 640x480, got '0x480'",
        ),
        (["--model", "fov_linear", "--size", "640x480"], "needs --horizontal-fov-deg"),
        (
            ["--model", "fov_linear", "--vertical-fov-deg", "-3", "--size", "640x480"],
            "--vertical-fov-deg must be",
        ),
        (
            ["--model", "fov_linear", "--fx", "3", "--horizontal-fov-deg", "60", "--size", "640x480"],
            "--fx does not apply",
        ),
        (["--model", "fisheye", "--size", "640x480"], "needs --projection"),
        (
            ["--model", "fisheye", "--projection", "orthographic", "--fov-deg", "200", "--size", "640x480"],
            "--fov-deg",
        ),
        (
            ["--model", "fisheye", "--projection", "equidistant", "--k2", "0.1", "--size", "640x480"],
            "kannala_brandt",
        ),
        (
            ["--model", "fisheye", "--projection", "equidistant", "--fy", "10", "--size", "640x480"],
            "--fy needs --fx",
        ),
        (["--model", "equirectangular", "--size", "640x480"], "--size: an equirectangular image must be 2:1"),
        (["--model", "equirectangular", "--cx", "3", "--size", "640x320"], "--cx does not apply"),
    ],
)
def test_new_invalid_values_name_the_flag(cli, args, needle):
    code, _, err = cli("camera", "new", *args, "--height-m", "1.5")
    assert code == 2
    assert needle in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--height-m", "0"], "--height-m"),
        (["--height-m", "1", "--pitch-deg", "91"], "--pitch-deg"),
        (["--height-m", "1", "--roll-deg", "-95"], "--roll-deg"),
        (["--height-m", "1", "--sigma-height-m", "-1"], "--sigma-height-m"),
        (["--height-m", "1", "--sigma-pitch-deg", "inf"], "--sigma-pitch-deg"),
    ],
)
def test_new_invalid_pose_names_the_flag(cli, args, needle):
    code, _, err = cli("camera", "new", "--model", "pinhole", "--fx", "500", "--size", "640x480", *args)
    assert code == 2 and needle in err and "Traceback" not in err


def test_new_usage_errors_name_the_flag(cli):
    code, _, err = cli(
        "camera", "new", "--model", "pinhole", "--fx", "abc", "--size", "640x480", "--height-m", "1"
    )
    assert code == 2 and "--fx" in err and "Traceback" not in err
    code, _, err = cli("camera", "new", "--model", "kodak", "--size", "640x480", "--height-m", "1")
    assert code == 2 and "--model" in err and "Traceback" not in err


def test_from_kitti(cli, tmp_path):
    calib = data_path("kitti", "object", "calib", "000000.txt")
    out = tmp_path / "kitti.json"
    code, stdout, err = cli(
        "camera", "from-kitti", calib, "--size", "1242x375", "--height-m", "1.65", "-o", out
    )
    assert code == 0, err
    camera = load_camera(out)
    # P2 of KITTI object frame 000000: fx = fy = 707.0493, cx = 604.0814, cy = 180.5066
    assert (camera.model.fx, camera.model.fy, camera.model.cx, camera.model.cy) == (
        707.0493,
        707.0493,
        604.0814,
        180.5066,
    )
    assert camera.pose.height_m == 1.65
    # camera 2 sits ~6 cm left of camera 0: -K^-1 p4 with p4 = (45.75831, -0.3454157, 0.004981016)
    assert "x -0.0605 m" in stdout


def test_from_kitti_bad_inputs(cli, tmp_path):
    bad = tmp_path / "calib.txt"
    bad.write_text("P0: 1 2 3\n")
    code, _, err = cli("camera", "from-kitti", bad, "--size", "1242x375", "--height-m", "1.65")
    assert code == 2 and "no P2 line" in err
    bad.write_text("P2: 1 2 3\n")
    code, _, err = cli("camera", "from-kitti", bad, "--size", "1242x375", "--height-m", "1.65")
    assert code == 2 and "12 values" in err
    code, _, err = cli(
        "camera", "from-kitti", tmp_path / "none.txt", "--size", "1242x375", "--height-m", "1.65"
    )
    assert code == 2 and "none.txt" in err
    code, _, err = cli(
        "camera", "from-kitti", bad, "--size", "1242x375", "--height-m", "1.65", "--matrix", "P9"
    )
    assert code == 2 and "--matrix" in err


def save(tmp_path, camera, name="cam.json"):
    path = tmp_path / name
    path.write_text(json.dumps(camera_to_dict(camera)))
    return path


def test_show_json_derived_values(cli, tmp_path):
    # fy = 500, cy = 239.5, 480 rows, level at 1.5 m: horizon at row cy; the bottom row centre
    # (v = 479) looks atan(239.5/500) down, so the blind area is 1.5 * 500 / 239.5 m.
    path = save(tmp_path, Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(1.5)))
    code, out, _ = cli("camera", "show", path, "--json")
    assert code == 0
    doc = json.loads(out)
    assert doc["model"] == "pinhole" and doc["format"] == "camrange-camera/1"
    assert doc["horizon_row_px"] == pytest.approx(239.5)
    assert doc["blind_area_m"] == pytest.approx(1.5 * 500 / 239.5)
    # edges at -0.5 and 639.5: 2 * atan(320 / 500)
    assert doc["horizontal_fov_deg"] == pytest.approx(2 * math.degrees(math.atan(320 / 500)))
    assert doc["vertical_fov_deg"] == pytest.approx(2 * math.degrees(math.atan(240 / 500)))
    assert doc["pose"]["height_m"] == 1.5 and doc["intrinsics"]["fx"] == 500.0
    # overriding the pitch moves the horizon up by fy * tan(pitch)
    code, out, _ = cli("camera", "show", path, "--json", "--pitch-deg", "10")
    assert json.loads(out)["horizon_row_px"] == pytest.approx(239.5 - 500 * math.tan(math.radians(10)))


def test_show_text(cli, tmp_path):
    camera = Camera(FovLinear(49.61, 53.07, 416, 416), Pose(1.2), class_heights_m={"fence": (0.86, 0.03)})
    code, out, _ = cli("camera", "show", save(tmp_path, camera))
    assert code == 0
    assert "fov_linear 416x416" in out
    assert "horizontal 49.610 deg, vertical 53.070 deg" in out
    assert "horizon row    207.50 px" in out
    # the paper: at 1.2 m the blind area of its camera is "around 2.4 m": 1.2 / tan(26.535 deg)
    assert f"blind area     {1.2 / math.tan(math.radians(53.07 / 2)):.3f} m" in out
    assert "fence: 0.86 m" in out


def test_show_looking_up_has_no_blind_area(cli, tmp_path):
    path = save(tmp_path, Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(1.5, pitch_deg=-60)))
    code, out, _ = cli("camera", "show", path, "--json")
    doc = json.loads(out)
    assert code == 0 and doc["blind_area_m"] is None
    # the horizon is 60 deg below the axis: row cy + fy * tan(60 deg), below the last row
    assert doc["horizon_row_px"] == pytest.approx(239.5 + 500 * math.tan(math.radians(60)))
    code, out, _ = cli("camera", "show", path)
    assert "none (no ground straight ahead in view)" in out and "outside the image's 480 rows" in out


def test_show_camera_looking_straight_down_has_no_horizon_row(cli, tmp_path):
    """Sweep 3: p90r10.json printed ``horizon row    -8914176084559170560.00 px``."""
    camera = Camera(Pinhole(554.256, 554.256, 319.5, 239.5, 640, 480), Pose(1.5, pitch_deg=90, roll_deg=10))
    path = save(tmp_path, camera)
    code, out, _ = cli("camera", "show", path)
    assert code == 0
    assert "horizon row    none (no horizon in view)" in out
    assert "blind area     0.000 m" in out  # the nadir is the principal point
    code, out, _ = cli("camera", "show", path, "--json")
    assert code == 0 and json.loads(out)["horizon_row_px"] is None


def test_show_and_range_name_the_horizon_row_alike(cli, tmp_path):
    """One name per concept: ``camera show --json`` said ``horizon_row``, ``range`` ``horizon_row_px``."""
    path = save(tmp_path, Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(1.5, pitch_deg=10)))
    shown = json.loads(cli("camera", "show", path, "--json")[1])
    ranged = json.loads(cli("range", "--camera", path, "--json")[1])
    assert "horizon_row" not in shown
    assert (
        shown["horizon_row_px"]
        == ranged["horizon_row_px"]
        == pytest.approx(239.5 - 500 * math.tan(0.17453292519943295))
    )


def test_show_opencv_yaml(cli):
    path = data_path("chessboard", "reference_left_intrinsics.yml")
    code, out, _ = cli("camera", "show", path, "--json")
    assert code == 0
    doc = json.loads(out)
    assert doc["format"] == "opencv-yaml" and doc["pose"] is None and doc["blind_area_m"] is None
    assert doc["intrinsics"]["fx"] == pytest.approx(535.9157, abs=1e-4)  # the file's camera_matrix
    code, out, _ = cli("camera", "show", path, "--height-m", "1.2")
    assert code == 0 and "blind area" in out and "height_m 1.2" in out
    code, _, err = cli("camera", "show", path, "--pitch-deg", "3")
    assert code == 2 and "--height-m" in err


GOOD = camera_to_dict(Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(1.5)))


def broken(change):
    doc = json.loads(json.dumps(GOOD))
    change(doc)
    return doc


@pytest.mark.parametrize(
    ("doc", "needle"),
    [
        (broken(lambda d: d["intrinsics"].pop("fx")), "intrinsics.fx is missing"),
        (broken(lambda d: d.pop("pose")), "pose is missing"),
        (broken(lambda d: d["pose"].pop("height_m")), "pose.height_m is missing"),
        (broken(lambda d: d["intrinsics"].update(fx=-500.0)), "intrinsics.fx must be a positive"),
        (broken(lambda d: d["intrinsics"].update(fy=0)), "intrinsics.fy must be a positive"),
        (broken(lambda d: d["pose"].update(pitch_deg=120.0)), "pose.pitch_deg must be within +-90"),
        (broken(lambda d: d["pose"].update(roll_deg=-91)), "pose.roll_deg must be within +-90"),
        (broken(lambda d: d["pose"].update(height_m=-1)), "pose.height_m must be a positive"),
        (broken(lambda d: d["intrinsics"].update(fx="500")), "intrinsics.fx must be a number"),
        (broken(lambda d: d["intrinsics"].update(width=640.5)), "intrinsics.width must be a whole number"),
        (broken(lambda d: d["intrinsics"].update(cx=True)), "intrinsics.cx must be a number"),
        (broken(lambda d: d.update(pose=[1.5, 0])), "pose must be an object"),
        (broken(lambda d: d.update(model="kodak")), "model must be one of pinhole, fov_linear"),
        (broken(lambda d: d.update(colour="red")), "unknown field 'colour'"),
        (broken(lambda d: d["intrinsics"].update(k4=0.1)), "unknown field 'k4'"),
        (broken(lambda d: d.update(format="camrange-camera/9")), "format must be"),
        # by its dotted field, as pose's are (was `bad.json: uncertainty: uncertainty box_px must ...`)
        (
            broken(lambda d: d.update(uncertainty={"box_px": -1})),
            "bad.json: uncertainty.box_px must be a non-negative",
        ),
        (broken(lambda d: d.update(class_heights_m={"fence": [0.86]})), "class_heights_m.fence"),
        ([1, 2, 3], "must be a JSON object"),
    ],
)
def test_show_rejects_each_invalid_field(cli, tmp_path, doc, needle):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))
    code, out, err = cli("camera", "show", path)
    assert code == 2
    assert needle in err and str(path) in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1 and out == ""


@pytest.mark.parametrize(
    ("text", "needle"),
    [("{not json", "not valid JSON"), ("", "not valid JSON")],
)
def test_show_rejects_non_json(cli, tmp_path, text, needle):
    path = tmp_path / "bad.json"
    path.write_text(text)
    code, _, err = cli("camera", "show", path)
    assert code == 2 and needle in err and "Traceback" not in err


def test_show_missing_file(cli, tmp_path):
    code, _, err = cli("camera", "show", tmp_path / "none.json")
    assert code == 2 and "none.json" in err
    code, _, err = cli("camera", "show", tmp_path / "none.yml")
    assert code == 2 and "none.yml" in err


def test_subprocess_entry_point(tmp_path):
    """Once through a real process: exit codes and streams as a shell sees them."""
    out = tmp_path / "cam.json"
    entry = "import sys; from camrange.cli import main; sys.exit(main())"
    run = [
        sys.executable,
        "-c",
        entry,
        "camera",
        "new",
        "--model",
        "pinhole",
        "--fx",
        "500",
        "--size",
        "640x480",
        "--height-m",
        "1.5",
        "-o",
        str(out),
    ]
    done = subprocess.run(run, capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    done = subprocess.run([*run[:-2], "--pitch-deg", "100"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "--pitch-deg" in done.stderr and "Traceback" not in done.stderr
    assert np.isclose(load_camera(out).model.fx, 500.0)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    fx=st.floats(50.0, 5000.0),
    aspect=st.floats(0.8, 1.25),
    cx=st.floats(0.0, 2000.0),
    cy=st.floats(0.0, 1500.0),
    k1=st.floats(-0.5, 0.5),
    height_m=st.floats(0.1, 10.0),
    pitch_deg=st.floats(-90.0, 90.0),
)
def test_new_then_load_round_trips_random_pinholes(tmp_path, fx, aspect, cx, cy, k1, height_m, pitch_deg):
    from camrange.cli import main

    out = tmp_path / "random.json"
    code = main(
        [
            "camera",
            "new",
            "--model",
            "pinhole",
            "--fx",
            repr(fx),
            "--fy",
            repr(fx * aspect),
            "--cx",
            repr(cx),
            "--cy",
            repr(cy),
            "--k1",
            repr(k1),
            "--size",
            "2000x1500",
            "--height-m",
            repr(height_m),
            "--pitch-deg",
            repr(pitch_deg),
            "-o",
            str(out),
        ]
    )
    assert code == 0
    camera = load_camera(out)
    assert camera.model == Pinhole(fx, fx * aspect, cx, cy, 2000, 1500, k1=k1)  # repr() round-trips floats
    assert camera.pose == Pose(height_m, pitch_deg)


def test_new_and_from_kitti_json(cli, tmp_path, data):
    out = tmp_path / "cam.json"
    code, stdout, err = cli(
        "camera",
        "new",
        "--model",
        "pinhole",
        "--fx",
        "500",
        "--size",
        "640x480",
        "--height-m",
        "1.2",
        "-o",
        out,
        "--json",
    )
    assert code == 0, err
    doc = json.loads(stdout)
    assert doc["path"] == str(out) and doc["camera"]["intrinsics"]["fx"] == 500.0
    assert json.loads(out.read_text()) == doc["camera"]
    calib = data("kitti", "object", "calib", "000000.txt")
    code, stdout, err = cli(
        "camera", "from-kitti", calib, "--size", "1242x375", "--height-m", "1.65", "--json"
    )
    assert code == 0, err
    doc = json.loads(stdout)
    assert doc["path"] is None and doc["camera"]["intrinsics"]["fx"] == pytest.approx(707.0493)


def _opencv_yaml(path):
    """An OpenCV calibration file as OpenCV's calibration sample writes it."""
    import cv2

    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_WRITE)
    fs.write("image_width", 640)
    fs.write("image_height", 480)
    fs.write("camera_matrix", np.array([[520.0, 0, 319.5], [0, 521.0, 239.5], [0, 0, 1]]))
    fs.write("distortion_coefficients", np.array([[0.1, -0.2, 0.001, 0.002, 0.05]]))
    fs.release()
    return path


@pytest.mark.parametrize(
    ("name", "content", "needle"),
    [
        ("bin.json", b"\xff\xd8\xff\xe0\x00\x10JFIF\x00", "not UTF-8 text"),  # a JPEG's first bytes
        ("photo.json", b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", "not UTF-8 text"),
        ("empty.yml", b"", "empty or malformed YAML/XML"),
        ("broken.yaml", b":::: not yaml [", "empty or malformed YAML/XML"),
        ("broken.xml", b"nope", "empty or malformed YAML/XML"),
        (  # beyond Python's 4300-digit limit: the field is named (it was "not a camera file (... use
            # sys.set_int_max_str_digits() ...)")
            "digits.json",
            b'{"model": "equirectangular", "intrinsics": {"width": ' + b"9" * 5000 + b', "height": 512}, '
            b'"pose": {"height_m": 1.5}}',
            "intrinsics.width must be from 1 to 65536 px, got '9999999999999999'... (5000 characters)",
        ),
    ],
)
def test_camera_files_that_are_not_text_or_not_yaml_are_one_line(cli, tmp_path, name, content, needle):
    path = tmp_path / name
    path.write_bytes(content)
    for args in (("camera", "show", path, "--height-m", "1.5"), ("range", "--camera", path)):
        code, out, err = cli(*args)
        assert code == 2 and needle in err and str(path) in err, (args, err)
        assert "Traceback" not in err and len(err.strip().splitlines()) == 1 and out == ""


def test_opencv_calibration_needs_a_pose_where_distances_are_measured(cli, tmp_path):
    """No pose in an OpenCV file: refused where distances need one (it was a silent 1.5 m)."""
    from camrange.camera import load_camera, load_camera_model, read_opencv_yaml

    yml = _opencv_yaml(tmp_path / "left.yml")
    code, _, err = cli("range", "--camera", yml)
    assert code == 2 and "holds no pose" in err and "camrange camera from-opencv" in err
    assert len(err.strip().splitlines()) == 1
    out = tmp_path / "cam.json"
    code, _, err = cli("camera", "from-opencv", yml, "--height-m", "1.4", "--pitch-deg", "2", "-o", out)
    assert code == 0, err
    camera = load_camera(out)
    assert camera.model == read_opencv_yaml(yml) == load_camera_model(yml)
    assert (camera.pose.height_m, camera.pose.pitch_deg) == (1.4, 2.0)
    assert camera.model.fy == 521.0 and camera.model.k3 == 0.05  # the file's values
    assert load_camera(yml, pose=Pose(1.2)).pose.height_m == 1.2  # the API may pass one
    code, out_text, _ = cli("range", "--camera", out)
    assert code == 0 and "blind area" in out_text
    code, _, err = cli("camera", "from-opencv", tmp_path / "cam.json", "--height-m", "1.4")
    # was 'an OpenCV calibration file ends in .xml, .yaml, .yml': an OpenCV calibration may be JSON
    assert code == 2 and "a camrange camera file, not an OpenCV calibration: needs no conversion" in err


def test_camera_json_with_a_byte_order_mark_is_read(cli, tmp_path):
    """Windows editors write a UTF-8 BOM; camera files are read as CSVs were (it was refused)."""
    plain = tmp_path / "plain.json"
    code, _, err = cli(
        "camera",
        "new",
        "--model",
        "pinhole",
        "--fx",
        "700",
        "--size",
        "640x480",
        "--height-m",
        "1.5",
        "-o",
        plain,
    )
    assert code == 0, err
    marked = tmp_path / "bom.json"
    marked.write_bytes(b"\xef\xbb\xbf" + plain.read_bytes())
    assert load_camera(marked) == load_camera(plain)
    code, _, err = cli("range", "--camera", marked)
    assert code == 0, err


FISHEYE_NEW = ["--model", "fisheye", "--projection", "kannala_brandt", "--size", "640x480"]
PINHOLE_NEW = ["--model", "pinhole", "--fx", "500", "--size", "640x480"]


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        # fisheye: the camera file got "cx": NaN; a NaN/inf k1/k4 was "--fx must be a positive ..."
        ([*FISHEYE_NEW, "--cx", "nan"], "--cx must be finite, got nan"),
        ([*FISHEYE_NEW, "--cy", "inf"], "--cy must be finite, got inf"),
        ([*FISHEYE_NEW, "--k1", "nan"], "--k1 must be finite, got nan"),
        ([*FISHEYE_NEW, "--k4", "inf"], "--k4 must be finite, got inf"),
        ([*FISHEYE_NEW, "--fx", "300", "--k2", "-inf"], "--k2 must be finite, got -inf"),
        ([*PINHOLE_NEW, "--k1", "nan"], "--k1 must be finite, got nan"),
        ([*PINHOLE_NEW, "--p2", "-inf"], "--p2 must be finite, got -inf"),
        ([*PINHOLE_NEW, "--yaw-deg", "nan"], "--yaw-deg must be finite, got nan"),
        ([*PINHOLE_NEW, "--pitch-deg", "nan"], "--pitch-deg must be within +-90"),
        # a principal point far outside the image: distances of millions of metres
        ([*PINHOLE_NEW, "--cx", "1e9"], "--cx must be from -640.5 to 1279.5 px"),
        ([*FISHEYE_NEW, "--cy", "-1000"], "--cy must be from -480.5 to 959.5 px"),
        # a folding Kannala-Brandt curve: named by its flags (was "k1..k4 ... inside fov_deg 180")
        (
            [*FISHEYE_NEW, "--fx", "300", "--k1", "-2"],
            "--k1..--k4 (-2.0, 0.0, 0.0, 0.0) fold the Kannala-Brandt curve back 23.4 deg off axis, "
            "inside --fov-deg 180: rays beyond it would share pixels with nearer ones (give --fov-deg "
            "at most 46.8, or check the coefficients)",
        ),
    ],
)
def test_new_refuses_nan_inf_and_a_far_principal_point_naming_the_flag(cli, tmp_path, args, needle):
    out = tmp_path / "cam.json"
    code, stdout, err = cli("camera", "new", *args, "--height-m", "1.5", "-o", out)
    assert code == 2 and needle in err, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1 and stdout == ""
    assert not out.exists()


GOOD_MODEL = Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480)


@pytest.mark.parametrize(
    ("model", "field", "value", "needle"),
    [
        ("fisheye", "cx", float("nan"), "intrinsics.cx must be finite, got nan"),
        ("fisheye", "k1", float("inf"), "intrinsics.k1 must be finite, got inf"),
        ("pinhole", "k3", float("nan"), "intrinsics.k3 must be finite, got nan"),
        ("pinhole", "cx", 1e9, "intrinsics.cx must be from -640.5 to 1279.5 px"),
        ("fisheye", "cy", -1e6, "intrinsics.cy must be from -480.5 to 959.5 px"),
    ],
)
def test_camera_files_with_nan_or_a_far_principal_point_are_refused(
    cli, tmp_path, model, field, value, needle
):
    base = Fisheye.from_fov("kannala_brandt", 180.0, 640, 480) if model == "fisheye" else GOOD_MODEL
    doc = camera_to_dict(Camera(base, Pose(1.5)))
    doc["intrinsics"][field] = value
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))  # json writes NaN and Infinity, and Python's json reads them
    for args in (("camera", "show", path), ("range", "--camera", path)):
        code, out, err = cli(*args)
        assert code == 2 and f"{path}: {needle}" in err, (args, err)
        assert "Traceback" not in err and len(err.strip().splitlines()) == 1 and out == ""


def _opencv_yaml_with(path, k):
    import cv2

    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_WRITE)
    fs.write("image_width", 640)
    fs.write("image_height", 480)
    fs.write("camera_matrix", np.array(k, dtype=np.float64))
    fs.release()
    return path


def test_from_opencv_warns_once_about_a_small_skew_and_refuses_a_large_one(cli, tmp_path):
    small = _opencv_yaml_with(tmp_path / "small.yml", [[520, 0.5, 319.5], [0, 521, 239.5], [0, 0, 1]])
    out = tmp_path / "cam.json"
    code, stdout, err = cli("camera", "from-opencv", small, "--height-m", "1.4", "-o", out)
    assert code == 0, err
    assert err == (
        f"camrange: warning: {small}: camera_matrix[0, 1] (skew) 0.5 dropped: the pinhole model has none "
        "(columns move by up to 0.23 px)\n"
    )
    assert load_camera(out).model == Pinhole(520.0, 521.0, 319.5, 239.5, 640, 480)
    code, stdout, err = cli("camera", "show", small, "--json")
    assert code == 0 and json.loads(stdout)["intrinsics"]["fx"] == 520.0 and err.count("warning") == 1
    large = _opencv_yaml_with(tmp_path / "large.yml", [[520, 50, 319.5], [0, 521, 239.5], [0, 0, 1]])
    scaled = _opencv_yaml_with(tmp_path / "scaled.yml", [[1040, 0, 639], [0, 1042, 479], [0, 0, 2]])
    for path, needle in (
        (large, "(skew) is 50, which moves columns by up to 23 px"),
        (scaled, "[2, 2] must be 1"),
    ):
        for args in (("camera", "from-opencv", path, "--height-m", "1.4"), ("camera", "show", path)):
            code, stdout, err = cli(*args)
            assert code == 2 and needle in err and str(path) in err, (args, err)
            assert "Traceback" not in err and len(err.strip().splitlines()) == 1 and stdout == ""


def test_convert_from_camera_warns_about_a_dropped_skew_as_camera_show_does(cli, tmp_path):
    """convert --from-camera read OpenCV files through load_camera_model, which dropped a skew silently."""
    import cv2

    small = _opencv_yaml_with(tmp_path / "small.yml", [[520, 0.5, 319.5], [0, 521, 239.5], [0, 0, 1]])
    image = tmp_path / "in.png"
    cv2.imwrite(str(image), np.full((480, 640, 3), 90, np.uint8))
    args = ("convert", image, "--from", "perspective", "--from-camera", small, "--to", "equirect")
    code, _, err = cli(*args, "--size", "64x32", "--output", tmp_path / "out.png")
    assert code == 0, err
    assert err == (
        f"camrange: warning: {small}: camera_matrix[0, 1] (skew) 0.5 dropped: the pinhole model has none "
        "(columns move by up to 0.23 px)\n"
    )  # once, the line camera show and from-opencv print
    no_skew = _opencv_yaml_with(tmp_path / "none.yml", [[520, 0, 319.5], [0, 521, 239.5], [0, 0, 1]])
    code, _, err = cli(*args[:5], no_skew, *args[6:], "--size", "64x32", "--output", tmp_path / "o2.png")
    assert code == 0 and err == ""


def _kitti_calib(path):
    """A KITTI calib file: P2 of object frame 000000 (fx = fy = 707.0493, cx = 604.0814, cy = 180.5066)."""
    p2 = "707.0493 0 604.0814 45.75831 0 707.0493 180.5066 -0.3454157 0 0 1 0.004981016"
    path.write_text(f"P0: {p2}\nP1: {p2}\nP2: {p2}\nP3: {p2}\n")
    return path


OUTSIDE = "lies outside the 640x480 image; the intrinsics may be for another resolution"


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        # a 1920x1080 calibration's centre given for a 640x480 image: accepted (inside the bound), said
        ([*PINHOLE_NEW, "--cx", "960", "--cy", "540"], f"principal point --cx 960, --cy 540 {OUTSIDE}"),
        ([*FISHEYE_NEW, "--cy", "-40"], f"principal point --cy -40 {OUTSIDE}"),
        ([*PINHOLE_NEW, "--cx", "639.5", "--cy", "-0.5"], None),  # the image's outer edges: inside
        (PINHOLE_NEW, None),
    ],
)
def test_new_warns_when_the_principal_point_lies_outside_the_image(cli, tmp_path, args, expected):
    out = tmp_path / "cam.json"
    code, stdout, err = cli("camera", "new", *args, "--height-m", "1.5", "-o", out)
    assert code == 0 and out.is_file() and stdout.startswith("wrote"), err
    assert err == ("" if expected is None else f"camrange: warning: {expected}\n")


def test_files_with_the_principal_point_outside_the_image_are_warned(cli, tmp_path):
    """camera show and from-opencv/-kitti: a principal point outside the image names the file and values."""
    far = save(tmp_path, Camera(Pinhole(500.0, 500.0, 960.0, 540.0, 640, 480), Pose(1.5)), "far.json")
    code, stdout, err = cli("camera", "show", far, "--json")
    assert code == 0 and json.loads(stdout)["intrinsics"]["cx"] == 960.0
    assert err == f"camrange: warning: {far}: principal point cx 960, cy 540 {OUTSIDE}\n"
    yml = _opencv_yaml_with(tmp_path / "far.yml", [[520, 0, 319.5], [0, 521, 700], [0, 0, 1]])
    for args in (("camera", "show", yml), ("camera", "from-opencv", yml, "--height-m", "1.4")):
        code, _, err = cli(*args)
        assert code == 0 and err == f"camrange: warning: {yml}: principal point cy 700 {OUTSIDE}\n", args
    calib = _kitti_calib(tmp_path / "calib.txt")
    code, _, err = cli("camera", "from-kitti", calib, "--size", "600x180", "--height-m", "1.65")
    assert code == 0 and err == (
        f"camrange: warning: {calib} (P2, --size 600x180): principal point cx 604.081, cy 180.507 lies "
        "outside the 600x180 image; the intrinsics may be for another resolution\n"
    )
    code, _, err = cli("camera", "from-kitti", calib, "--size", "1242x375", "--height-m", "1.65")
    assert code == 0 and err == ""  # KITTI's own size: inside
    inside = save(tmp_path, Camera(GOOD_MODEL, Pose(1.5)), "good.json")
    assert cli("camera", "show", inside)[2] == ""


def test_fisheye_focal_length_derived_from_the_coefficients_names_them_not_fx(cli):
    """Without --fx, k1..k4 set the focal length fitting the image circle (it said "--fx ... got -38.8")."""
    code, stdout, err = cli("camera", "new", *FISHEYE_NEW, "--k1", "-2", "--height-m", "1.5")
    # Kannala-Brandt radius at 90 deg: pi/2 - 2 (pi/2)^3 = -6.18; f = 240 / -6.18 = -38.8
    assert code == 2 and stdout == ""
    assert err == (
        "camrange: error: --k1..--k4 (--k1 -2) give the edge of --fov-deg 180 the radius -6.18 at unit focal "
        "length, so the focal length that fits the image circle to the image is not positive: give --fx, "
        "a smaller --fov-deg or other coefficients\n"
    )
    code, _, err = cli("camera", "new", *FISHEYE_NEW, "--k1", "-2", "--fx", "-5", "--height-m", "1.5")
    assert code == 2 and "--fx must be a positive focal length" in err  # --fx given: named
    code, _, err = cli("camera", "new", *FISHEYE_NEW, "--k1", "-2", "--fov-deg", "40", "--height-m", "1.5")
    assert code == 0, err  # r(20 deg) = 0.349 - 2 * 0.349^3 = 0.26 > 0, and still rising there
    # at 60 deg the edge's radius is positive (0.24) but the curve turns back at 23.4 deg, where
    # dr/dtheta = 1 - 6 theta^2 = 0 (theta = 1/sqrt(6)): rays beyond it share pixels with nearer ones
    code, _, err = cli("camera", "new", *FISHEYE_NEW, "--k1", "-2", "--fov-deg", "60", "--height-m", "1.5")
    assert code == 2 and "fold the Kannala-Brandt curve back 23.4 deg off axis" in err, err
    assert len(err.strip().splitlines()) == 1


KITTI_P2 = "P2: 721.5377 0 609.5593 44.85728 0 721.5377 172.854 0.2163791 0 0 1 0.002745884\n"


@pytest.mark.parametrize(
    ("p2", "code", "needle"),
    [
        (KITTI_P2.replace(" 0 0 1 0.002745884", " 0 0 2 0.002745884"), 2, "P2[2, 2] must be 1, got 2"),
        (KITTI_P2.replace("721.5377 0 609.5593", "721.5377 9 609.5593"), 2, "P2[0, 1] (skew) is 9"),
        (KITTI_P2.replace("721.5377 0 609.5593", "721.5377 0.5 609.5593"), 0, "P2[0, 1] (skew) 0.5 dropped"),
        (KITTI_P2.replace("0 721.5377 172.854", "3 721.5377 172.854"), 2, "[2, 1] must be 0"),
    ],
)
def test_kitti_calibs_are_checked_as_opencv_files_are(cli, tmp_path, p2, code, needle):
    """A KITTI P2 whose left 3x3 is no intrinsic matrix (it was used as written, skew dropped in silence)."""
    calib = tmp_path / "000000.txt"
    calib.write_text(p2)
    got, _, err = cli("camera", "from-kitti", calib, "--size", "1242x375", "--height-m", "1.65")
    assert got == code and needle in err and len(err.strip().splitlines()) == 1, err


def test_opencv_yaml_with_a_byte_order_mark_or_a_fractional_size(cli, tmp_path):
    """A BOM is read as in camera JSON (FileStorage refused it); a 640.5 px size is refused (it was cut)."""
    yml = _opencv_yaml(tmp_path / "left.yml")
    marked = tmp_path / "bom.yml"
    marked.write_bytes(b"\xef\xbb\xbf" + yml.read_bytes())
    from camrange.camera import read_opencv_yaml

    assert read_opencv_yaml(marked) == read_opencv_yaml(yml)
    fractional = tmp_path / "frac.yml"
    fractional.write_text(yml.read_text().replace("image_width: 640", "image_width: 640.5"))
    code, _, err = cli("camera", "from-opencv", fractional, "--height-m", "1.5")
    assert code == 2 and "image_width must be a whole number of pixels, got 640.5" in err


def test_fisheye_coefficients_deriving_an_absurd_focal_length_are_named(cli):
    code, _, err = cli("camera", "new", *FISHEYE_NEW, "--k1", "1e300", "--height-m", "1.5")
    # 240 px / 3.88e300 (the image circle over the edge radius at unit focal length)
    assert code == 2 and "(--k1 1e+300)" in err and "6.19e-299 px, outside 0.001 to 1e+09" in err, err
    code, _, err = cli(
        "camera", "new", "--model", "pinhole", "--size", "100000x100000", "--fx", "500", "--height-m", "1"
    )
    assert code == 2 and "width must be at most 65536 px" in err, err


def test_new_says_the_roll_beside_height_and_pitch(cli, tmp_path):
    """The "wrote" line gave height and pitch, not the roll."""
    out = tmp_path / "cam.json"
    code, stdout, err = cli("camera", "new", *PINHOLE_NEW, *POSE, "-o", out)
    assert code == 0, err
    assert stdout == (
        f"wrote {out}: pinhole 640x480, FOV 65.24 x 51.28 deg, height 1.65 m, pitch 2 deg, roll -1 deg\n"
    )  # hfov = 2 atan(320 / 500) = 65.24 deg, vfov = 2 atan(240 / 500) = 51.28 deg
    calib = _kitti_calib(tmp_path / "calib.txt")
    code, stdout, err = cli("camera", "from-kitti", calib, "--size", "1242x375", *POSE, "-o", out)
    assert code == 0 and "height 1.65 m, pitch 2 deg, roll -1 deg" in stdout, err
    code, stdout, err = cli("camera", "new", *PINHOLE_NEW, *POSE, "--yaw-deg", "30", "-o", out)
    assert code == 0 and stdout.endswith("roll -1 deg, yaw 30 deg\n"), stdout  # said only when not 0


@pytest.mark.parametrize("matrix", ["P0", "P1", "P2", "P3"])
def test_kitti_calib_giving_the_matrix_twice_is_refused_naming_the_lines(cli, tmp_path, matrix):
    """A second P2 line was ignored: the first was used in silence."""
    calib = _kitti_calib(tmp_path / "calib.txt")
    other = "700 0 600 45 0 700 180 -0.3 0 0 1 0.005"
    calib.write_text(calib.read_text() + f"{matrix}: {other}\n")  # lines 1-4 P0..P3, line 5 again
    number = int(matrix[1]) + 1
    args = ("camera", "from-kitti", calib, "--size", "1242x375", "--height-m", "1.65", "--matrix", matrix)
    code, out, err = cli(*args)
    assert code == 2 and out == ""
    assert err == f"camrange: error: {calib}: {matrix} is given more than once (lines {number} and 5)\n"
    with pytest.raises(CamrangeError, match=f"{matrix} is given more than once"):
        read_kitti_calib(calib, 1242, 375, matrix)


def test_kitti_calib_with_another_matrix_twice_reads_the_one_asked_for(cli, tmp_path):
    """Only the matrix read must be given once: P0 twice does not change P2's camera."""
    calib = _kitti_calib(tmp_path / "calib.txt")
    calib.write_text(calib.read_text() + "P0: 700 0 600 0 0 700 180 0 0 0 1 0\nR0_rect: 1 0 0 0 1 0 0 0 1\n")
    model, _ = read_kitti_calib(calib, 1242, 375)
    assert model.fx == 707.0493  # _kitti_calib's P2
    code, _, err = cli("camera", "from-kitti", calib, "--size", "1242x375", "--height-m", "1.65")
    assert code == 0 and err == ""


LONG = "1" + "0" * 5000  # beyond Python's 4300-digit int conversion limit
WIDE = "1" + "0" * 400  # within it, beyond a float (1.8e308): an OverflowError traceback before
# said as tables say a cell (camrange.tables.shown_cell); it was 'a number of 5001 digits', '... 401 digits'
LONG_SHOWN = "'1000000000000000'... (5001 characters)"
WIDE_SHOWN = "'1000000000000000'... (401 characters)"


@pytest.mark.parametrize(
    ("section", "field", "digits", "needle"),
    [
        ("intrinsics", "width", LONG, f"intrinsics.width must be from 1 to 65536 px, got {LONG_SHOWN}"),
        ("intrinsics", "width", WIDE, f"intrinsics.width must be from 1 to 65536 px, got {WIDE_SHOWN}"),
        ("intrinsics", "fx", WIDE, f"intrinsics.fx is out of range, got {WIDE_SHOWN}"),
        (
            "intrinsics",
            "cx",
            "-" + LONG,
            "intrinsics.cx is out of range, got '-100000000000000'... (5002 characters)",
        ),
        ("pose", "height_m", LONG, f"pose.height_m is out of range, got {LONG_SHOWN}"),
        ("uncertainty", "box_px", WIDE, f"uncertainty.box_px is out of range, got {WIDE_SHOWN}"),
        ("class_heights_m", "person", LONG, f"class_heights_m.person is out of range, got {LONG_SHOWN}"),
    ],
)
def test_camera_file_numbers_of_thousands_of_digits_name_their_field(
    cli, tmp_path, section, field, digits, needle
):
    """A 5000-digit number gave Python's sys.set_int_max_str_digits() advice, 400 digits a traceback."""
    doc = camera_to_dict(Camera(GOOD_MODEL, Pose(1.5)))
    doc.setdefault(section, {})[field] = "HUGE"
    if section == "class_heights_m":
        doc[section][field] = ["HUGE", 0.1]
    path = tmp_path / "huge.json"
    path.write_text(json.dumps(doc).replace('"HUGE"', digits))
    for args in (("camera", "show", path), ("range", "--camera", path)):
        code, out, err = cli(*args)
        assert code == 2 and out == "" and f"camrange: error: {path}: {needle}" in err, (args, err)
        assert len(err.strip().splitlines()) == 1 and "sys." not in err and "Traceback" not in err
    assert load_camera(save(tmp_path, Camera(GOOD_MODEL, Pose(1.5)))).model == GOOD_MODEL  # ints still read


def test_camera_documents_from_the_api_with_an_integer_beyond_a_float_name_it():
    """camera_from_dict raised OverflowError (not a ValueError) for a Python int of 401 digits."""
    from camrange.camera import camera_from_dict

    doc = camera_to_dict(Camera(GOOD_MODEL, Pose(1.5)))
    doc["intrinsics"]["fx"] = 10**400
    with pytest.raises(CamrangeError) as info:
        camera_from_dict(doc, "cam")
    assert str(info.value) == f"cam: intrinsics.fx is out of range, got {WIDE_SHOWN}"  # was '... 401 digits'


@pytest.mark.parametrize(
    ("value", "shown"),
    [
        (10**5000, "'1000000000000000'... (5001 characters)"),
        (-(7 * 10**9999) - 3, "'-700000000000000'... (10001 characters)"),
    ],
    ids=["5001 digits", "-10001 digits"],  # pytest's own id of such an int is str(): the same ValueError
)
def test_an_api_integer_past_pythons_digit_limit_is_named_by_its_field(value, shown):
    """str() of an int of more than 4300 digits raises ValueError: the message was Python's, no field."""
    from camrange.camera import camera_from_dict

    doc = camera_to_dict(Camera(GOOD_MODEL, Pose(1.5)))
    doc["intrinsics"]["fx"] = value
    with pytest.raises(CamrangeError) as info:
        camera_from_dict(doc, "cam")
    assert str(info.value) == f"cam: intrinsics.fx is out of range, got {shown}"


def test_measure_and_demo_warn_once_about_a_principal_point_outside_the_image(cli, tmp_path):
    """The camera commands warned; measure, demo, range and synth loaded the same file in silence."""
    import cv2

    folder = tmp_path / "frames"
    folder.mkdir()
    for i in range(3):
        cv2.imwrite(str(folder / f"f{i}.png"), np.full((480, 640, 3), 60 * i, np.uint8))
    far = save(tmp_path, Camera(Pinhole(500.0, 500.0, 960.0, 540.0, 640, 480), Pose(1.5)), "far.json")
    warning = f"camrange: warning: {far}: principal point cx 960, cy 540 {OUTSIDE}"
    code, _, err = cli("measure", folder, "--camera", far, "--detector", "synth:")
    assert code == 0 and err.splitlines() == [warning], err  # once for the folder, not per image
    inside = save(tmp_path, Camera(GOOD_MODEL, Pose(1.5)), "good.json")
    code, _, err = cli("measure", folder, "--camera", inside, "--detector", "synth:")
    assert code == 0 and err == "", err
    from camrange.synth.generate import SYNTH_CAMERAS

    paper = SYNTH_CAMERAS["paper"]  # 416x416, centred
    path = save(
        tmp_path, dataclasses.replace(paper, model=dataclasses.replace(paper.model, cx=500.0)), "cx500.json"
    )
    code, _, err = cli("demo", "--camera", path, "--out", tmp_path / "demo", "--objects", "3", "--json")
    assert code == 0, err
    assert err == (
        f"camrange: warning: {path}: principal point cx 500 lies outside the 416x416 image; "
        "the intrinsics may be for another resolution\n"
    )
    code, _, err = cli("demo", "--camera", "paper", "--out", tmp_path / "preset", "--objects", "3", "--json")
    assert code == 0 and err == "", err
    # range and the synth commands load camera files too (camera_from_spec: demo's loader)
    code, _, err = cli("range", "--camera", far, "--json")
    assert code == 0 and err.splitlines() == [warning], err
    code, _, err = cli("synth", "street", "--camera", path, "--out", tmp_path / "street", "--objects", "2")
    assert code == 0 and err.splitlines() == [
        f"camrange: warning: {path}: principal point cx 500 lies outside the 416x416 image; "
        "the intrinsics may be for another resolution"
    ], err
    code, _, err = cli("range", "--camera", inside, "--json")
    assert code == 0 and err == "", err
