"""A video's ``time_s``: rounded to the microsecond, so that CSV and JSON read ``0.4``, not float noise.

Before, the times were the float arithmetic of OpenCV's ``CAP_PROP_POS_MSEC``
(itself ``pts x time_base x 1000``) divided by 1000, and written as Python's
``repr``: on MJPG AVIs written here by ``cv2.VideoWriter``, 25 fps frame 35 read
``1.4000000000000001``, 30 fps frame 111 ``3.6999999999999997`` and 10 fps frame 3
``0.30000000000000004``; at 29.97 fps 999 of 1000 times had 16 or 17 digits
(``0.0333667000333667``). An MKV's 1 ms timestamps came out as ``0.5670000000000001``.
Real files, OpenCV's real reader.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import math
from decimal import Decimal
from fractions import Fraction
from pathlib import Path

import cv2
import numpy as np
import pytest

from camrange.camera import Camera, Pinhole, Pose, save_camera
from camrange.measure.run import VideoOut
from camrange.measure.sources import TIME_DECIMALS, FrameClock, open_source


def _video(path: Path, fps: float, n_frames: int) -> Path:
    """A 64x48 MJPG video (AVI or MKV by the suffix) of black frames at *fps*."""
    out = cv2.VideoWriter(str(path), cv2.VideoWriter.fourcc(*"MJPG"), fps, (64, 48))
    for _ in range(n_frames):
        out.write(np.zeros((48, 64, 3), np.uint8))
    out.release()
    return path


def _decimals(t: float) -> int:
    """Decimals of *t* as written (``repr``, which CSV and JSON both use)."""
    return max(0, -int(Decimal(repr(t)).as_tuple().exponent))


def _rate(path: Path) -> Fraction:
    """The container's frame rate as a fraction (OpenCV's writer stores 29.97 as 2997/100)."""
    return Fraction(cv2.VideoCapture(str(path)).get(cv2.CAP_PROP_FPS)).limit_denominator(100_000)


# (fps, frames, a frame whose time used to be noise, its time now)
AVI_CASES = [
    (30.0, 240, 111, 3.7),  # was 3.6999999999999997 (POS_MSEC 3699.9999999999995)
    (25.0, 60, 35, 1.4),  # was 1.4000000000000001
    (29.97, 60, 1, 0.033367),  # was 0.0333667000333667 (100/2997 s)
    (10.0, 20, 3, 0.3),  # was 0.30000000000000004
]


@pytest.mark.parametrize(("fps", "n_frames", "index", "time_s"), AVI_CASES)
def test_avi_times_are_the_containers_rounded_to_the_microsecond(tmp_path, fps, n_frames, index, time_s):
    video = _video(tmp_path / "v.avi", fps, n_frames)
    times = [f.time_s for f in open_source(video).frames()]
    assert len(times) == n_frames and times[index] == time_s and repr(times[index]) == repr(time_s)
    # the container's times (k / rate, exactly) to 6 decimals, and never more decimals than that
    rate = _rate(video)
    assert times == [round(float(Fraction(k) / rate), TIME_DECIMALS) for k in range(n_frames)]
    assert max(_decimals(t) for t in times) <= TIME_DECIMALS


def test_mkv_millisecond_timestamps_read_as_milliseconds(tmp_path):
    """MKV's time base is 1 ms: 17 / 30 s is stored as 567 ms, which OpenCV gave as 567.0000000000001."""
    times = [f.time_s for f in open_source(_video(tmp_path / "v.mkv", 30.0, 60)).frames()]
    assert times[17] == 0.567 and max(_decimals(t) for t in times) <= 3
    assert times == [round(k / 30, 3) for k in range(60)]  # 1000 k / 30 is never a half


def test_frame_clock_rounds_timestamps_and_rate_fallback_alike():
    clock = FrameClock(30.0)  # the container's timestamps, as OpenCV gives them
    assert [clock(ms) for ms in (0.0, 33.333333333333336, 3699.9999999999995)] == [0.0, 0.033333, 3.7]
    by_rate = FrameClock(10.0, timestamps=False)  # no timestamps: index / fps
    assert [by_rate(math.nan) for _ in range(4)] == [0.0, 0.1, 0.2, 0.3]  # 0.1 + 0.2 = 0.30000000000000004
    # the fallback adds the unrounded interval: rounding every step would drift (-1/3 us a frame
    # at 30 fps: 36 ms an hour); 100 000 frames land on 99 999 / 30 s to the microsecond
    long = FrameClock(30.0, timestamps=False)
    times = [long(math.nan) for _ in range(100_000)]
    assert times[-1] == round(99_999 / 30, TIME_DECIMALS) == 3333.3
    assert all(b > a for a, b in itertools.pairwise(times))
    # a timestamp that advances by less than the rounding is not advancing: one interval on
    tiny = FrameClock(10.0)
    assert [tiny(0.0), tiny(0.0004), tiny(100.0)] == [0.0, 0.1, 0.2]
    # a lost frame's time (a failed item), one interval after the last: rounded too
    assert by_rate.next_s() == 0.4 and FrameClock(10.0).next_s() == 0.0


def test_csv_and_json_write_the_same_clean_times(tmp_path, cli):
    video = _video(tmp_path / "v.avi", 25.0, 48)
    camera = save_camera(Camera(Pinhole(50.0, 50.0, 31.5, 23.5, 64, 48), Pose(1.5)), tmp_path / "cam.json")
    labels = tmp_path / "labels"  # one box per frame, so that every frame has a row
    labels.mkdir()
    for i in range(48):
        (labels / f"frame_{i:06d}.txt").write_text("0 0.5 0.7 0.2 0.4\n")
    args = ("measure", video, "--camera", camera, "--detector", f"labels:{labels}")
    code, out, err = cli(*args, "--csv")
    assert code == 0, err
    csv_times = [row["time_s"] for row in csv.DictReader(io.StringIO(out))]
    code, out, err = cli(*args, "--json")
    assert code == 0, err
    json_rows = [json.loads(line) for line in out.splitlines()]
    assert csv_times == [json.dumps(row["time_s"]) for row in json_rows]  # the same text
    assert csv_times[35] == "1.4" and csv_times[47] == "1.88"  # were 1.4000000000000001, 1.8800000000000003
    assert [float(t) for t in csv_times] == [round(k / 25, TIME_DECIMALS) for k in range(48)]


def test_annotated_video_pts_are_the_containers_times_in_ms(tmp_path):
    """The output video's pts, ``round(1000 time_s)``: the input's own times to the ms, as before.

    The rounding to the microsecond moves a time by at most 0.5 us, so a pts changes only
    where the input time is exactly half a millisecond (a 30000/1001 fps MP4's frame 15,
    500.5 ms): there the old value depended on the float noise, and either is as near.
    None of these rates has such a frame.
    """
    pytest.importorskip("av", reason="PyAV (camrange[video]) not installed")
    import av

    for fps in (30.0, 25.0, 29.97):
        video = _video(tmp_path / f"{fps}.avi", fps, 90)
        source = open_source(video)
        out = VideoOut(tmp_path / f"{fps}.mp4", source.fps, encoder="pyav")
        for frame in source.frames():
            assert frame.image is not None
            out.write(frame.image, frame.time_s)
        out.close()
        with av.open(str(tmp_path / f"{fps}.mp4")) as container:
            stream = container.streams.video[0]
            assert stream.time_base is not None
            pts_ms = sorted(
                p.pts * stream.time_base * 1000 for p in container.demux(stream) if p.pts is not None
            )
        rate = _rate(video)
        assert pts_ms == [round(Fraction(1000 * k) / rate) for k in range(90)], fps
