"""A camera is at most 10 km up (``MAX_HEIGHT_M``): 1e300 m was taken, and printed limits of 300 digits."""

from __future__ import annotations

import pytest

from camrange.camera import Pose
from camrange.camera.pose import MAX_HEIGHT_M


def test_pose_height_bound():
    assert Pose(MAX_HEIGHT_M).height_m == 10_000.0  # a survey aircraft's height still holds
    with pytest.raises(ValueError, match=r"height_m must be at most 10000 m, got 10000\.5"):
        Pose(MAX_HEIGHT_M + 0.5)


def test_commands_refuse_a_height_beyond_the_bound_in_one_line(cli, tmp_path):
    cam = tmp_path / "cam.json"
    new = ("camera", "new", "--model", "pinhole", "--fx", "500", "--size", "640x480")
    code, _, err = cli(*new, "--height-m", "1e300", "-o", cam)
    assert code == 2 and err.count("\n") == 1 and "at most 10000 m, got 1e+300" in err, err
    assert not cam.exists()
    code, _, err = cli("eval", "kitti", tmp_path / "nope", "--camera-height-m", "2e4")
    assert code == 2 and err == (
        "camrange: error: --camera-height-m must be a positive height in metres, at most 10000, got 20000\n"
    )
    code, _, err = cli("layout", tmp_path / "pano.png", "--camera-height-m", "1e300")  # before the image
    assert code == 2 and err == (
        "camrange: error: --camera-height-m must be a positive number of metres, at most 10000, got 1e+300\n"
    )
    code, _, err = cli("synth", "street", "--camera-height-m", "2e4", "--out", tmp_path / "st")
    assert code == 2 and "at most 10000 m, got 20000" in err and err.count("\n") == 1, err
