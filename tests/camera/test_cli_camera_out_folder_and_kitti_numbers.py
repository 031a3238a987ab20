"""``camera new/from-kitti/from-opencv -o FOLDER``, and KITTI calib numbers said as tables say them.

Before: ``-o`` naming an existing folder said ``DIR: Is a directory`` (the
system's words, after the work), where other commands say ``--out DIR: is a
folder; give the camera file to write``. A KITTI calib's ``1.#INF`` (the
older MSVC runtime's printf of an infinity) was a "non-numeric value", where
tables refuse it as not finite; a number of 400 digits was "a number of 400
digits", where tables quote its start and count its characters
(:func:`camrange.tables.shown_cell`).

The calib is KITTI's P2 of sequence 2011_09_26 (721.5377 px focal length,
rounded); the OpenCV file a 640x480 pinhole of focal length 500 px.
"""

from __future__ import annotations

import pytest

from tests.camera.test_io_opencv_and_fifo import _yaml

P2 = "721.5 0 609.5 {t} 0 721.5 172.8 0.2 0 0 1 0.0027"
SIZE = ("--size", "1242x375")


def _one_line(code: int, out: str, err: str) -> str:
    assert code == 2 and out == "" and len(err.splitlines()) == 1 and "Traceback" not in err, err
    return err


@pytest.mark.parametrize("command", ["new", "from-kitti", "from-opencv"])
@pytest.mark.parametrize("option", ["-o", "--out"])
def test_an_out_folder_is_refused_as_other_commands_refuse_it(cli, tmp_path, command, option):
    calib = tmp_path / "calib.txt"
    calib.write_text(f"P2: {P2.format(t='44.9')}\n")
    (tmp_path / "cv.yml").write_text(_yaml())
    folder = tmp_path / "cameras"
    folder.mkdir()
    args = {
        "new": ("new", "--model", "pinhole", *SIZE, "--fx", "500", "--height-m", "1.5"),
        "from-kitti": ("from-kitti", calib, *SIZE, "--height-m", "1.65"),
        "from-opencv": ("from-opencv", tmp_path / "cv.yml", "--height-m", "1.5"),
    }[command]
    err = _one_line(*cli("camera", *args, option, folder))
    assert err == (
        f"camrange: error: --out {folder}: is a folder; give the camera file to write "
        f"(e.g. {folder / 'camera.json'})\n"
    )
    assert list(folder.iterdir()) == []
    under_file = calib / "cam.json"
    err = _one_line(*cli("camera", *args, option, under_file))
    assert err == f"camrange: error: --out {under_file}: {calib} exists and is not a folder\n"
    code, _, err = cli("camera", *args, option, folder / "cam.json")  # a file in it: written
    assert code == 0 and (folder / "cam.json").is_file(), err


@pytest.mark.parametrize(
    ("token", "message"),
    [
        # the older MSVC runtime's infinities: were 'P2 has a non-numeric value ('1.#INF')'
        ("1.#INF", "P2[0, 3] must be finite, got 1.#INF"),
        ("-1.#INF00", "P2[0, 3] must be finite, got -1.#INF00"),
        # its NaNs and C99's: were non-numeric too; tables read them as NaN, refused as not finite
        ("-1.#IND00", "P2[0, 3] must be finite, got -1.#IND00"),
        ("-nan(ind)", "P2[0, 3] must be finite, got -nan(ind)"),
        ("inf", "P2[0, 3] must be finite, got inf"),  # as before
        ("1e999", "P2[0, 3] is out of range, got 1e999"),  # as before
        # was 'got a number of 401 digits'
        ("1" + "0" * 400, "P2[0, 3] is out of range, got '1000000000000000'... (401 characters)"),
        ("-" + "9" * 400 + ".5", "P2[0, 3] is out of range, got '-999999999999999'... (403 characters)"),
        # was ('1x000000000000000000')
        ("1x" + "0" * 400, "P2 has a non-numeric value ('1x00000000000000'... (402 characters))"),
        ("4.4_85", "P2 has a non-numeric value ('4.4_85')"),  # as before
    ],
)
def test_kitti_calib_numbers_are_said_as_tables_say_them(cli, tmp_path, token, message):
    calib = tmp_path / "calib.txt"
    calib.write_text(f"P2: {P2.format(t=token)}\n")
    err = _one_line(*cli("camera", "from-kitti", calib, *SIZE, "--height-m", "1.65"))
    assert err == f"camrange: error: {calib}: {message}\n"


def test_a_kitti_p2_with_another_scale_is_said_in_kitti_terms(cli, tmp_path):
    calib = tmp_path / "calib.txt"
    calib.write_text("P2: 721.5 0 609.5 44.9 0 721.5 172.8 0.2 0 0 2 0.0027\n")
    err = _one_line(*cli("camera", "from-kitti", calib, *SIZE, "--height-m", "1.65"))
    # it gave OpenCV's reason ("OpenCV takes fx, fy, cx, cy as written"), which reads no KITTI file
    assert err == (
        f"camrange: error: {calib}: P2[2, 2] must be 1, got 2 (a KITTI projection matrix has 1 there; "
        "a scaled one would have to be divided by it: write the matrix with 1 there)\n"
    )
