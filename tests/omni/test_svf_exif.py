"""``camrange svf`` measures a photo's pixels as stored, and says when its EXIF orientation turns it
in a viewer: once per photo, once per orientation for a folder; a mask of the shown size is told."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from camrange.imagefiles import stored_orientation

Image = pytest.importorskip("PIL.Image")  # an EXIF writer that is not OpenCV


def _photo(path, orientation: int):
    """A 161x121 hemispherical photo, as stored: a bright sky over the upper-left part of its circle."""
    bgr = np.full((121, 161, 3), 30, np.uint8)
    cv2.circle(bgr, (80, 60), 58, (90, 90, 90), -1)
    cv2.ellipse(bgr, (80, 60), (58, 58), 0, 180, 300, (255, 240, 230), -1)  # sky: no symmetry
    exif = Image.Exif()
    exif[0x0112] = orientation  # EXIF 2.32, tag 274: 6 = turn 90 deg clockwise to view
    Image.fromarray(np.ascontiguousarray(bgr[..., ::-1])).save(path, quality=95, exif=exif.tobytes())
    return path


def test_the_orientation_is_read_without_decoding(tmp_path):
    for orientation in (1, 3, 6, 8):
        data = np.fromfile(_photo(tmp_path / f"o{orientation}.jpg", orientation), np.uint8)
        assert stored_orientation(data) == orientation


def test_a_turned_photo_is_measured_as_stored_and_said(cli, tmp_path):
    plain = _photo(tmp_path / "plain.jpg", 1)
    turned = _photo(tmp_path / "turned.jpg", 6)
    code, out_plain, err = cli("svf", plain, "--json", "--circle", "80", "60", "58")
    assert code == 0 and err == ""
    code, out, err = cli("svf", turned, "--json", "--circle", "80", "60", "58")
    assert code == 0
    assert err.splitlines() == [
        f"camrange: warning: photo {turned} has EXIF orientation 6: a viewer shows it turned, and svf "
        "reads its pixels as stored (the camera's frame): --circle, the mask and the azimuths are taken "
        "in that frame"
    ]
    got, want = json.loads(out), json.loads(out_plain)
    assert got["svf"] == want["svf"] and got["circle"] == want["circle"]  # the same stored pixels
    assert 0.1 < got["svf"] < 0.6


def test_a_folder_says_each_orientation_once(cli, tmp_path):
    folder = tmp_path / "photos"
    folder.mkdir()
    for name, orientation in (("a.jpg", 6), ("b.jpg", 6), ("c.jpg", 1), ("d.jpg", 8)):
        _photo(folder / name, orientation)
    code, out, err = cli("svf", folder, "--circle", "80", "60", "58")
    assert code == 0 and len(out.splitlines()) == 5  # header and four rows
    lines = err.splitlines()
    assert len(lines) == 2
    assert f"photo {folder / 'a.jpg'} has EXIF orientation 6" in lines[0]
    assert f"photo {folder / 'd.jpg'} has EXIF orientation 8" in lines[1]
    assert all(line.endswith("(said once for the folder's photos of this orientation)") for line in lines)


@pytest.mark.parametrize(
    ("orientation", "shown"), [(2, "mirrored"), (3, "turned"), (5, "turned and mirrored")]
)
def test_a_mirrored_photo_is_said_mirrored(cli, tmp_path, orientation, shown):
    """Orientations 2 and 4 are mirrors, 5 and 7 turns with a mirror: all were said "turned" (sweep S1)."""
    photo = _photo(tmp_path / "p.jpg", orientation)
    code, _, err = cli("svf", photo, "--json", "--circle", "80", "60", "58")
    assert code == 0
    assert f"has EXIF orientation {orientation}: a viewer shows it {shown}, and svf reads" in err


def test_a_mask_of_the_shown_size_is_told(cli, tmp_path):
    turned = _photo(tmp_path / "turned.jpg", 6)
    mask = tmp_path / "mask.png"
    cv2.imwrite(str(mask), np.zeros((161, 121), np.uint8))  # the photo as a viewer shows it: 121 wide
    code, _, err = cli("svf", turned, "--mask", mask)
    assert code == 2
    assert err.splitlines()[-1] == (
        f"camrange: error: mask {mask} is 121x161 but the image is 161x121 (the photo as stored; a "
        "viewer shows it 121x161, turned by its EXIF orientation: label the stored pixels): they must "
        "be the same size"
    )
