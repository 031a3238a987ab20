"""A full disk while measure writes: the file being written is named (it said only the system's words).

``/dev/full`` refuses every write with ``ENOSPC``, as a full disk does: the
rows' file is a link to it.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from camrange.camera import Camera, Pinhole, Pose, save_camera

pytestmark = pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full here")


def _video(path: Path) -> Path:
    out = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, (64, 48))
    rng = np.random.default_rng(1)  # random pixels: the synth: detector finds boxes, so rows are written
    for _ in range(4):
        out.write(rng.integers(0, 255, (48, 64, 3), dtype=np.uint8))
    out.release()
    return path


@pytest.mark.parametrize(("flag", "name"), [((), "results.jsonl"), (("--csv",), "results.csv")])
def test_a_full_disk_names_the_results_file(tmp_path, cli, flag, name):
    camera = save_camera(Camera(Pinhole(60.0, 60.0, 31.5, 23.5, 64, 48), Pose(1.5)), tmp_path / "cam.json")
    out = tmp_path / "out"
    out.mkdir()
    (out / name).symlink_to("/dev/full")
    args = ("measure", _video(tmp_path / "v.avi"), "--camera", camera, "--detector", "synth:", "--out", out)
    code, _, err = cli(*args, *flag)
    assert code == 2
    assert err.strip() == f"camrange: error: {out / name}: No space left on device"


def test_a_full_disk_under_the_output_video_is_an_error_not_a_crash(tmp_path):
    """PyAV's next write after a failed one crashed the process (SIGSEGV, exit -11), naming nothing.

    A subprocess: the crash would take the test runner with it.
    """
    pytest.importorskip("av")
    camera = save_camera(Camera(Pinhole(60.0, 60.0, 31.5, 23.5, 64, 48), Pose(1.5)), tmp_path / "cam.json")
    out = tmp_path / "out"
    out.mkdir()
    (out / "annotated.mp4").symlink_to("/dev/full")
    video = _video(tmp_path / "v.avi")
    args = [sys.executable, "-m", "camrange", "measure", str(video), "--camera", str(camera)]
    done = subprocess.run(
        [*args, "--detector", "synth:", "--out", str(out)], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 2, done.stderr
    assert done.stderr.strip() == f"camrange: error: {out / 'annotated.mp4'}: No space left on device"


def test_a_full_disk_under_a_folders_annotated_picture_is_said(tmp_path, cli):
    """cv2.imwrite's False was not looked at: the run ended with exit 0 and the picture missing."""
    camera = save_camera(Camera(Pinhole(60.0, 60.0, 31.5, 23.5, 64, 48), Pose(1.5)), tmp_path / "cam.json")
    images = tmp_path / "in"
    images.mkdir()
    cv2.imwrite(str(images / "a.png"), np.random.default_rng(1).integers(0, 255, (48, 64, 3), dtype=np.uint8))
    out = tmp_path / "out"
    (out / "annotated").mkdir(parents=True)
    (out / "annotated" / "a.png").symlink_to("/dev/full")
    code, _, err = cli("measure", images, "--camera", camera, "--detector", "synth:", "--out", out)
    assert code == 2
    assert err.strip() == f"camrange: error: {out / 'annotated' / 'a.png'}: No space left on device"
