"""``camrange layout`` through the CLI: JSON keys, the boundary sources, bad input (exit 2, one line)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from camrange.camera import Camera, Equirectangular, Pose
from camrange.errors import CamrangeError
from camrange.omni.boundaries import boundaries_from_mask
from camrange.omni.layout import estimate_layout
from camrange.semantic import LABEL_IDS
from camrange.synth import Corridor, render
from tests.conftest import data_path

KEYS = {"width_m", "height_m", "length_m", "wall_distances_m", "camera_ceiling_m", "confidence"}


@pytest.fixture(scope="module")
def zone2(tmp_path_factory):
    """Zone 2 of the paper (2.0 m wide, 2.7 m high; Table 4), camera 1.6 m up, as PNG files."""
    folder = tmp_path_factory.mktemp("zone2")
    rend = render(
        Corridor(2.0, 2.7, 20.0), Camera(Equirectangular(1024, 512), Pose(1.6)), position_m=(0.3, 2.0)
    )
    cv2.imwrite(str(folder / "pano.png"), rend.image)
    cv2.imwrite(str(folder / "labels.png"), rend.labels)
    return folder


def test_mask_json(cli, zone2, tmp_path):
    pic = tmp_path / "pic.png"
    code, out, err = cli(
        "layout",
        zone2 / "pano.png",
        "--camera-height-m",
        "1.6",
        "--mask",
        zone2 / "labels.png",
        "--picture",
        pic,
        "--json",
    )
    assert code == 0, err
    doc = json.loads(out)
    assert KEYS <= set(doc) and doc["source"] == "mask"
    assert doc["width_m"] == pytest.approx(2.0, rel=0.01) and doc["height_m"] == pytest.approx(2.7, rel=0.01)
    assert doc["camera_ceiling_m"] == pytest.approx(1.1, rel=0.01)
    # camera 0.3 m right of the axis: 0.7 m to the right wall, 1.3 m to the left one
    assert sorted(doc["wall_distances_m"])[:2] == pytest.approx([0.7, 1.3], rel=0.01)
    picture = cv2.imread(str(pic))
    assert picture is not None and picture.shape == (512, 1024, 3)


def test_auto_is_the_default_and_text_output(cli, zone2):
    code, out, err = cli("layout", zone2 / "pano.png", "--camera-height-m", "1.6")
    assert code == 0, err
    assert out.startswith("width 2.0") and "confidence" in out


def test_room_height_instead_of_camera_height(cli, zone2):
    code, out, err = cli(
        "layout", zone2 / "pano.png", "--room-height-m", "2.7", "--mask", zone2 / "labels.png", "--json"
    )
    assert code == 0, err
    assert json.loads(out)["camera_height_m"] == pytest.approx(1.6, rel=0.01)


def test_corners_json_values(cli):
    pano = data_path("pano", "layoutmp3d_example", "example.jpg")
    ann = data_path("pano", "layoutmp3d_example", "example.json")
    code, out, err = cli("layout", pano, "--camera-height-m", "2.8", "--corners", ann, "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["height_m"] == pytest.approx(4.88, rel=0.01) and doc["camera_ceiling_m"] == pytest.approx(
        2.08, rel=0.01
    )
    assert len(doc["wall_distances_m"]) == 8


def one_line_error(err: str, *words: str) -> bool:
    lines = err.strip().splitlines()
    return len(lines) == 1 and all(w in lines[0] for w in words)


def test_bad_input_exits_2_with_one_line(cli, zone2, tmp_path):
    square = tmp_path / "square.png"
    cv2.imwrite(str(square), np.zeros((64, 64, 3), np.uint8))
    small_mask = tmp_path / "small.png"
    cv2.imwrite(str(small_mask), np.zeros((256, 512), np.uint8))
    blank = tmp_path / "blank.png"
    cv2.imwrite(str(blank), np.full((256, 512, 3), 120, np.uint8))
    cases = [
        (("layout", square, "--camera-height-m", "1.6"), ("2:1",)),
        (
            ("layout", zone2 / "pano.png", "--camera-height-m", "1.6", "--mask", small_mask),
            ("512x256", "1024x512"),
        ),
        (
            ("layout", zone2 / "pano.png", "--camera-height-m", "nan", "--mask", zone2 / "labels.png"),
            ("--camera-height-m must be a positive number",),
        ),
        # checked before the panorama is searched (a blank one has no boundary to find)
        (("layout", blank, "--camera-height-m", "-1"), ("--camera-height-m must be a positive number",)),
        (("layout", blank, "--room-height-m", "0"), ("--room-height-m must be a positive number",)),
        (("layout", zone2 / "pano.png"), ("--camera-height-m",)),
        (("layout", zone2 / "pano.png", "--camera-height-m", "1.6", "--room-height-m", "2.7"), ("not both",)),
        (
            (
                "layout",
                zone2 / "pano.png",
                "--camera-height-m",
                "1.6",
                "--auto",
                "--mask",
                zone2 / "labels.png",
            ),
            ("one boundary source",),
        ),
        (("layout", tmp_path / "missing.png", "--camera-height-m", "1.6"), ("cannot read",)),
        (
            ("layout", zone2 / "pano.png", "--camera-height-m", "1.6", "--corners", tmp_path / "x.csv"),
            ("cannot read",),
        ),
    ]
    for args, words in cases:
        code, _, err = cli(*args)
        assert code == 2 and one_line_error(err, *words), (args, err)


def test_subprocess(zone2):
    out = subprocess.run(
        [
            str(Path(sys.executable).parent / "camrange"),
            "layout",
            str(zone2 / "pano.png"),
            "--camera-height-m",
            "1.6",
            "--mask",
            str(zone2 / "labels.png"),
            "--json",
        ],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["width_m"] == pytest.approx(2.0, rel=0.01)


def _layout_json(path: Path, xyz: list[list[float]]) -> Path:
    """A LayoutMP3D annotation with corners *xyz* (m, y up) and no walls (corners in file order)."""
    doc = {"cameraHeight": 1.6, "layoutHeight": 2.7, "layoutPoints": {"points": [{"xyz": p} for p in xyz]}}
    path.write_text(json.dumps(doc))
    return path


def test_picture_path_is_checked_before_the_fit(cli, zone2, tmp_path):
    folder = tmp_path / "pictures"
    folder.mkdir()
    base = ("layout", zone2 / "pano.png", "--camera-height-m", "1.5", "--mask", zone2 / "labels.png")
    for picture, words in (
        (tmp_path / "out.txt", ("--picture", "image type '.txt'")),
        (folder, ("is a folder",)),
    ):
        code, out, err = cli(*base, "--picture", picture)  # was cv2.error "could not find a writer"
        assert code == 2 and out == "" and one_line_error(err, *words), err
    assert not (tmp_path / "out.txt").exists() and not any(folder.iterdir())
    code, _, err = cli(*base, "--picture", tmp_path / "new" / "pic.png")  # a new folder is made
    assert code == 0 and (tmp_path / "new" / "pic.png").exists(), err


def test_corner_files_that_are_not_utf8_text_or_csv(cli, zone2, tmp_path):
    for name in ("cor_bin.csv", "cor_bin.json"):
        (tmp_path / name).write_bytes(b"\xff\xfe\x00")  # was UnicodeDecodeError
        code, _, err = cli(
            "layout", zone2 / "pano.png", "--camera-height-m", "1.6", "--corners", tmp_path / name
        )
        assert code == 2 and one_line_error(err, name, "not a UTF-8 text file"), err
    huge = tmp_path / "huge.csv"
    huge.write_text("u,v,kind\n" + "1" * 200_000 + ",300,floor\n")  # past the csv module's field limit
    code, _, err = cli("layout", zone2 / "pano.png", "--camera-height-m", "1.6", "--corners", huge)
    assert code == 2 and one_line_error(err, "huge.csv:2", "not a valid CSV line"), err


def test_degenerate_corner_annotations(cli, zone2, tmp_path):
    cases = [
        # every corner at the camera: was a numpy "All-NaN slice" warning, then width 0.000 m, exit 0
        (_layout_json(tmp_path / "zero.json", [[0, 0, 0]] * 4), ("zero.json", "4 of the 4", "camera's own")),
        (
            _layout_json(tmp_path / "line.json", [[1, 0, 1], [2, 0, 2], [3, 0, 3]]),
            ("line.json", "no floor area"),
        ),
        (
            _layout_json(tmp_path / "nan.json", [[math.nan, 0, 1], [1, 0, 1], [1, 0, -1]]),
            ("nan.json", "finite"),
        ),
    ]
    above = tmp_path / "above.csv"
    above.write_text("u,v,kind\n10,0.6,floor\n400,0.6,floor\n600,0.6,floor\n")
    cases.append((above, ("above.csv", "below the horizon")))
    for path, words in cases:
        code, out, err = cli("layout", zone2 / "pano.png", "--camera-height-m", "1.6", "--corners", path)
        assert code == 2 and out == "" and one_line_error(err, *words), (path, err)
    square = _layout_json(tmp_path / "square.json", [[-1, 0, -1], [1, 0, -1], [1, 0, 1], [-1, 0, 1]])
    code, out, err = cli(
        "layout", zone2 / "pano.png", "--camera-height-m", "1.6", "--corners", square, "--json"
    )
    assert code == 0 and err == "", err
    assert json.loads(out)["width_m"] == pytest.approx(2.0) and json.loads(out)["height_m"] == pytest.approx(
        2.7
    )


def test_a_mask_of_other_values_than_label_ids_is_refused_as_svf_refuses_it(cli, zone2, tmp_path):
    labels = cv2.imread(str(zone2 / "labels.png"), cv2.IMREAD_UNCHANGED)
    odd = labels.copy()
    odd[240:260, 100:120] = 77  # not a label id: was read, the patch ignored, exit 0
    binary = np.where(labels == LABEL_IDS["ground"], 255, 0).astype(np.uint8)  # svf's kind, not layout's
    colour = cv2.merge([labels, labels, labels + 1])
    cases = [
        (odd, ("has values 2, 3, 4, 77", "expected label ids (0 void")),
        (binary, ("has values 0, 255",)),
        (colour, ("single-channel", "not colour")),
    ]
    for pixels, words in cases:
        mask = tmp_path / "odd.png"
        cv2.imwrite(str(mask), pixels)
        code, out, err = cli("layout", zone2 / "pano.png", "--camera-height-m", "1.6", "--mask", mask)
        assert code == 2 and out == "" and one_line_error(err, "mask", "odd.png", *words), err
    # the same check and message as camrange svf --mask, which also takes a binary mask
    cv2.imwrite(str(mask), odd)
    _, _, layout_err = cli("layout", zone2 / "pano.png", "--camera-height-m", "1.6", "--mask", mask)
    _, _, svf_err = cli("svf", "--mask", mask)
    assert svf_err.startswith(layout_err.rstrip("\n")) and "or a binary mask of 0 and 255" in svf_err


def test_a_mask_of_label_ids_without_a_floor_boundary_names_its_file(cli, zone2, tmp_path):
    mask = tmp_path / "sky.png"
    cv2.imwrite(str(mask), np.full((512, 1024), LABEL_IDS["sky"], np.uint8))
    code, out, err = cli("layout", zone2 / "pano.png", "--camera-height-m", "1.6", "--mask", mask)
    assert code == 2 and out == "" and one_line_error(err, "mask", "sky.png", "no floor-wall boundary"), err


def test_room_height_without_ceiling_points_names_the_flags(cli, zone2, tmp_path):
    labels = cv2.imread(str(zone2 / "labels.png"), cv2.IMREAD_UNCHANGED)
    labels[labels == LABEL_IDS["ceiling"]] = LABEL_IDS["void"]
    mask = tmp_path / "noceil.png"
    cv2.imwrite(str(mask), labels)
    code, out, err = cli("layout", zone2 / "pano.png", "--room-height-m", "2.7", "--mask", mask)
    assert code == 2 and out == "", err
    # was "room_height_m needs ...": the API's argument, not the flag
    words = ("noceil.png", "--room-height-m needs ceiling-wall boundary points", "give --camera-height-m")
    assert one_line_error(err, *words) and "room_height_m" not in err, err
    # the API names its own arguments
    with pytest.raises(CamrangeError, match=r"room_height_m needs .*; give camera_height_m instead"):
        estimate_layout(boundaries_from_mask(labels), room_height_m=2.7)


def test_no_boundary_found_by_auto_names_the_panorama(cli, tmp_path):
    blank = tmp_path / "blank.png"
    cv2.imwrite(str(blank), np.full((256, 512, 3), 120, np.uint8))  # no edge to find
    for auto in ((), ("--auto",)):
        code, out, err = cli("layout", blank, "--camera-height-m", "1.6", *auto)
        # was "no floor-wall boundary found in the panorama", without the file
        words = ("blank.png: no floor-wall boundary found", "--mask or --corners")
        assert code == 2 and out == "" and one_line_error(err, *words), err


def _with_orientation(path: Path, bgr: np.ndarray, orientation: int) -> Path:
    """Write *bgr* as stored pixels with an EXIF Orientation tag (274), by Pillow, not OpenCV."""
    image = pytest.importorskip("PIL.Image")
    exif = image.Exif()
    exif[0x0112] = orientation  # EXIF 2.32, tag 274: 3 = turn 180 deg to view, 6 = 90 deg clockwise
    image.fromarray(np.ascontiguousarray(bgr[..., ::-1])).save(path, quality=95, exif=exif.tobytes())
    return path


def _upright_size(path: Path) -> tuple[int, int]:
    return cv2.imread(str(path)).shape[:2]  # OpenCV's colour read turns it upright, as layout reads it


def test_a_mask_of_a_sideways_stored_panorama_is_turned_with_it(cli, zone2, tmp_path):
    pano, labels = cv2.imread(str(zone2 / "pano.png")), cv2.imread(str(zone2 / "labels.png"), -1)
    turned = _with_orientation(tmp_path / "turned.jpg", np.rot90(pano, 1), 6)  # stored 512x1024
    if _upright_size(turned) != (512, 1024):
        pytest.skip("this OpenCV does not turn photos by their EXIF orientation")
    stored = tmp_path / "stored_labels.png"
    cv2.imwrite(str(stored), np.rot90(labels, 1))  # labels of the pixels as stored: their size tells
    code, out, err = cli("layout", turned, "--camera-height-m", "1.6", "--mask", stored, "--json")
    # was "mask ... is 512x1024 but the panorama is 1024x512", exit 2
    assert code == 0, err
    words = ("camrange: warning: mask", "stored_labels.png is 512x1024", "as stored", "EXIF orientation 6")
    assert err.count("\n") == 1 and all(w in err for w in words), err
    doc = json.loads(out)  # Table 4's zone 2: 2.0 m wide, 2.7 m high
    assert doc["width_m"] == pytest.approx(2.0, rel=0.01) and doc["height_m"] == pytest.approx(2.7, rel=0.01)
    assert sorted(doc["wall_distances_m"])[:2] == pytest.approx([0.7, 1.3], rel=0.01)
    # a mask of the upright size labels the panorama as shown: no doubt, no warning
    code, out, err = cli(
        "layout", turned, "--camera-height-m", "1.6", "--mask", zone2 / "labels.png", "--json"
    )
    assert code == 0 and err == "" and json.loads(out)["width_m"] == pytest.approx(2.0, rel=0.01), err
    # a panorama 2:1 only as stored says so
    wrong = _with_orientation(tmp_path / "wrong.jpg", pano, 6)
    code, out, err = cli("layout", wrong, "--camera-height-m", "1.6")
    words = ("wrong.jpg is 512x1024", "EXIF orientation 6; stored 1024x512", "not a 2:1")
    assert code == 2 and out == "" and one_line_error(err, *words), err


def test_a_mask_of_an_upside_down_stored_panorama_is_taken_as_shown_with_a_warning(cli, zone2, tmp_path):
    pano = cv2.imread(str(zone2 / "pano.png"))
    flipped = _with_orientation(tmp_path / "flipped.jpg", pano[::-1, ::-1], 3)  # stored turned 180 deg
    if np.abs(cv2.imread(str(flipped)).astype(int) - pano).mean() > 5:  # JPEG's error is ~1 grey level
        pytest.skip("this OpenCV does not turn photos by their EXIF orientation")
    # the mask's size fits both the stored and the upright pixels: read as of the upright ones, said once
    code, out, err = cli(
        "layout", flipped, "--camera-height-m", "1.6", "--mask", zone2 / "labels.png", "--json"
    )
    assert code == 0, err
    words = ("camrange: warning: panorama", "flipped.jpg is stored upside down", "EXIF orientation 3")
    assert err.count("\n") == 1 and all(w in err for w in words) and "labels.png" in err, err  # was silent
    assert json.loads(out)["width_m"] == pytest.approx(2.0, rel=0.01)
    code, out, err = cli(
        "layout", zone2 / "pano.png", "--camera-height-m", "1.6", "--mask", zone2 / "labels.png"
    )
    assert code == 0 and err == "", err  # no EXIF orientation: no warning
