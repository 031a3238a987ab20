"""A picture is whole or absent: written to a temporary name beside it, then renamed over it.

A picture cut by a full disk (or a killed process) was left under its final
name: a PNG that no viewer opens, which a second run took for done. A full
disk is a child process with a file-size limit (``RLIMIT_FSIZE``: writing
beyond it fails with ``EFBIG``, as ``ENOSPC`` would; ``SIGXFSZ`` ignored).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import cv2
import numpy as np
import pytest

from camrange.outputs import write_file, write_image
from tests.conftest import labelled_images

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="RLIMIT_FSIZE is POSIX")

#: The child: write_image of 400x400 noise (a ~480 kB PNG) under a 100 kB file-size limit.
CHILD = """
import resource, signal, sys
from pathlib import Path
import numpy as np
from camrange.outputs import write_image
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
resource.setrlimit(resource.RLIMIT_FSIZE, (100_000, resource.RLIM_INFINITY))
try:
    write_image(Path(sys.argv[1]), np.random.default_rng(0).integers(0, 255, (400, 400, 3), dtype=np.uint8))
except OSError as exc:
    print(exc)
"""


def _full_disk_write(path: Path) -> str:
    done = subprocess.run(
        [sys.executable, "-c", CHILD, str(path)], capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()


def test_a_picture_cut_by_a_full_disk_is_absent_and_named(tmp_path):
    path = tmp_path / "a.png"
    said = _full_disk_write(path)
    assert said == f"[Errno 27] File too large: '{path}'"
    assert os.listdir(tmp_path) == []  # was a.png of 100000 bytes, cut; no temporary file either


def test_a_picture_that_cannot_be_replaced_is_kept_as_it_was(tmp_path):
    path = tmp_path / "a.png"
    write_image(path, np.full((8, 8, 3), 7, np.uint8))
    before = path.read_bytes()
    _full_disk_write(path)
    assert path.read_bytes() == before and cv2.imread(str(path)) is not None
    assert os.listdir(tmp_path) == ["a.png"]


def test_write_file_replaces_a_file_and_writes_through_links_and_into_devices(tmp_path):
    path = tmp_path / "doc.json"
    write_file(path, b"old")
    write_file(path, b"new")
    assert path.read_bytes() == b"new" and os.listdir(tmp_path) == ["doc.json"]
    os.umask(old := os.umask(0o022))
    assert path.stat().st_mode & 0o777 == 0o666 & ~old  # as open() makes it, not mkstemp's 0600
    link = tmp_path / "link.json"
    link.symlink_to(path)
    write_file(link, b"through")
    assert link.is_symlink() and path.read_bytes() == b"through"  # the target replaced, the link kept
    write_file(Path(os.devnull), b"nothing")  # no file to replace: written in place
    assert os.path.exists(os.devnull) and not Path(os.devnull).is_file()


def test_write_file_names_the_file_not_its_temporary_name(tmp_path):
    (tmp_path / "d.png").mkdir()
    with pytest.raises(IsADirectoryError) as caught:
        write_file(tmp_path / "d.png", b"x")
    assert caught.value.filename == str(tmp_path / "d.png")
    assert sorted(os.listdir(tmp_path)) == ["d.png"]


def test_a_measure_run_over_a_folder_leaves_no_temporary_files(tmp_path, cli):
    camera, images, labels, out = labelled_images(tmp_path, "ab")
    code, _, err = cli("measure", images, "--camera", camera, "--detector", f"labels:{labels}", "--out", out)
    assert code == 0, err
    for sub in ("annotated", "birdseye"):
        assert sorted(os.listdir(out / sub)) == ["a.png", "b.png"]
        assert all(cv2.imread(str(out / sub / f)) is not None for f in ("a.png", "b.png"))


def test_a_replaced_picture_keeps_its_mode_and_its_hard_links(tmp_path):
    """Sweep S3: a 0600 picture came back 0644, and a hard link kept the old picture."""
    image = np.full((8, 8, 3), 50, np.uint8)
    private = tmp_path / "p.png"
    write_image(private, image)
    private.chmod(0o600)
    write_image(private, image + 1)
    assert private.stat().st_mode & 0o777 == 0o600
    linked = tmp_path / "l.png"
    write_image(linked, image)
    os.link(linked, tmp_path / "l2.png")
    write_image(linked, image + 2)
    assert cv2.imread(str(tmp_path / "l2.png"))[0, 0, 0] == 52  # both names: the new picture


@pytest.mark.skipif(os.geteuid() != 0, reason="changes user: needs root")
def test_a_picture_the_user_may_not_write_is_refused_not_replaced():
    """As at the session's start (write_bytes: Permission denied): not replaced through the folder.

    In a folder of /tmp the other user can reach (pytest's tmp_path is root's alone, 0700:
    every step there would be refused, whatever write_image does).
    """
    base = Path(tempfile.mkdtemp(dir="/tmp"))
    base.chmod(0o755)
    try:
        _refused_in(base / "nb")
    finally:
        shutil.rmtree(base)


def _refused_in(folder: Path) -> None:
    folder.mkdir()
    target = folder / "ro.png"
    target.write_bytes(b"old")
    target.chmod(0o444)
    os.chown(folder, 65534, 65534)
    code = (
        "import os, sys; from pathlib import Path; import cv2, numpy as np\n"
        "from camrange.outputs import write_image\n"
        "os.setgid(65534); os.setuid(65534)\n"
        "try:\n"
        "    write_image(Path(sys.argv[1]), np.zeros((4, 4, 3), np.uint8))\n"
        "except OSError as exc:\n"
        "    print(exc)\n"
    )
    run = subprocess.run(
        [sys.executable, "-c", code, str(target)], capture_output=True, text=True, timeout=60
    )
    assert run.stdout.strip() == f"[Errno 13] Permission denied: '{target}'", run
    assert target.read_bytes() == b"old" and os.listdir(folder) == ["ro.png"]
