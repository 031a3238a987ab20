"""``measure FOLDER --fps F``: a sequence of images gets its frames' times, and so its tracks' closing
speeds and times to contact; without it they are left empty, with one warning line. Before, a folder's
tracks took 1/30 s a frame in silence: KITTI's 10 fps sequences closed 3 times too fast (a fresh-user
walk of the README: track 5 of tracking 0001 at 30.3 m/s, time to contact 0.45 s for about 1.4 s)."""

from __future__ import annotations

import json
import math

import cv2
import numpy as np
import pytest

from camrange.camera import Camera, Pinhole, Pose, save_camera
from camrange.errors import CamrangeError
from camrange.measure.sources import open_source
from tests.conftest import write_mjpg

N = 8


@pytest.fixture(scope="module")
def sequence(tmp_path_factory):
    """A 640x480 camera 1.5 m up, and 8 images of one box whose bottom comes 0.02 of the height lower
    each frame (an object approaching: 4.4 m to 2.8 m by the ground-plane model)."""
    root = tmp_path_factory.mktemp("seq")
    camera = save_camera(Camera(Pinhole(300.0, 300.0, 319.5, 239.5, 640, 480), Pose(1.5)), root / "cam.json")
    images, labels = root / "in", root / "labels"
    images.mkdir()
    labels.mkdir()
    for k in range(N):
        cv2.imwrite(str(images / f"{k:06d}.png"), np.full((480, 640, 3), 90, np.uint8))
        (labels / f"{k:06d}.txt").write_text(f"0 0.5 {0.60 + 0.02 * k:.4f} 0.1 0.2\n")  # YOLO cx cy w h
    return camera, images, labels


def _rows(out: str) -> list[dict]:
    return [json.loads(line) for line in out.splitlines()]


def _measure(cli, sequence, *more):
    camera, images, labels = sequence
    return cli("measure", images, "--camera", camera, "--detector", f"labels:{labels}", "--json", *more)


def test_fps_gives_times_and_speeds(cli, sequence):
    code, out, err = _measure(cli, sequence, "--track", "--fps", "10")
    assert code == 0 and err == ""
    rows = _rows(out)
    assert [r["time_s"] for r in rows] == [k / 10 for k in range(N)]
    last = rows[-1]
    # closing: the position distances fall by 0.13-0.34 m a frame, 1.3-3.4 m/s at 10 fps
    assert 1.0 < last["closing_speed_m_s"] < 4.0
    assert last["time_to_contact_s"] == pytest.approx(last["distance_smoothed_m"] / last["closing_speed_m_s"])


def test_a_slower_rate_is_a_slower_approach(cli, sequence):
    """The same images taken at 5 images/s close about half as fast as at 10 (the filter's steps differ)."""
    fast = _rows(_measure(cli, sequence, "--track", "--fps", "10")[1])[-1]["closing_speed_m_s"]
    slow = _rows(_measure(cli, sequence, "--track", "--fps", "5")[1])[-1]["closing_speed_m_s"]
    assert slow == pytest.approx(fast / 2, rel=0.25)


def test_without_fps_the_speeds_are_empty_and_said(cli, sequence):
    code, out, err = _measure(cli, sequence, "--track")
    assert code == 0
    assert err.splitlines() == [
        f"camrange: warning: the images of {sequence[1]} have no times: closing_speed_m_s and "
        "time_to_contact_s are left empty; give --fps, the rate they were taken at (KITTI's: 10)"
    ]
    rows = _rows(out)
    assert all(r["time_s"] is None and r["track_id"] == 1 for r in rows)  # tracked all the same
    assert all(r["closing_speed_m_s"] is None and r["time_to_contact_s"] is None for r in rows)
    assert all(r["distance_smoothed_m"] is not None for r in rows)


def test_an_untracked_folder_needs_no_fps(cli, sequence):
    code, out, err = _measure(cli, sequence)
    assert code == 0 and err == ""
    assert all(r["track_id"] is None for r in _rows(out))


def test_a_stride_keeps_the_frames_times(sequence):
    source = open_source(sequence[1], stride=3, fps=10.0)
    assert source.fps == pytest.approx(10.0 / 3)  # the rate of the frames it yields, as a video's
    assert [(f.index, f.time_s) for f in source.frames()] == [(0, 0.0), (3, 0.3), (6, 0.6)]


@pytest.mark.parametrize("value", ["0", "-10", "nan", "inf", "1e6", "1e-100"])
def test_a_rate_that_is_none_is_refused(cli, sequence, value):
    """1e-100 overflowed the tracker's filter (a traceback, exit 1: sweep S1)."""
    code, _, err = _measure(cli, sequence, "--track", "--fps", value)
    assert code == 2
    assert err.splitlines()[-1].startswith(
        "camrange: error: --fps must be a number of images per second from 1e-06 to 100000, got "
    )


