"""``camrange synth`` on a full disk: each file whole or absent, the ``.json`` last, the file named.

``save_rendering`` wrote with ``cv2.imwrite`` and ``np.save`` under the final
names: a full disk said ``libpng error: Write Error`` and ``could not write the
images to OUT`` (no file, no reason), and a cut ``.npy`` (or PNG, when killed)
stayed under its name. A full disk is ``/dev/full`` behind a link (``ENOSPC``),
or a child process under a file-size limit (``RLIMIT_FSIZE``: ``EFBIG``).
"""

from __future__ import annotations

import os
import resource
import signal
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from camrange.synth.io import load_rendering


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full here")
def test_a_full_disk_under_a_frames_image_names_it(cli, tmp_path):
    (tmp_path / "street_s0001.png").symlink_to("/dev/full")
    code, _, err = cli("synth", "street", "--frames", "3", "--out", tmp_path)
    assert code == 2
    assert err == f"camrange: error: {tmp_path / 'street_s0001.png'}: No space left on device\n"
    load_rendering(tmp_path / "street_s0000.json")  # the frame before is whole
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith("street_s0001")) == [
        "street_s0001.png"  # the link: no other file of that frame, no .json
    ]


def _limited(limit: int) -> None:  # in the child, before exec: writing beyond *limit* bytes fails (EFBIG)
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (limit, resource.RLIM_INFINITY))


def test_a_file_cut_by_a_full_disk_is_absent_and_the_frame_has_no_json(tmp_path):
    # street seed 0 at the default 416x416: a ~300 kB image, two small PNGs, a 692 kB range array;
    # 600 kB lets the images through and cuts the range array
    done = subprocess.run(
        [sys.executable, "-m", "camrange", "synth", "street", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=120,
        preexec_fn=lambda: _limited(600_000),
    )
    npy = tmp_path / "street_s0000.range_m.npy"
    assert done.returncode == 2
    assert done.stderr == f"camrange: error: {npy}: File too large\n"
    names = sorted(p.name for p in tmp_path.iterdir())
    # was also street_s0000.range_m.npy, cut at 600000 bytes
    assert names == ["street_s0000.instance.png", "street_s0000.labels.png", "street_s0000.png"]
    for name in names:  # whole: each decodes
        image = cv2.imread(str(tmp_path / name), cv2.IMREAD_UNCHANGED)
        assert image is not None and image.shape[:2] == (416, 416)


def test_a_saved_frame_loads_and_leaves_no_temporary_file(cli, tmp_path):
    code, _, err = cli("synth", "street", "--frames", "2", "--out", tmp_path)
    assert code == 0, err
    assert len(list(tmp_path.iterdir())) == 10 and not [p for p in tmp_path.iterdir() if p.name[0] == "."]
    r = load_rendering(tmp_path / "street_s0001.json")
    assert r.range_m.dtype == np.float64 and r.image.shape == (416, 416, 3)
    assert Path(tmp_path / "street_s0001.range_m.npy").read_bytes()[:6] == b"\x93NUMPY"
