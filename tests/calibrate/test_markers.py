"""Ground-marker calibration (navigation-aid paper, section 4.1, eq. 1-3, Tables 2-3)."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from camrange.calibrate import (
    calibrate_markers,
    horizontal_fov_from_markers_deg,
    horizontal_readings,
    vertical_fov_from_blind_area_deg,
    vertical_readings,
)
from camrange.camera import Camera, FovLinear, Pose, load_camera
from camrange.errors import CamrangeError
from tests.conftest import data_path

TABLE2 = ("paper", "nfd_table2_vertical_fov.csv")
TABLE3 = ("paper", "nfd_table3_horizontal_fov.csv")


def table_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_paper_tables_through_the_cli(cli):
    v, h = data_path(*TABLE2), data_path(*TABLE3)
    code, out, err = cli("calibrate", "markers", "--vertical", v, "--horizontal", h, "--json")
    assert code == 0, err
    doc = json.loads(out)
    # The paper's "Average" rows: Table 2 vertical FOV 53.07 deg (beta 63.46, alpha 26.54),
    # Table 3 horizontal FOV 49.61 deg (gamma 24.81).
    assert round(doc["vertical_fov_deg"], 2) == 53.07
    assert round(doc["horizontal_fov_deg"], 2) == 49.61
    assert doc["beta_deg"] == pytest.approx(63.46, abs=0.005)
    assert doc["alpha_deg"] == pytest.approx(26.54, abs=0.005)
    assert doc["gamma_deg"] == pytest.approx(24.81, abs=0.005)
    # Every reading against the table's own columns (the paper prints 2 decimals).
    vertical, horizontal = doc["readings"]["vertical"], doc["readings"]["horizontal"]
    paper_v, paper_h = table_rows(v), table_rows(h)
    assert len(vertical) == len(paper_v) == 5 and len(horizontal) == len(paper_h) == 5
    for ours, theirs in zip(vertical, paper_v, strict=True):
        for key in ("beta_deg", "alpha_deg", "vertical_fov_deg"):
            assert ours[key] == pytest.approx(float(theirs[key]), abs=0.01), (theirs["reading"], key)
        assert ours["camera_height_m"] == float(theirs["camera_height_m"])
    for ours, theirs in zip(horizontal, paper_h, strict=True):
        for key in ("gamma_deg", "horizontal_fov_deg"):
            assert ours[key] == pytest.approx(float(theirs[key]), abs=0.01), (theirs["reading"], key)
    assert [r["line"] for r in vertical] == [2, 3, 4, 5, 6]


def test_text_output_shows_readings_and_means(cli):
    code, out, _ = cli("calibrate", "markers", "--vertical", data_path(*TABLE2))
    assert code == 0
    assert "vertical_fov_deg 53.07" in out
    assert "53.950" in out  # reading (a)
    assert "horizontal_fov_deg" not in out.splitlines()[-1]


def test_only_horizontal_gives_null_vertical(cli):
    code, out, _ = cli("calibrate", "markers", "--horizontal", data_path(*TABLE3), "--json")
    doc = json.loads(out)
    assert code == 0 and doc["vertical_fov_deg"] is None and round(doc["horizontal_fov_deg"], 2) == 49.61
    assert doc["readings"]["vertical"] == []


def test_out_writes_the_papers_fov_linear_camera(cli, tmp_path):
    out = tmp_path / "cam.json"
    code, stdout, err = cli(
        "calibrate",
        "markers",
        "--vertical",
        data_path(*TABLE2),
        "--horizontal",
        data_path(*TABLE3),
        "--out",
        out,
        "--size",
        "416x416",
        "--height-m",
        "1.2",
        "--json",
    )
    assert code == 0, err
    assert json.loads(stdout)["camera_file"] == str(out)
    camera = load_camera(out)
    assert isinstance(camera.model, FovLinear)
    assert camera.model.vertical_fov_deg == pytest.approx(53.0747, abs=1e-4)
    assert camera.model.horizontal_fov_deg == pytest.approx(49.6118, abs=1e-4)
    assert (camera.width, camera.height, camera.pose.height_m) == (416, 416, 1.2)
    # The paper (section 4.2): at 1.2 m this camera's blind area is "around 2.4 m".
    assert camera.blind_area_m() == pytest.approx(2.40, abs=0.01)


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--out", "x.json", "--height-m", "1.2"], "--size"),
        (["--out", "x.json", "--size", "416x416"], "--height-m"),
        (["--out", "x.json", "--size", "416x416", "--height-m", "-1"], "--height-m"),
        (["--out", "x.json", "--size", "41x", "--height-m", "1"], "--size"),
    ],
)
def test_out_needs_size_and_height(cli, tmp_path, monkeypatch, args, needle):
    monkeypatch.chdir(tmp_path)
    code, _, err = cli(
        "calibrate", "markers", "--vertical", data_path(*TABLE2), "--horizontal", data_path(*TABLE3), *args
    )
    assert code == 2 and needle in err and "Traceback" not in err
    assert not (tmp_path / "x.json").exists()


def test_out_needs_both_readings(cli, tmp_path):
    code, _, err = cli(
        "calibrate",
        "markers",
        "--vertical",
        data_path(*TABLE2),
        "--out",
        tmp_path / "x.json",
        "--size",
        "416x416",
        "--height-m",
        "1",
    )
    assert code == 2 and "horizontal" in err


V_HEAD = "camera_height_m,blind_area_m\n"
H_HEAD = "camera_height_m,ground_distance_m,marker_span_m\n"


@pytest.mark.parametrize(
    ("flag", "text", "needle"),
    [
        (
            "--vertical",
            "camera_height_m,blind\n1,2\n",
            "missing column 'blind_area_m' (columns found: camera_height_m, blind)",
        ),
        ("--vertical", V_HEAD + "1,abc\n", "v.csv:2: column 'blind_area_m': 'abc' is not a number"),
        ("--vertical", "", "empty file"),
        ("--vertical", V_HEAD + "1,2\n-1,2\n", "v.csv:3: camera_height_m must be positive"),
        ("--vertical", V_HEAD + "1,0\n", "v.csv:2: blind_area_m must be positive"),
        ("--horizontal", "camera_height_m,ground_distance_m\n1,2\n", "missing column 'marker_span_m'"),
        ("--horizontal", H_HEAD + "1,2,x\n", "v.csv:2: column 'marker_span_m'"),
        ("--horizontal", H_HEAD + "1,-2,1\n", "ground_distance_m must be non-negative"),
        # a row with more cells than the header: refused as eval table does
        ("--vertical", V_HEAD + "1.0,2.0,9\n", "v.csv:2: expected 2 cells like the header"),
        ("--horizontal", H_HEAD + "1,2,3\n1,2\n", "v.csv:3: expected 3 cells like the header"),
    ],
)
def test_malformed_csv_exit_2_one_line(cli, tmp_path, flag, text, needle):
    path = tmp_path / "v.csv"
    path.write_text(text)
    code, _, err = cli("calibrate", "markers", flag, path)
    assert code == 2
    assert needle in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("pitch", ["nan", "inf", "-100", "91"])
def test_readings_pitch_must_be_a_finite_angle(cli, tmp_path, pitch):
    path = tmp_path / "v.csv"
    path.write_text(V_HEAD + "1.0,2.0\n")
    code, out, err = cli("calibrate", "markers", "--vertical", path, "--readings-pitch-deg", pitch)
    assert code == 2 and out == ""
    assert err.startswith("camrange: error: --readings-pitch-deg must be a finite angle within +-90")
    assert len(err.splitlines()) == 1
    with pytest.raises(CamrangeError, match="readings_pitch_deg"):
        calibrate_markers(path, readings_pitch_deg=float(pitch))


def test_a_pitch_giving_no_fov_below_180_is_refused(cli, tmp_path):
    path = tmp_path / "v.csv"
    path.write_text(V_HEAD + "1.0,2.0\n")  # beta 63.4 deg: a pitch of -80 would give 2 * 106.6 deg
    code, _, err = cli("calibrate", "markers", "--vertical", path, "--readings-pitch-deg", "-80")
    assert code == 2 and "v.csv:2: blind area and pitch give no vertical FOV in (0, 180)" in err


def test_missing_file_and_no_input(cli, tmp_path):
    code, _, err = cli("calibrate", "markers", "--vertical", tmp_path / "nope.csv")
    assert code == 2 and "nope.csv" in err and "Traceback" not in err
    code, _, err = cli("calibrate", "markers")
    assert code == 2 and "vertical" in err


# -- the formulas ----------------------------------------------------------------------


def test_closed_forms():
    # b = h: beta = 45 deg, alpha = 45 deg, FOV 90 deg; eq. 8 with a 10 deg pitch: 2*(90-45-10) = 70.
    assert float(vertical_fov_from_blind_area_deg(1.0, 1.0)) == pytest.approx(90.0)
    assert float(vertical_fov_from_blind_area_deg(1.0, 1.0, pitch_deg=10.0)) == pytest.approx(70.0)
    # w/2 = d' : gamma = 45 deg
    assert float(horizontal_fov_from_markers_deg(3.0, 4.0, 10.0)) == pytest.approx(90.0)
    # vectorised over any shape
    fov = vertical_fov_from_blind_area_deg(np.ones((2, 3)), np.full((2, 3), math.sqrt(3.0)))
    assert fov.shape == (2, 3) and np.allclose(fov, 60.0)


@pytest.mark.parametrize(
    ("fn", "args", "name"),
    [
        (vertical_fov_from_blind_area_deg, (0.0, 1.0), "camera_height_m"),
        (vertical_fov_from_blind_area_deg, (1.0, np.nan), "blind_area_m"),
        (horizontal_fov_from_markers_deg, (1.0, 1.0, 0.0), "marker_span_m"),
        (horizontal_fov_from_markers_deg, (np.inf, 1.0, 1.0), "camera_height_m"),
        (vertical_readings, (np.array([]), np.array([])), "N >= 1"),
        (horizontal_readings, (np.ones(2), np.ones(3), np.ones(2)), "one length"),
    ],
)
def test_invalid_values_raise_naming_the_parameter(fn, args, name):
    with pytest.raises(ValueError, match=name):
        fn(*args)


heights = st.floats(0.3, 3.0)


@settings(max_examples=60, deadline=None)
@given(h=heights, vfov=st.floats(10.0, 150.0), n=st.integers(50, 2000))
def test_vertical_round_trip_through_the_fov_linear_camera(h, vfov, n):
    """A FovLinear camera's own blind area, fed back as a reading, gives its FOV back."""
    camera = Camera(FovLinear(60.0, vfov, 640, n), Pose(h))
    b = camera.blind_area_m()
    assert float(vertical_fov_from_blind_area_deg(h, b)) == pytest.approx(vfov, abs=1e-9)


