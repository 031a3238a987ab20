"""``camrange measure`` on inputs that give no image: said the way svf and convert say it.

Before: a dangling link or a FIFO named like an image in a folder was left out
in silence (``0 failed``, exit 0); a missing image was ``input not found:
F`` and ``/dev/null`` was ``unknown input type ''``, where svf, convert and
layout say ``cannot read image F: no such file`` and ``not a regular file (a
FIFO or a device?)``; a ``--camera`` file without read permission was Typer's
``Invalid value for '--camera': path 'F' is not readable.``; a folder that
cannot be listed was ``F: Permission denied``.
"""

from __future__ import annotations

import os
from pathlib import Path

import cv2
import numpy as np
import pytest

from camrange.camera import Camera, Pinhole, Pose, save_camera
from tests.denied import deny_reading

CAM = Camera(Pinhole(300.0, 300.0, 159.5, 119.5, 320, 240), Pose(1.5))


def _photo(path: Path) -> Path:
    cv2.imwrite(str(path), np.full((240, 320, 3), 90, np.uint8))
    return path


@pytest.fixture
def cam(tmp_path: Path) -> Path:
    return save_camera(CAM, tmp_path / "cam.json")


@pytest.mark.timeout(60)  # a FIFO opened would wait for a writer for ever
@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="FIFOs need a POSIX system")
def test_a_dangling_link_and_a_fifo_in_a_folder_are_failed_items(cli, tmp_path, cam):
    folder = tmp_path / "f"
    folder.mkdir()
    _photo(folder / "a.png")
    _photo(folder / "c.png")
    (folder / "b.png").symlink_to(tmp_path / "usb" / "b.png")  # photos on a drive that is not mounted
    os.mkfifo(folder / "d.png")
    (folder / "e.png").mkdir()  # a sub-folder is not an image, whatever its name ends in
    code, out, err = cli("measure", folder, "--camera", cam, "--detector", "synth:", "--json")
    assert code == 1, err
    assert [line for line in err.splitlines() if "skipped" in line] == [
        f"camrange: skipped {folder / 'b.png'}: cannot read image: no such file",
        f"camrange: skipped {folder / 'd.png'}: cannot read image: not a regular file (a FIFO or a device?)",
    ]
    assert "e.png" not in out + err


def test_a_folder_that_cannot_be_listed_is_one_line(cli, tmp_path, cam, monkeypatch):
    folder = tmp_path / "locked"
    folder.mkdir()
    _photo(folder / "a.png")
    listing = Path.iterdir

    def iterdir(self: Path):
        if self == folder:
            raise PermissionError(13, "Permission denied", str(self))
        return listing(self)

    monkeypatch.setattr(Path, "iterdir", iterdir)
    code, _, err = cli("measure", folder, "--camera", cam, "--detector", "synth:")
    assert (code, err) == (2, f"camrange: error: cannot read folder {folder}: Permission denied\n")


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("nothere.png", "cannot read image {}: no such file"),  # as svf, convert and layout say it
        ("link.jpg", "cannot read image {}: no such file"),  # a dangling link
        ("nothere.mp4", "cannot open video {}: no such file"),
        ("nothere", "input not found: {}"),  # neither an image's nor a video's name
    ],
)
def test_a_missing_input_is_named_by_what_it_would_be(cli, tmp_path, cam, name, message):
    (tmp_path / "link.jpg").symlink_to(tmp_path / "gone.jpg")
    path = tmp_path / name
    code, _, err = cli("measure", path, "--camera", cam, "--detector", "synth:")
    assert (code, err) == (2, f"camrange: error: {message.format(path)}\n")


@pytest.mark.skipif(not os.path.exists("/dev/null"), reason="a POSIX device")
def test_a_device_is_not_a_regular_file(cli, cam):
    code, _, err = cli("measure", "/dev/null", "--camera", cam, "--detector", "synth:")
    assert code == 2
    assert err == (
        "camrange: error: cannot read input /dev/null: not a regular file (a FIFO or a device?); "
        "give an image, a folder, a video or camera:N\n"
    )


def test_a_camera_file_without_read_permission_is_said_by_camranges_reader(cli, tmp_path, cam, monkeypatch):
    image = _photo(tmp_path / "a.png")
    deny_reading(monkeypatch, cam)
    code, _, err = cli("measure", image, "--camera", cam, "--detector", "synth:")
    assert (code, err) == (2, f"camrange: error: cannot read camera file {cam}: Permission denied\n")
