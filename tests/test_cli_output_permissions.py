"""Outputs the system will not let the user write: refused before any work, in camrange's words.

Before, a camera file ``-o ro.json`` of mode 444, or ``measure --out rnox/out``
with ``rnox`` of mode 555, reached the writer and the CLI's generic handler: a
bare ``ro.json: Permission denied`` (exit 2, after the work), naming neither the
option nor what could not be done. :mod:`camrange.outputs` now checks, with
``os.access`` as the system grants it, that an existing output may be written
(a folder: written in and searched) and that a new one may be created in the
nearest existing folder on its way.

Not a root user: the modes are set (``chmod``). Root writes anywhere, so there
the refusal is simulated where the check asks for it: ``os.access(P, W_OK)``
(or ``X_OK`` for a folder not searched) is False for the denied paths.
"""

from __future__ import annotations

import errno
import os
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pytest

from camrange.camera import Camera, Pinhole, Pose, save_camera
from camrange.detect.darknet import check_output_path
from camrange.errors import CamrangeError
from tests.denied_folders import folder_denier

DENIED_REASON = os.strerror(errno.EACCES)  # "Permission denied"

CAMERA_NEW = ("camera", "new", "--model", "pinhole", "--size", "64x48", "--fx", "50", "--height-m", "1.5")


@pytest.fixture
def deny_writing(monkeypatch):
    """``deny(path, searchable=True)``: *path* as mode 444 (a file) or 555 (a folder) leaves it; then undo.

    With ``searchable=False`` a folder is mode 000 (:func:`tests.denied_folders.folder_denier`
    as root, and ``os.access(F, X_OK)`` False).
    """
    locked: list[Path] = []
    denied: dict[str, int] = {}
    real_access = os.access
    hide = folder_denier(monkeypatch)
    deny_looking = next(hide)

    def access(path: Any, mode: int, *args: Any, **kwargs: Any) -> bool:
        where = os.path.abspath(os.fsdecode(path)) if isinstance(path, (str, bytes, os.PathLike)) else ""
        if mode & denied.get(where, 0):
            return False
        return real_access(path, mode, *args, **kwargs)

    def deny(path: Path, searchable: bool = True) -> None:
        if not searchable:
            deny_looking(path)
        if os.geteuid() != 0:
            if searchable:
                path.chmod(0o555 if path.is_dir() else 0o444)
                locked.append(path)
            return
        denied[os.path.abspath(path)] = os.W_OK | (0 if searchable else os.X_OK)
        monkeypatch.setattr(os, "access", access)

    yield deny
    for path in locked:
        path.chmod(0o755 if path.is_dir() else 0o644)
    next(hide, None)  # restores folder_denier's modes


@pytest.fixture
def image_and_camera(tmp_path):
    image, camera = tmp_path / "a.png", tmp_path / "cam.json"
    cv2.imwrite(str(image), np.full((48, 64, 3), 90, np.uint8))
    save_camera(Camera(Pinhole(50.0, 50.0, 31.5, 23.5, 64, 48), Pose(1.5)), camera)
    return image, camera


def test_a_read_only_camera_file_is_refused_naming_the_option(cli, tmp_path, deny_writing):
    out = tmp_path / "ro.json"
    out.write_text("old")
    deny_writing(out)
    code, stdout, err = cli(*CAMERA_NEW, "-o", out)
    assert (code, stdout) == (2, "")  # was 2 with the bare "ro.json: Permission denied"
    assert err == f"camrange: error: --out {out}: cannot write the camera file: {DENIED_REASON}\n"


def test_a_camera_file_in_a_read_only_folder_is_refused_naming_the_folder(cli, tmp_path, deny_writing):
    folder = tmp_path / "rnox"
    folder.mkdir()
    deny_writing(folder)
    code, _, err = cli(*CAMERA_NEW, "-o", folder / "cam.json")
    assert code == 2
    assert err == (
        f"camrange: error: --out {folder / 'cam.json'}: cannot write the camera file in {folder}: "
        f"{DENIED_REASON}\n"
    )


def test_measure_out_in_a_read_only_folder_is_refused_before_any_work(
    cli, tmp_path, deny_writing, image_and_camera
):
    image, camera = image_and_camera
    folder = tmp_path / "rnox"
    folder.mkdir()
    deny_writing(folder)
    args = ("measure", image, "--camera", camera, "--detector", f"labels:{tmp_path}")
    code, out, err = cli(*args, "--out", folder / "out")
    assert (code, out) == (2, "")  # was the bare "rnox/out: Permission denied"
    assert (
        err
        == f"camrange: error: --out {folder / 'out'}: cannot create the folder in {folder}: {DENIED_REASON}\n"
    )
    code, _, err = cli(*args, "--out", folder)
    assert err == f"camrange: error: --out {folder}: cannot write in the folder: {DENIED_REASON}\n"
    code, _, err = cli(*args, "--out", folder / "a" / "b")
    made = f"cannot create folder {folder / 'a'}: {DENIED_REASON}"
    assert err == f"camrange: error: --out {folder / 'a' / 'b'}: {made}\n"