@settings(max_examples=60, deadline=None)
@given(h=heights, d=st.floats(0.2, 10.0), hfov=st.floats(10.0, 150.0), m=st.integers(50, 2000))
def test_horizontal_round_trip_through_the_fov_linear_camera(h, d, hfov, m):
    """Markers where a camera pitched at the marker line sees its edge columns give its FOV back."""
    pitch = math.degrees(math.atan2(h, d))
    camera = Camera(FovLinear(hfov, 40.0, m, 481), Pose(h, pitch_deg=pitch))
    right = camera.ground_point(np.array([m - 1.0, camera.model.cy]))
    left = camera.ground_point(np.array([0.0, camera.model.cy]))
    assert right[1] == pytest.approx(d, rel=1e-9) and left[1] == pytest.approx(d, rel=1e-9)
    span = right[0] - left[0]
    assert float(horizontal_fov_from_markers_deg(h, d, span)) == pytest.approx(hfov, abs=1e-9)


def test_api_reads_files_and_names_lines(tmp_path):
    path = tmp_path / "v.csv"
    path.write_text("reading,camera_height_m,blind_area_m\na,1.0,1.0\nb,2.0,2.0\n")
    result = calibrate_markers(vertical=path, readings_pitch_deg=10.0)
    assert result.vertical_fov_deg == pytest.approx(70.0)
    assert math.isnan(result.horizontal_fov_deg)
    assert result.vertical is not None and result.vertical.lines.tolist() == [2, 3]
    path.write_text("camera_height_m,blind_area_m\n1.0,0.1\n1.0,1.0\n")  # beta 5.7 and 45 deg
    with pytest.raises(CamrangeError, match=r"v.csv:3: .*no vertical FOV"):
        calibrate_markers(vertical=path, readings_pitch_deg=50.0)
