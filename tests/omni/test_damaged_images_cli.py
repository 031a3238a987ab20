"""convert, svf and layout on a damaged image: camrange's one line, not libpng's own (a real process)."""

from __future__ import annotations

import os
import subprocess
import sys

import cv2
import numpy as np
import pytest


@pytest.mark.parametrize(
    "args",
    [
        ("convert", "CUT", "-o", "OUT"),
        ("svf", "CUT"),
        ("svf", "--mask", "CUT"),
        ("layout", "CUT", "--camera-height-m", "1.6"),
    ],
)
def test_a_cut_png_is_one_camrange_line(tmp_path, args):
    png = cv2.imencode(".png", np.random.default_rng(0).integers(0, 255, (64, 128, 3), dtype=np.uint8))[1]
    cut = tmp_path / "cut.png"
    cut.write_bytes(png.tobytes()[: png.size // 3])  # libpng prints "libpng error: Read Error" itself
    names = {"CUT": str(cut), "OUT": str(tmp_path / "o.png")}
    env = {k: v for k, v in os.environ.items() if not k.startswith("OPENCV_")}
    run = subprocess.run(
        [sys.executable, "-m", "camrange", *(names.get(a, a) for a in args)],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        check=False,
    )
    assert run.returncode == 2
    assert run.stderr.count("\n") == 1 and run.stderr.startswith("camrange: error: cannot read"), run.stderr
