"""Focal length from an object of known height, f = h_px * D / H (navigation-aid paper, eq. 13)."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from camrange.calibrate import calibrate_focal, focal_calibration, focal_length_px
from camrange.camera import Camera, Pinhole, Pose, load_camera
from tests.conftest import data_path

TABLES_4_5 = ("paper", "nfd_table4_5_focal_length.csv")


def test_paper_tables_4_5_through_the_cli(cli):
    path = data_path(*TABLES_4_5)
    code, out, err = cli("calibrate", "focal", path, "--object-height-m", "0.86", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert round(doc["focal_length_px"], 2) == 424.52  # "a mean camera's focal length of 424.52"
    with open(path, newline="") as f:
        table = list(csv.DictReader(f))
    assert len(doc["readings"]) == len(table) == 18
    for ours, theirs in zip(doc["readings"], table, strict=True):
        # per-reading focal length as printed in Tables 4 and 5 (2 decimals)
        assert ours["focal_length_px"] == pytest.approx(float(theirs["focal_length_px"]), abs=0.01), theirs
        assert ours["distance_m"] == float(theirs["distance_m"])


def test_text_output(cli):
    code, out, _ = cli("calibrate", "focal", data_path(*TABLES_4_5), "--object-height-m", "0.86")
    assert code == 0
    assert out.strip().splitlines()[-1].startswith("focal_length_px 424.52")


def test_out_writes_a_centred_pinhole(cli, tmp_path):
    out = tmp_path / "cam.json"
    code, _, err = cli(
        "calibrate",
        "focal",
        data_path(*TABLES_4_5),
        "--object-height-m",
        "0.86",
        "--out",
        out,
        "--size",
        "416x416",
        "--height-m",
        "1.2",
        "--pitch-deg",
        "5",
    )
    assert code == 0, err
    camera = load_camera(out)
    assert isinstance(camera.model, Pinhole)
    assert camera.model.fx == camera.model.fy == pytest.approx(424.5155, abs=1e-4)
    assert (camera.model.cx, camera.model.cy) == (207.5, 207.5)
    assert camera.pose.pitch_deg == 5.0


@settings(max_examples=50, deadline=None)
@given(f=st.floats(100.0, 5000.0), height_m=st.floats(0.1, 5.0), distance_m=st.floats(1.0, 100.0))
def test_inverse_of_the_pinhole_projection(f, height_m, distance_m):
    """An upright object of height H at distance D, centred, is f*H/D px tall in a pinhole image."""
    camera = Camera(Pinhole(f, f, 500.0, 500.0, 1001, 1001), Pose(1.0))
    top, bottom = camera.model.project(
        np.array([[0.0, -height_m / 2, distance_m], [0.0, height_m / 2, distance_m]])
    )
    h_px = bottom[1] - top[1]
    assert float(focal_length_px(h_px, distance_m, height_m)) == pytest.approx(f, rel=1e-9)


def test_api_shapes_and_spread():
    result = focal_calibration([2.0, 4.0], [100.0, 50.0], 1.0)
    assert result.readings_focal_length_px.tolist() == [200.0, 200.0]
    assert result.focal_length_px == 200.0 and result.focal_length_sd_px == 0.0
    single = focal_calibration([2.0], [100.0], 1.0)
    assert np.isnan(single.focal_length_sd_px) and single.to_dict()["focal_length_sd_px"] != 0.0
    assert focal_length_px(np.ones((2, 3)), 2.0, 0.5).shape == (2, 3)


@pytest.mark.parametrize(
    ("args", "name"),
    [
        ((0.0, 1.0, 1.0), "object_height_px"),
        ((1.0, -1.0, 1.0), "distance_m"),
        ((1.0, 1.0, 0.0), "object_height_m"),
        ((np.nan, 1.0, 1.0), "object_height_px"),
    ],
)
def test_invalid_values(args, name):
    with pytest.raises(ValueError, match=name):
        focal_length_px(*args)


@pytest.mark.parametrize(
    ("text", "height", "needle"),
    [
        (
            "distance_m,height_px\n3,120\n",
            "0.86",
            "missing column 'object_height_px' (columns found: distance_m, height_px)",
        ),
        (
            "distance_m,object_height_px\n3,12o\n",
            "0.86",
            "s.csv:2: column 'object_height_px': '12o' is not a number",
        ),
        ("", "0.86", "empty file"),
        ("distance_m,object_height_px\n", "0.86", "no data rows"),
        ("distance_m,object_height_px\n3,120\n-3,120\n", "0.86", "s.csv:3: distance_m must be positive"),
        ("distance_m,object_height_px\n3,120\n", "0", "--object-height-m must be a positive"),
        ("distance_m,object_height_px\n3,120\n", "inf", "--object-height-m must be a positive, finite"),
        ("distance_m,object_height_px\n3,120\n", "nan", "--object-height-m must be a positive, finite"),
        # a row with more cells than the header: refused as eval table does
        ("distance_m,object_height_px\n1.0,2.0,9\n", "0.86", "s.csv:2: expected 2 cells like the header"),
    ],
)
def test_bad_input_exit_2_one_line(cli, tmp_path, text, height, needle):
    path = tmp_path / "s.csv"
    path.write_text(text)
    code, _, err = cli("calibrate", "focal", path, "--object-height-m", height)
    assert code == 2
    assert needle in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_missing_file(cli, tmp_path):
    code, _, err = cli("calibrate", "focal", tmp_path / "none.csv", "--object-height-m", "1")
    assert code == 2 and "none.csv" in err


def test_api_reads_the_paper_table():
    result = calibrate_focal(data_path(*TABLES_4_5), 0.86)
    assert result.lines is not None and result.lines[0] == 2
    assert round(result.focal_length_px, 2) == 424.52
