"""``calibrate chessboard``: every file that gives no photo is a failed item of the batch.

Before, a dangling link or a FIFO named like an image inside a folder was left
out in silence (``4 of 4 images used``, exit 0: the folder listing kept only
regular files), and a named photo without read permission aborted the whole
run with Typer's ``Invalid value for 'images': path 'v4.png' is not
readable.`` (exit 2), where the same file in a folder was ``skipped v4.png:
cannot read image: Permission denied`` and exit 1.
"""

from __future__ import annotations

import json
import os
import shutil

import pytest

from tests.conftest import data_path
from tests.denied import deny_reading


@pytest.fixture(scope="module")
def images():
    found = sorted(data_path("chessboard").glob("left*.jpg"))  # OpenCV's samples/data/left*.jpg
    if len(found) < 4:
        pytest.skip("chessboard images not found")
    return found[:4]


@pytest.mark.timeout(60)  # a FIFO opened would wait for a writer for ever
@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="FIFOs need a POSIX system")
def test_a_dangling_link_and_a_fifo_in_a_folder_are_failed_items(cli, images, tmp_path):
    folder = tmp_path / "boards"
    folder.mkdir()
    for path in images:
        shutil.copy(path, folder / path.name)
    (folder / "v5.jpg").symlink_to(tmp_path / "usb" / "v5.jpg")  # a drive that is not mounted
    os.mkfifo(folder / "v6.jpg")
    (folder / "old.jpg").mkdir()  # a sub-folder is not an image, whatever its name ends in
    code, out, err = cli("calibrate", "chessboard", folder, "--json")
    assert code == 1, err
    assert err.splitlines() == [
        f"camrange: skipped {folder / 'v5.jpg'}: cannot read image: no such file",
        f"camrange: skipped {folder / 'v6.jpg'}: cannot read image: not a regular file (a FIFO or a device?)",
        "camrange: 2 of 6 image(s) could not be read",
    ]
    doc = json.loads(out)  # the calibration of the other four is still given
    assert len(doc["per_image_rms_px"]) == 4 and doc["rms_px"] < 1.0


def test_a_named_photo_that_cannot_be_read_is_a_failed_item(cli, images, tmp_path, monkeypatch):
    photos = [tmp_path / path.name for path in images]
    for source, path in zip(images, photos, strict=True):
        shutil.copy(source, path)
    deny_reading(monkeypatch, photos[3])
    out_file = tmp_path / "cam.json"
    code, out, err = cli("calibrate", "chessboard", *photos, "--out", out_file, "--height-m", "1.2")
    assert code == 1, err  # it was exit 2, Typer's "path '...' is not readable", and nothing written
    assert err.splitlines() == [
        f"camrange: skipped {photos[3]}: cannot read image: Permission denied",
        "camrange: 1 of 4 image(s) could not be read",
    ]
    assert "3 of 4 images used" in out and out_file.is_file()


@pytest.mark.parametrize(
    "args",
    [
        ("calibrate", "focal", "{}", "--object-height-m", "1.7"),
        ("calibrate", "markers", "--vertical", "{}"),
        ("calibrate", "markers", "--horizontal", "{}"),
    ],
)
def test_a_readings_csv_without_read_permission_is_said_by_the_reader(cli, tmp_path, monkeypatch, args):
    readings = tmp_path / "readings.csv"
    readings.write_text("distance_m,object_height_px\n5,200\n")
    deny_reading(monkeypatch, readings)
    code, _, err = cli(*(arg.format(readings) for arg in args))
    assert (code, err) == (2, f"camrange: error: cannot read {readings}: Permission denied\n")
