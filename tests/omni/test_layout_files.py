"""``camrange layout --corners``: the lines of a u,v,kind CSV and numbers of thousands of digits in a JSON.

The CSV is numbered as an editor shows it and skips blank lines as
:func:`camrange.tables.read_columns` and the vsvf paper tables do; a JSON
integer beyond a float's range is named by its field as the camera-file
reader names it.
"""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import pytest

from camrange.camera import Camera, Equirectangular, Pose
from camrange.errors import CamrangeError
from camrange.omni.boundaries import boundaries_from_mask
from camrange.omni.layout_io import read_boundary_csv
from camrange.synth import Corridor, render


@pytest.fixture(scope="module")
def zone2(tmp_path_factory):
    """Zone 2 of the vsvf paper (2.0 m wide, 2.7 m high; Table 4), camera 1.6 m up, and its boundary CSV."""
    folder = tmp_path_factory.mktemp("zone2")
    rend = render(
        Corridor(2.0, 2.7, 20.0), Camera(Equirectangular(1024, 512), Pose(1.6)), position_m=(0.3, 2.0)
    )
    cv2.imwrite(str(folder / "pano.png"), rend.image)
    b = boundaries_from_mask(rend.labels)
    rows = [f"{u:.3f},{v:.3f},floor" for u, v in b.floor_uv] + [
        f"{u:.3f},{v:.3f},ceiling" for u, v in b.ceiling_uv
    ]
    (folder / "plain.csv").write_text("u,v,kind\n" + "\n".join(rows) + "\n")
    return folder


def _one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return lines[0]


def test_blank_and_space_only_lines_are_skipped_and_a_blank_first_line_keeps_the_header(cli, zone2, tmp_path):
    """A blank first line lost the header ("need a header"); a line of spaces was "kind ... got None"."""
    base = ("layout", zone2 / "pano.png", "--camera-height-m", "1.6", "--json")
    code, out, err = cli(*base, "--corners", zone2 / "plain.csv")
    assert code == 0, err
    expected = json.loads(out)
    assert expected["width_m"] == pytest.approx(2.0, rel=0.05)  # the rendered corridor is 2.0 m wide
    header, *rows = (zone2 / "plain.csv").read_text().splitlines()
    spaced = tmp_path / "spaced.csv"
    spaced.write_text("\n   \n" + header + "\n\n" + "\n  \t \n".join(rows) + "\n \n")
    code, out, err = cli(*base, "--corners", spaced)
    assert code == 0 and err == "", err
    assert json.loads(out) == expected


@pytest.mark.parametrize(
    ("text", "where", "words"),
    [
        # line 4 holds spaces only: skipped, the bad v is on line 5 as an editor shows it (was ":3: kind")
        ("u,v,kind\n\n10,400,floor\n   \n20,abc,floor\n", "bad.csv:5:", "u and v must be numbers"),
        ("\nu,v,kind\n10,400,ceiling\nx,1,floor\n", "bad.csv:4:", "u and v must be numbers"),
        ("u,v,kind\n \n\n10,400,wall\n", "bad.csv:4:", "kind must be floor or ceiling, got 'wall'"),
        ("\n\nu,v,kind\n10,900,floor\n", "bad.csv:4:", "outside the 1024x512 panorama"),
        ("  \n\n", "bad.csv:", "need a header with columns u,v,kind"),
        ("\nu,v\n10,400\n", "bad.csv:", "need a header with columns u,v,kind"),
    ],
)
def test_errors_name_the_line_as_an_editor_numbers_it(cli, zone2, tmp_path, text, where, words):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    code, out, err = cli("layout", zone2 / "pano.png", "--camera-height-m", "1.6", "--corners", path)
    line = _one_line(err)
    assert code == 2 and out == "" and where in line and words in line, err
    with pytest.raises(CamrangeError, match=words):
        read_boundary_csv(path, 1024, 512)


def test_the_line_of_a_row_after_blank_lines_in_the_api(tmp_path):
    path = tmp_path / "c.csv"
    path.write_text("\n   \nu,v,kind\n10,400,floor\n\n \n20,300,sideways\n")  # the bad row: line 7
    with pytest.raises(CamrangeError, match=r"c\.csv:7: kind must be floor or ceiling, got 'sideways'"):
        read_boundary_csv(path, 1024, 512)


