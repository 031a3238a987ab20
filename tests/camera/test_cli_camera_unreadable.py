"""``camera show``, ``from-kitti``, ``from-opencv``: a file without read permission, in camrange's form.

Before, Typer checked the file for reading before the command ran and said
``Invalid value for 'path': path 'F' is not readable.`` (the parameter's
Python name); ``demo --camera`` said ``cannot read camera file F: Permission
denied``, as the readers say it.
"""

from __future__ import annotations

import pytest

from camrange.camera import Camera, Pinhole, Pose, save_camera
from tests.denied import deny_reading


@pytest.mark.parametrize(
    ("args", "name", "message"),
    [
        (("camera", "show"), "cam.json", "cannot read camera file {}: Permission denied"),
        (("camera", "show", "--height-m", "1.2"), "cal.yml", "cannot read camera file {}: Permission denied"),
        (
            ("camera", "from-opencv", "--height-m", "1.2"),
            "cal.yml",
            "cannot read camera file {}: Permission denied",
        ),
        (
            ("camera", "from-kitti", "--size", "1242x375", "--height-m", "1.65"),
            "calib.txt",
            "cannot read KITTI calib {}: Permission denied",
        ),
    ],
)
def test_a_camera_file_without_read_permission_is_one_line(cli, tmp_path, monkeypatch, args, name, message):
    save_camera(Camera(Pinhole(300.0, 300.0, 159.5, 119.5, 320, 240), Pose(1.5)), tmp_path / "cam.json")
    (tmp_path / "cal.yml").write_text("%YAML:1.0\n")
    (tmp_path / "calib.txt").write_text("P2: 721.5 0 609.5 44.8 0 721.5 172.8 0.2 0 0 1 0.0027\n")
    path = tmp_path / name
    deny_reading(monkeypatch, path)
    code, _, err = cli(*args[:2], path, *args[2:])
    assert (code, err) == (2, f"camrange: error: {message.format(path)}\n")
