"""``eval kitti --calib FILE``: one option file, checked once up front (no shared data needed)."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

P2 = "P2: 721.5 0 609.6 44.9 0 721.5 172.9 0.2 0 0 1 0.003\n"
CAR = "Car 0.00 0 -1.57 599.4 156.4 629.8 189.3 2.2 1.6 3.9 1.5 1.6 30.0 -1.56\n"


@pytest.fixture
def kitti(tmp_path):
    """A one-frame KITTI object folder without calib/."""
    root = tmp_path / "object"
    (root / "label_2").mkdir(parents=True)
    (root / "image_2").mkdir()
    (root / "label_2" / "000000.txt").write_text(CAR)
    cv2.imwrite(str(root / "image_2" / "000000.png"), np.zeros((375, 1242, 3), np.uint8))
    return root


def test_a_good_calib_serves_every_frame(cli, kitti, tmp_path):
    calib = tmp_path / "calib.txt"
    calib.write_text(P2)
    code, out, err = cli("eval", "kitti", kitti, "--calib", calib, "--json")
    assert code == 0, err
    assert json.loads(out)["n"] == 1


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("P2: 1 2 3\n", "P2 must have 12 values, got 3"),
        ("P0: 1 0 0 0 0 1 0 0 0 0 1 0\n", "no P2 line"),
    ],
)
def test_a_bad_calib_is_one_line_exit_2(cli, kitti, tmp_path, text, message):
    calib = tmp_path / "calib.txt"
    if text is not None:
        calib.write_text(text)
    code, out, err = cli("eval", "kitti", kitti, "--calib", calib)
    assert code == 2 and out == ""  # not every frame skipped and exit 1
    assert err == f"camrange: error: --calib {calib}: {message}\n"


@pytest.mark.parametrize(
    ("make", "reason"),
    [
        (lambda path: None, "no such file"),  # was "--calib F: no such calib file"
        (
            lambda path: path.mkdir(),
            "a folder, not a file",
        ),  # was "... F: is a folder, not a KITTI calib file"
        (lambda path: path.symlink_to(path.parent / "nowhere"), "no such file"),
    ],
    ids=["missing", "folder", "dangling-link"],
)
def test_a_calib_that_cannot_be_read_is_said_as_from_kitti_says_it(cli, kitti, tmp_path, make, reason):
    """As every input that cannot be read is said (``cannot read camera file F: no such file``)."""
    calib = tmp_path / "calib.txt"
    make(calib)
    said = f"camrange: error: cannot read KITTI calib {calib}: {reason}\n"
    code, out, err = cli("eval", "kitti", kitti, "--calib", calib)
    assert (code, out, err) == (2, "", said)
    code, out, err = cli("camera", "from-kitti", calib, "--size", "1242x375", "--height-m", "1.65")
    assert (code, out, err) == (2, "", said)


def test_a_calib_without_read_permission_is_said_as_from_kitti_says_it(cli, kitti, tmp_path, monkeypatch):
    from tests.denied import deny_reading

    calib = tmp_path / "calib.txt"
    calib.write_text(P2)
    deny_reading(monkeypatch, calib)
    said = f"camrange: error: cannot read KITTI calib {calib}: Permission denied\n"  # was "--calib F: cannot
    code, out, err = cli("eval", "kitti", kitti, "--calib", calib)  # read the KITTI calib: Permission denied"
    assert (code, out, err) == (2, "", said)
    code, out, err = cli("camera", "from-kitti", calib, "--size", "1242x375", "--height-m", "1.65")
    assert (code, out, err) == (2, "", said)


def test_without_calib_the_skip_reason_suggests_the_option(cli, kitti):
    code, out, _ = cli("eval", "kitti", kitti, "--json")
    assert code == 1
    (skipped,) = json.loads(out)["skipped"]
    assert skipped["reason"].endswith("(pass --calib FILE to use one P2 for all frames)")


def test_an_object_around_the_camera_skips_its_frame(cli, kitti, tmp_path):
    calib = tmp_path / "calib.txt"
    calib.write_text(P2)
    # a 3D box centred on camera 2 (x = -0.06 m): a true distance of 0, impossible to score
    (kitti / "label_2" / "000000.txt").write_text(CAR.replace("1.5 1.6 30.0", "-0.06 1.6 0.0"))
    code, out, err = cli("eval", "kitti", kitti, "--calib", calib, "--json")
    assert code == 1, err
    (skipped,) = json.loads(out)["skipped"]
    assert (
        "object 0 (Car) of frame 000000" in skipped["reason"] and "true distance of 0 m" in skipped["reason"]
    )
