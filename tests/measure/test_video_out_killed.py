"""A killed run's output video plays up to its last fragment (it was ``moov atom not found``: nothing).

A plain MP4 writes its index (the ``moov`` atom) when it is closed: a process
killed before (``SIGKILL``, a ``SIGTERM`` not caught) or a full disk left a file
no player opens. PyAV writes a fragmented MP4 instead, flushed a fragment of
at most ``FRAGMENT_S`` at a time. Each test writes in a child process, which is
killed (or hits its file-size limit) while the test looks on.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from camrange.measure.run import FRAGMENT_S, VideoOut

pytest.importorskip("av", reason="PyAV (camrange[video]) not installed")

FPS = 10.0
#: Frames of one fragment at FPS.
PER_FRAGMENT = math.ceil(FRAGMENT_S * FPS)
#: x264's delay (ultrafast, one thread): a frame's packet comes out with the next frame, so a
#: fragment is flushed one frame after it ends (measured: killed after 11 frames, 0 play; after 12, 10).
DELAY = 1

#: The child: N frames of 160x120 noise written with VideoOut, then what the test asks.
CHILD = """
import os, resource, signal, sys
from pathlib import Path
import numpy as np
from camrange.measure.run import FRAGMENT_S, VideoOut
path, n, end = Path(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
if end == "limit":  # a disk that fills: writing beyond this size fails (EFBIG), as ENOSPC would
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (int(sys.argv[4]), resource.RLIM_INFINITY))
rng = np.random.default_rng(0)
video = VideoOut(path, float(sys.argv[5]), encoder="pyav")
written = 0
try:
    for i in range(n):
        video.write(rng.integers(0, 255, (120, 160, 3), dtype=np.uint8), i / float(sys.argv[5]))
        written += 1
except OSError as exc:
    print(written, exc.errno, flush=True)
    video.close()  # as measure_source's finally does
    sys.exit(0)
if end == "kill":
    os.kill(os.getpid(), signal.SIGKILL)
video.close()
print(written, flush=True)
"""


def _child(path: Path, n: int, end: str, limit: int = 0) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", CHILD, str(path), str(n), end, str(limit), str(FPS)],
        capture_output=True,
        text=True,
        timeout=120,
    )


def _frames_read(path: Path) -> int:
    """The frames OpenCV decodes from *path* (0 when it cannot open it)."""
    cap = cv2.VideoCapture(str(path))
    n = 0
    while cap.read()[0]:
        n += 1
    cap.release()
    return n


def _frames_pyav(path: Path) -> int:
    """The frames FFmpeg (through PyAV: ffprobe's demuxer and decoder) decodes; raises on a damaged file."""
    import av

    with av.open(str(path)) as container:
        return sum(1 for _ in container.decode(video=0))


@pytest.mark.parametrize("n", [25, 47])
def test_a_video_killed_after_n_frames_plays_all_but_its_last_fragment(tmp_path, n):
    path = tmp_path / "annotated.mp4"
    done = _child(path, n, "kill")
    assert done.returncode == -signal.SIGKILL, done.stderr
    got = _frames_read(path)
    assert n - PER_FRAGMENT - DELAY <= got < n  # the old plain MP4: 0 (moov atom not found)
    assert got % PER_FRAGMENT == 0  # whole fragments, the last one ended cleanly
    assert _frames_pyav(path) == got


def test_a_video_cut_by_a_full_disk_plays_up_to_the_last_fragment_written(tmp_path):
    path = tmp_path / "annotated.mp4"
    done = _child(path, 200, "limit", limit=1_000_000)  # 160x120 noise: ~14 kB a frame, 71 written
    assert done.returncode == 0, done.stderr
    written, code = (int(v) for v in done.stdout.split())
    assert code == 27 and 2 * PER_FRAGMENT <= written < 200  # EFBIG
    assert os.path.getsize(path) == 1_000_000
    # the fragment cut by the limit may play in part (FFmpeg says its NAL units are cut, on stderr)
    assert _frames_read(path) >= written - PER_FRAGMENT - DELAY  # the old plain MP4: 0


def test_a_closed_video_is_whole_and_says_its_frame_count(tmp_path):
    path = tmp_path / "annotated.mp4"
    done = _child(path, 23, "close")
    assert done.returncode == 0, done.stderr
    assert b"moof" in path.read_bytes()  # fragmented
    cap = cv2.VideoCapture(str(path))
    assert cap.get(cv2.CAP_PROP_FRAME_COUNT) == 23
    assert _frames_read(path) == 23 == _frames_pyav(path)


def test_the_opencv_writer_still_writes_a_plain_mp4(tmp_path):
    """OpenCV's FFmpeg writer takes no container options: its MP4 is whole only once closed."""
    video = VideoOut(tmp_path / "v.mp4", FPS, encoder="opencv")
    for i in range(5):
        video.write(np.full((48, 64, 3), 40 * i, np.uint8), i / FPS)
    video.close()
    assert _frames_read(tmp_path / "v.mp4") == 5