def test_a_header_written_with_spaces_is_read(tmp_path):
    """``u, v, kind`` was "need a header with columns u,v,kind"; eval table's reader strips names."""
    spaced, plain = tmp_path / "spaced.csv", tmp_path / "plain.csv"
    spaced.write_text("u, v , kind\n10, 400, floor\n20,100, ceiling\n")
    plain.write_text("u,v,kind\n10,400,floor\n20,100,ceiling\n")
    a, b = read_boundary_csv(spaced, 1024, 512), read_boundary_csv(plain, 1024, 512)
    assert a.floor_uv.tolist() == b.floor_uv.tolist() == [[10.0, 400.0]]
    assert a.ceiling_uv.tolist() == b.ceiling_uv.tolist() == [[20.0, 100.0]]


def _layout_json(path: Path, height: str, index: str = "0") -> Path:
    """A square room annotation (LayoutMP3D keys) with cameraHeight and one pointsIdx as given text."""
    points = [{"xyz": p} for p in ([-1, 0, -1], [1, 0, -1], [1, 0, 1], [-1, 0, 1])]
    walls = [{"pointsIdx": [i, (i + 1) % 4]} for i in range(4)]
    doc = json.dumps({"cameraHeight": 0, "layoutHeight": 2.7, "layoutPoints": {"points": points}})
    doc = doc.replace('"cameraHeight": 0', f'"cameraHeight": {height}')
    walls_text = json.dumps(walls).replace('"pointsIdx": [0,', f'"pointsIdx": [{index},', 1)
    path.write_text(doc[:-1] + ', "layoutWalls": {"walls": ' + walls_text + "}}")
    return path


@pytest.mark.parametrize(
    ("height", "index", "words"),
    [
        # past Python's 4300-digit limit: a traceback advising sys.set_int_max_str_digits()
        ("1" + "0" * 5000, "0", "cameraHeight is out of range, got '1000000000000000'... (5001 characters)"),
        # beyond a float (1.8e308): an OverflowError traceback in float()
        ("9" * 400, "0", "cameraHeight is out of range, got '9999999999999999'... (400 characters)"),
        (
            "1.6",
            "-" + "9" * 4500,
            "layoutWalls.walls[0].pointsIdx[0] is out of range, got '-999999999999999'... (4501 characters)",
        ),
    ],
)
def test_a_json_number_of_thousands_of_digits_names_its_field(cli, zone2, tmp_path, height, index, words):
    path = _layout_json(tmp_path / "room.json", height, index)
    code, out, err = cli("layout", zone2 / "pano.png", "--camera-height-m", "1.6", "--corners", path)
    line = _one_line(err)
    assert code == 2 and out == "" and "room.json: " in line and words in line, err
    assert "set_int_max_str_digits" not in err


def test_the_square_room_annotation_of_those_tests_is_read(cli, zone2, tmp_path):
    """The same document with ordinary numbers is a 2 m square room (its corners at +-1 m)."""
    path = _layout_json(tmp_path / "room.json", "1.6")
    code, out, err = cli(
        "layout", zone2 / "pano.png", "--camera-height-m", "1.6", "--corners", path, "--json"
    )
    assert code == 0, err
    assert json.loads(out)["width_m"] == pytest.approx(2.0)


@pytest.mark.parametrize("cell", ["1_0", "\u0661\u0660", "\uff11\uff10"])
def test_a_pixel_that_is_no_ascii_number_is_refused(tmp_path, cell):
    """float() read "1_0" as 10 and Arabic-Indic or full-width digits as numbers (sweep 12)."""
    path = tmp_path / "c.csv"
    path.write_text(f"u,v,kind\n{cell},400,floor\n", encoding="utf-8")
    with pytest.raises(CamrangeError, match=r"c\.csv:2: u and v must be numbers"):
        read_boundary_csv(path, 1024, 512)


@pytest.mark.parametrize(
    ("row", "words"),
    [
        # an extra cell was ignored; an open quote took the rest of the file
        ("10,400,floor,x", r"c\.csv:2: expected 3 cells like the header \(u, v, kind\), got 4"),
        ("10,400", r"c\.csv:2: expected 3 cells like the header \(u, v, kind\), got 2"),
        ('10,"400', r"c\.csv:2: a quote \(\"\) opens a cell that does not end on its line"),
    ],
)
def test_a_row_of_another_length_is_refused_as_vsvf_tables_refuse_it(tmp_path, row, words):
    path = tmp_path / "c.csv"
    path.write_text(f"u,v,kind\n{row}\n20,300,floor\n", encoding="utf-8")
    with pytest.raises(CamrangeError, match=words):
        read_boundary_csv(path, 1024, 512)