def test_an_output_under_a_folder_that_may_not_be_searched_names_that_folder(
    cli, tmp_path, deny_writing, image_and_camera
):
    image, camera = image_and_camera
    locked = tmp_path / "locked"
    (locked / "x").mkdir(parents=True)
    deny_writing(locked, searchable=False)
    out = locked / "x" / "out"
    code, _, err = cli("measure", image, "--camera", camera, "--detector", f"labels:{tmp_path}", "--out", out)
    assert code == 2  # was the bare "locked/x/out: Permission denied" (Path.exists() raised)
    assert err == f"camrange: error: --out {out}: cannot write in {locked}: {DENIED_REASON}\n"


def test_an_eval_report_folder_that_cannot_be_made_is_refused(cli, tmp_path, deny_writing):
    folder = tmp_path / "rnox"
    folder.mkdir()
    deny_writing(folder)
    code, _, err = cli("eval", "synth", tmp_path, "--report", folder / "report")
    assert code == 2
    assert err == (
        f"camrange: error: --report {folder / 'report'}: cannot create the folder in {folder}: "
        f"{DENIED_REASON}\n"
    )


def test_a_writable_output_in_a_read_only_folder_is_written(cli, tmp_path, deny_writing):
    """A camera file is written in place: its own permission is what counts."""
    folder = tmp_path / "rnox"
    folder.mkdir()
    out = folder / "cam.json"
    out.write_text("old")
    deny_writing(folder)
    code, _, err = cli(*CAMERA_NEW, "-o", out)
    assert code == 0, err
    assert out.read_text() != "old"


def test_a_replaced_model_needs_its_folder_writable_not_the_file(tmp_path, deny_writing):
    """The Darknet converter writes ``M.part`` and renames it over *M*: a read-only *M* is no refusal."""
    model = tmp_path / "m.onnx"
    model.write_bytes(b"old")
    deny_writing(model)
    check_output_path(model, [])  # the rename replaces it
    deny_writing(tmp_path)
    with pytest.raises(CamrangeError) as caught:
        check_output_path(model, [], "--output")
    assert str(caught.value) == f"--output {model}: cannot write the ONNX file in {tmp_path}: {DENIED_REASON}"


def test_a_dangling_link_into_a_read_only_folder_is_refused_naming_its_folder(cli, tmp_path, deny_writing):
    """What is written is the link's target: its folder is checked (it checked the link's folder)."""
    folder = tmp_path / "ro"
    folder.mkdir()
    link = tmp_path / "link.json"
    link.symlink_to(folder / "cam.json")  # no such file yet: the write creates it through the link
    deny_writing(folder)
    code, _, err = cli(*CAMERA_NEW, "-o", link)
    assert code == 2
    assert err == (
        f"camrange: error: --out {link}: cannot write the camera file in {folder}: {DENIED_REASON}\n"
    )
    free = tmp_path / "free"
    free.mkdir()
    (tmp_path / "ok.json").symlink_to(free / "cam.json")
    assert cli(*CAMERA_NEW, "-o", tmp_path / "ok.json")[0] == 0 and (free / "cam.json").is_file()


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no named pipes on this system")
def test_a_replaced_model_refuses_a_special_file_it_would_replace(tmp_path):
    # The converter writes model.onnx.part and renames it over the output: over a FIFO or a
    # device that replaces the special file with a regular one (run as root, `models convert
    # -o /dev/null` took /dev/null away). A FIFO stands in for the device here.
    fifo = tmp_path / "model.onnx"
    os.mkfifo(fifo)
    with pytest.raises(
        CamrangeError, match=r"^--output .*model\.onnx: is a named pipe \(FIFO\), which the ONNX"
    ):
        check_output_path(fifo, [], "--output")
    assert fifo.is_fifo()


def test_the_null_device_is_refused_as_a_converted_model(tmp_path):
    with pytest.raises(
        CamrangeError, match=r"^--output /dev/null: is a character device, which the ONNX file"
    ):
        check_output_path(Path(os.devnull), [], "--output")


def test_a_link_to_a_special_file_is_replaced_as_a_link_is(tmp_path):
    # The rename replaces the link itself, not the device it points to (checked at 969fa80:
    # /dev/null intact, the link replaced by the model), so nothing special is lost.
    link = tmp_path / "model.onnx"
    link.symlink_to(os.devnull)
    check_output_path(link, [], "--output")