@pytest.mark.parametrize(
    ("value", "error", "said"),
    [
        (True, TypeError, "got bool True"),
        ("10", TypeError, "got str '10'"),
        (10**400, CamrangeError, "got inf"),  # an int beyond a float: OverflowError before
        (1e-7, CamrangeError, "got 1e-07"),
    ],
)
def test_the_api_names_a_bad_rate(sequence, value, error, said):
    with pytest.raises(error) as info:
        open_source(sequence[1], fps=value)
    assert str(info.value) == f"fps must be a number of images per second from 1e-06 to 100000, {said}"


def test_a_slow_time_lapse_is_a_rate_too(sequence):
    frames = list(open_source(sequence[1], fps=1e-6).frames())
    assert frames[1].time_s == 1e6 and frames[-1].time_s == (N - 1) * 1e6  # one image in 11.6 days


def test_missing_images_leave_their_gap_in_time(tmp_path, sequence):
    """Images named by frame numbers are timed by them: with 000002-3 missing, 000004 is at 0.4 s (it
    was said at 0.2 s, its place in the folder, and speeds across the gap came out 2x too high)."""
    gap = tmp_path / "gap"
    gap.mkdir()
    for k in (0, 1, 4, 5):
        (gap / f"{k:06d}.png").symlink_to(sequence[1] / f"{k:06d}.png")
    frames = list(open_source(gap, fps=10.0).frames())
    assert [(f.index, f.time_s) for f in frames] == [(0, 0.0), (1, 0.1), (2, 0.4), (3, 0.5)]


def test_images_not_named_by_numbers_are_timed_by_their_place(tmp_path, sequence):
    for folder, names in (("named", ("a", "b", "c")), ("unpadded", ("9", "10", "11"))):  # 10, 11, 9 by name
        (tmp_path / folder).mkdir()
        for k, name in enumerate(names):
            (tmp_path / folder / f"{name}.png").symlink_to(sequence[1] / f"{k:06d}.png")
        assert [f.time_s for f in open_source(tmp_path / folder, fps=10.0).frames()] == [0.0, 0.1, 0.2]


def test_fps_is_for_folders(cli, sequence, tmp_path):
    video = write_mjpg(tmp_path / "v.avi", 3, (640, 480), seed=0)
    code, _, err = cli("measure", video, "--camera", sequence[0], "--detector", "synth:", "--fps", "10")
    assert code == 2
    assert err.splitlines()[-1] == (
        f"camrange: error: --fps is for a folder of images: {video} is a video, which carries its own times"
    )
    image = next(sequence[1].iterdir())
    with pytest.raises(CamrangeError) as info:
        open_source(image, fps=10.0)
    assert str(info.value) == f"fps is for a folder of images: {image} is an image, which has no time to give"


def test_nan_time_is_kept_for_a_folder_without_fps(sequence):
    assert all(math.isnan(f.time_s) for f in open_source(sequence[1]).frames())


@pytest.mark.parametrize(
    "names",
    [
        [f"{1624538400000 + 33 * k}" for k in range(4)],  # ms timestamps, 33 ms apart: steps of 33
        [f"{1624538400000000000 + 100_000_000 * k}" for k in range(4)],  # ns timestamps
        ["0", "1", "2", "1" + "0" * 79],  # a gap of 10^79 frames overflowed the tracker's filter
        ["000000", "000033", "000066", "000099"],  # steps of 33: ms at 30 fps, not every 33rd frame
    ],
)
def test_names_that_are_no_frame_numbers_are_timed_by_their_place(tmp_path, sequence, names):
    """Numbers are frame numbers where their usual step is at most MAX_FRAME_STEP and no gap passes
    MAX_FRAME_GAP (sweep S2: ns timestamps gave times 10^7 s apart, speeds of 2e-7 m/s)."""
    folder = tmp_path / "named"
    folder.mkdir()
    for k, name in enumerate(names):
        (folder / f"{name}.png").symlink_to(sequence[1] / f"{k:06d}.png")
    assert [f.time_s for f in open_source(folder, fps=10.0).frames()] == [0.0, 0.1, 0.2, 0.3]


@pytest.mark.parametrize(
    ("numbers", "times"),
    [
        ((0, 2, 4, 6), [0.0, 0.2, 0.4, 0.6]),  # every 2nd frame kept: timed by place it was 0.1 apart (S3)
        ((1, 4, 7, 10), [0.0, 0.3, 0.6, 0.9]),
        ((0, 1, 2, 3, 1503, 1504), [0.0, 0.1, 0.2, 0.3, 150.3, 150.4]),  # a drop-out of 1,500 frames kept
    ],
)
def test_thinned_sequences_and_drop_outs_keep_their_times(tmp_path, sequence, numbers, times):
    folder = tmp_path / "thinned"
    folder.mkdir()
    for k, n in enumerate(numbers):
        (folder / f"{n:06d}.png").symlink_to(sequence[1] / f"{k % N:06d}.png")
    assert [f.time_s for f in open_source(folder, fps=10.0).frames()] == pytest.approx(times)
