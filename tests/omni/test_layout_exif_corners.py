"""``layout --corners`` on a panorama turned upright by its EXIF orientation."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from tests.omni.test_layout_cli import _layout_json, _with_orientation, zone2  # noqa: F401 (a fixture)


def test_corners_of_an_exif_turned_panorama_are_in_the_upright_frame_with_a_warning(cli, zone2, tmp_path):  # noqa: F811
    """It was silent which frame the corners' pixels are in; they are the panorama's as shown."""
    pano = cv2.imread(str(zone2 / "pano.png"))
    flipped = _with_orientation(tmp_path / "flipped.jpg", pano[::-1, ::-1], 3)  # stored turned 180 deg
    if np.abs(cv2.imread(str(flipped)).astype(int) - pano).mean() > 5:
        pytest.skip("this OpenCV does not turn photos by their EXIF orientation")
    square = _layout_json(tmp_path / "square.json", [[-1, 0, -1], [1, 0, -1], [1, 0, 1], [-1, 0, 1]])
    code, out, err = cli("layout", flipped, "--camera-height-m", "1.6", "--corners", square, "--json")
    assert code == 0 and json.loads(out)["width_m"] == pytest.approx(2.0)
    assert err == (
        f"camrange: warning: panorama {flipped} is read upright by its EXIF orientation 3: the corners of "
        f"{square} are taken in the pixels of the panorama as shown (upright)\n"
    )
    code, out, err = cli("layout", zone2 / "pano.png", "--camera-height-m", "1.6", "--corners", square)
    assert code == 0 and err == "", err  # no orientation: no warning
