"""A video with corrupt frames in the middle (or last): reported one by one, the rest measured.

A corrupt MJPEG frame fails its own read in OpenCV's FFmpeg backend, and the
next read goes on with the frame after it; at the end of a file (or a cut)
every read fails. Real files, OpenCV's real decoder.
"""

from __future__ import annotations

import csv
import io
import os
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from camrange.camera import Camera, Pinhole, Pose, save_camera
from camrange.measure.sources import MAX_UNDECODABLE_FRAMES, FrameClock, open_source
from tests.conftest import write_mjpg

N_FRAMES = 12
#: How failures that reach the file's end say it: the file may end partway into the last of them
#: (an AVI cut through a frame's JPEG header holds that part, which fails as a corrupt frame does).
AT_END_OF_IT = "(corrupt, or the file ends partway into it?)"
AT_END_OF_11 = "(corrupt, or the file ends partway into frame 11?)"
SHORT_OF_12 = "and the video ends there, short of a claimed 12 frames (corrupt, or truncated video?)"
#: An AVI whose RIFF chunks, or an MKV whose Segment, end where the file does is whole: its
#: failed last frames are corrupt.
WHOLE = "(corrupt?)"


def _video(path: Path, n_frames: int = N_FRAMES) -> Path:
    """A 160x120 MJPG video at 10 fps of distinct random frames."""
    return write_mjpg(path, n_frames, (160, 120))


def _corrupt(clean: Path, path: Path, bad: tuple[int, ...], n_frames: int = N_FRAMES) -> Path:
    """A copy of *clean* whose frames *bad* lose their JPEG header and the start of their data."""
    data = bytearray(clean.read_bytes())
    starts = [i for i in range(len(data) - 2) if data[i : i + 3] == b"\xff\xd8\xff"]  # JPEG SOI
    assert len(starts) == n_frames
    for k in bad:
        data[starts[k] : starts[k] + 600] = bytes(600)
    path.write_bytes(bytes(data))
    return path


@pytest.fixture
def clean(tmp_path: Path) -> Path:
    return _video(tmp_path / "clean.avi")


def test_a_corrupt_frame_is_a_failed_item_and_the_video_goes_on(tmp_path, clean):
    frames = list(open_source(_corrupt(clean, tmp_path / "v.avi", (5,))).frames())
    assert [f.index for f in frames] == list(range(N_FRAMES))  # frame 5 is there, as a failure
    bad = frames[5]
    assert bad.image is None and bad.error == "frame 5 could not be decoded (corrupt?)"
    assert bad.source.endswith("v.avi#5")
    # the frames after it keep their own index, time (10 fps) and pixels
    reference = {f.index: f.image for f in open_source(clean).frames()}
    good = [f for f in frames if f.image is not None]
    assert len(good) == N_FRAMES - 1
    assert all(np.array_equal(f.image, reference[f.index]) for f in good)
    assert [f.time_s for f in good] == pytest.approx([i / 10 for i in range(N_FRAMES) if i != 5])


def test_corrupt_frames_in_a_row_are_one_item(tmp_path, clean):
    frames = list(open_source(_corrupt(clean, tmp_path / "v.avi", (4, 5, 6))).frames())
    failed = [f for f in frames if f.image is None]
    assert [(f.index, f.error) for f in failed] == [(4, "frames 4 to 6 could not be decoded (corrupt?)")]
    assert [f.index for f in frames if f.image is not None] == [0, 1, 2, 3, 7, 8, 9, 10, 11]


def test_with_a_stride_only_a_corrupt_frame_that_was_wanted_is_reported(tmp_path, clean):
    skipped_anyway = _corrupt(clean, tmp_path / "a.avi", (5,))
    frames = list(open_source(skipped_anyway, stride=4).frames())
    assert [(f.index, f.image is not None) for f in frames] == [(0, True), (4, True), (8, True)]
    wanted = _corrupt(clean, tmp_path / "b.avi", (8,))
    frames = list(open_source(wanted, stride=4).frames())
    assert [(f.index, f.error) for f in frames] == [
        (0, ""),
        (4, ""),
        (8, "frame 8 could not be decoded (corrupt?)"),
    ]


def test_corrupt_frames_up_to_the_end_are_corrupt_not_a_cut(tmp_path, clean):
    """Their data is in the file (the reader holds each one's packet), and the file ends after them.

    They were said as a cut (``frame 9 of a claimed 12 could not be decoded (truncated
    video?); stopping there``): nothing decodes after them, and the 2.5
    intervals of slack for an MKV's estimated count are less than 3 frames.
    """
    frames = list(open_source(_corrupt(clean, tmp_path / "v.avi", (9, 10, 11))).frames())
    assert [f.index for f in frames] == list(range(10))
    assert frames[-1].image is None
    assert frames[-1].error == f"frames 9 to 11 could not be decoded {WHOLE}"
    assert frames[-1].time_s == pytest.approx(0.9)


def test_every_frame_corrupt_is_no_frame_decoded(tmp_path, clean):
    frames = list(open_source(_corrupt(clean, tmp_path / "v.avi", tuple(range(N_FRAMES)))).frames())
    assert [(f.index, f.error) for f in frames] == [(0, "no frame could be decoded (empty or unreadable?)")]


def test_reads_stop_after_max_undecodable_frames_in_a_row():
    """At the end of a file every read fails: the reader gives up after the bound, it does not spin."""

    class EndlessFailures:
        reads = 0

        def isOpened(self) -> bool:
            return True

        def read(self) -> tuple[bool, None]:
            self.reads += 1
            return False, None

        def get(self, _prop: int) -> float:
            return 0.0

        def release(self) -> None:
            pass

    from camrange.measure import sources

    cap = EndlessFailures()
    source = sources._Video("video", "x.avi", 10, 10.0, target="x.avi", opened=sources._Opened(cap))  # type: ignore[arg-type]
    frames = list(source.frames())
    assert cap.reads == MAX_UNDECODABLE_FRAMES
    assert [f.error for f in frames] == ["no frame could be decoded (empty or unreadable?)"]


def test_frame_clock_fallback_counts_the_frames_lost():
    """Without usable timestamps the frame after a lost stretch is one interval per lost frame later."""
    clock = FrameClock(10.0, timestamps=False)
    assert [clock(0.0), clock(100.0)] == [0.0, pytest.approx(0.1)]
    clock.skip(2)
    assert clock(200.0) == pytest.approx(0.4)
    assert clock(300.0) == pytest.approx(0.5)  # counted once
    first_lost = FrameClock(10.0, timestamps=False)  # frames lost before the first one decoded
    first_lost.skip(3)
    assert [first_lost(0.0) for _ in range(4)] == pytest.approx([0.3, 0.4, 0.5, 0.6])


def test_corrupt_first_frames_keep_the_times_of_the_frames_after_them(tmp_path, clean):
    """The first frame decoded is not the video's first: its time counts the frames lost before it."""
    frames = list(open_source(_corrupt(clean, tmp_path / "v.avi", (0, 1, 2))).frames())
    assert [(f.index, f.error) for f in frames[:1]] == [(0, "frames 0 to 2 could not be decoded (corrupt?)")]
    assert [f.index for f in frames[1:]] == list(range(3, N_FRAMES))
    assert [f.time_s for f in frames[1:]] == pytest.approx([i / 10 for i in range(3, N_FRAMES)])


def test_cli_measure_csv_stays_clean_and_the_corrupt_frame_is_reported(tmp_path, clean):
    """FFmpeg logs a corrupt MJPEG frame as fatal and OpenCV prints it on stdout: not in the rows.

    A subprocess, because OpenCV's FFmpeg log callback writes to the process's
    own stdout (file descriptor 1), which an in-process runner does not capture.
    """
    video = _corrupt(clean, tmp_path / "v.avi", (5,))
    camera = tmp_path / "cam.json"
    save_camera(Camera(Pinhole(100.0, 100.0, 79.5, 59.5, 160, 120), Pose(1.5)), camera)
    labels = tmp_path / "labels"  # one box per frame, so that every frame has a row
    labels.mkdir()
    for i in range(N_FRAMES):
        (labels / f"frame_{i:06d}.txt").write_text("0 0.5 0.7 0.2 0.4\n")
    env = {k: v for k, v in os.environ.items() if not k.startswith("OPENCV_")}
    args = [sys.executable, "-m", "camrange", "measure", str(video), "--camera", str(camera)]
    done = subprocess.run(
        [*args, "--detector", f"labels:{labels}", "--csv"], capture_output=True, text=True, env=env
    )
    assert done.returncode == 1, done.stderr
    assert f"skipped {video}#5: frame 5 could not be decoded (corrupt?)" in done.stderr
    assert "OPENCV" not in done.stdout + done.stderr and "JPEG" not in done.stdout + done.stderr
    rows = list(csv.reader(io.StringIO(done.stdout)))
    assert rows and rows[0][0] == "frame"  # a header and nothing that is not a row
    assert all(len(r) == len(rows[0]) for r in rows)


def test_a_corrupt_stretch_longer_than_the_bound_is_read_through(tmp_path, monkeypatch, clean):
    """Each corrupt MJPEG frame's data is held by the reader: the file goes on after the bound.

    With the bound at 3 the four corrupt frames ended the run (``frames 4 to 6
    of a claimed 12 could not be decoded (truncated video, or 3 corrupt frames in a
    row?); stopping there``), frames 8 to 11 lost; so did 100 corrupt frames
    at the real bound.
    """
    from camrange.measure import sources

    monkeypatch.setattr(sources, "MAX_UNDECODABLE_FRAMES", 3)
    frames = list(open_source(_corrupt(clean, tmp_path / "v.avi", (4, 5, 6, 7))).frames())
    assert [(f.index, f.error) for f in frames if f.image is None] == [
        (4, "frames 4 to 7 could not be decoded (corrupt?)")
    ]
    assert [f.index for f in frames if f.image is not None] == [0, 1, 2, 3, 8, 9, 10, 11]


def test_more_corrupt_frames_in_a_row_than_the_bound_at_its_real_value(tmp_path):
    n, bad = MAX_UNDECODABLE_FRAMES + 30, range(5, MAX_UNDECODABLE_FRAMES + 25)
    video = _corrupt(_video(tmp_path / "long.avi", n), tmp_path / "v.avi", tuple(bad), n)
    frames = list(open_source(video).frames())
    assert [(f.index, f.error) for f in frames if f.image is None] == [
        (5, f"frames 5 to {bad[-1]} could not be decoded (corrupt?)")
    ]
    assert len([f for f in frames if f.image is not None]) == n - len(bad)  # the last 5 too


def test_a_stretch_longer_than_the_bound_without_held_data_is_said_as_either(monkeypatch):
    """Failed reads that hold no frame's data (a non-key frame's codec, a cut) still end the reads."""
    from camrange.measure import sources

    monkeypatch.setattr(sources, "MAX_UNDECODABLE_FRAMES", 3)
    cap = _Capture(4, 0)  # 4 good frames, then reads that fail holding nothing
    source = sources._Video("video", "x.avi", 12, 10.0, target="x.avi", opened=sources._Opened(cap))  # type: ignore[arg-type]
    frames = list(source.frames())
    assert [f.index for f in frames] == [0, 1, 2, 3, 4]
    assert frames[-1].error == (
        "frames 4 to 6 of a claimed 12 could not be decoded (truncated video, or 3 corrupt frames "
        "in a row?); stopping there"
    )


# A corrupt last frame. It used to be taken for the end: a capture one frame short of its
# claimed count is within the 2.5 intervals of slack that an MKV's estimated count needs.
# What tells them apart: OpenCV's FFmpeg reader keeps the packet of a read that would not
# decode, and the end leaves none; CAP_PROP_LRF_HAS_KEY_FRAME, asked after a failed read,
# is 1 for a kept key frame's packet (every MJPEG frame is one) and 0 at the end. Measured
# with OpenCV 5.1 (libavcodec 63): 1 on the corrupt last frame of MJPG AVI, MKV and MOV
# files; 0 at the end of 323 clean files (MJPG, mp4v and XVID from OpenCV's writer, H.264
# with B-frames and AAC and MJPEG with AAC from PyAV; AVI, MKV, MP4, MOV) and of vfr.mkv,
# which claims 46 frames and holds 8. Where the decoder holds frames back (mp4v, H.264), a
# corrupt last frame fails in the flush at the end, with no packet kept: not told, as before.
# The frame count is no such signal: AVI's and MP4's come from the file's header and index,
# which editing tools and some writers leave a frame or more off (opencv/opencv#15569).


@pytest.mark.parametrize("suffix", [".avi", ".mkv", ".mov"])
def test_a_corrupt_last_frame_is_a_failed_item_and_a_clean_end_is_not(tmp_path, suffix):
    clean = _video(tmp_path / f"clean{suffix}")
    assert [f.error for f in open_source(clean).frames()] == [""] * N_FRAMES
    frames = list(open_source(_corrupt(clean, tmp_path / f"v{suffix}", (N_FRAMES - 1,))).frames())
    assert [f.index for f in frames] == list(range(N_FRAMES))
    last = frames[-1]
    said = WHOLE if suffix in (".avi", ".mkv") else AT_END_OF_IT  # a MOV's size tells nothing here
    assert last.image is None and last.error == f"frame {N_FRAMES - 1} could not be decoded {said}"
    assert last.source.endswith(f"v{suffix}#{N_FRAMES - 1}") and last.time_s == pytest.approx(1.1)
    assert all(f.image is not None for f in frames[:-1])


def test_a_corrupt_last_frame_is_reported_only_when_the_stride_wants_it(tmp_path, clean):
    video = _corrupt(clean, tmp_path / "v.avi", (N_FRAMES - 1,))
    assert [f.error for f in open_source(video, stride=4).frames()] == ["", "", ""]  # 0, 4, 8
    frames = list(open_source(video, stride=N_FRAMES - 1).frames())  # 0 and 11
    assert [(f.index, f.error) for f in frames] == [
        (0, ""),
        (11, f"frame 11 could not be decoded {WHOLE}"),
    ]


class _Capture:
    """A capture of *n_good* frames, then failed reads, the first *n_held* of them holding a packet."""

    def __init__(self, n_good: int, n_held: int) -> None:
        self.n_good, self.n_held, self.reads = n_good, n_held, 0

    def isOpened(self) -> bool:
        return True

    def read(self) -> tuple[bool, np.ndarray | None]:
        self.reads += 1
        ok = self.reads <= self.n_good
        return ok, np.zeros((2, 2, 3), np.uint8) if ok else None

    def get(self, prop: int) -> float:
        if prop == cv2.CAP_PROP_POS_MSEC:
            return 100.0 * (self.reads - 1)
        if prop == cv2.CAP_PROP_LRF_HAS_KEY_FRAME:
            return float(self.reads - self.n_good <= self.n_held)
        return 0.0

    def release(self) -> None:
        pass


ALL = MAX_UNDECODABLE_FRAMES  # every failed read holds the packet


@pytest.mark.parametrize(
    ("n_good", "claimed", "n_held", "errors"),
    [
        (11, 12, 1, [f"frame 11 could not be decoded {AT_END_OF_IT}"]),  # a corrupt last frame
        (11, None, 1, [f"frame 11 could not be decoded {AT_END_OF_IT}"]),  # no count at all
        (10, 12, 2, [f"frames 10 to 11 could not be decoded {AT_END_OF_11}"]),  # corrupt up to the end
        (
            9,
            12,
            1,
            ["frame 9 of a claimed 12 could not be decoded (truncated video?); stopping there"],
        ),  # a cut
        (
            7,
            12,
            2,
            ["frame 7 of a claimed 12 could not be decoded (truncated video?); stopping there"],
        ),  # both
        # held, then the end one frame short of an estimated count (within its slack): the held
        # frames named, none past them (the count may be a frame high)
        (10, 12, 1, [f"frame 10 could not be decoded, {SHORT_OF_12}"]),
        (9, 12, 2, [f"frames 9 to 10 could not be decoded, {SHORT_OF_12}"]),
        (9, 12, ALL, [f"frames 9 to 11 could not be decoded {AT_END_OF_11}"]),  # OpenCV 4: held past 12
        (11, 12, 0, []),  # the end: one frame short of an estimated count (MKV's slack)
        (12, 12, 0, []),  # the end, as claimed
        # OpenCV 4 stops reading one frame past an exact count (frame_number > nb_frames), its
        # last good frame's packet held on every read after: beyond the claimed frames, not corrupt
        (11, 10, ALL, []),
        (12, 12, ALL, []),
    ],
)
def test_a_held_packet_is_a_corrupt_frame_only_within_the_claimed_frames(n_good, claimed, n_held, errors):
    from camrange.measure import sources

    cap = _Capture(n_good, n_held)
    source = sources._Video("video", "x.avi", claimed, 10.0, target="x.avi", opened=sources._Opened(cap))  # type: ignore[arg-type]
    frames = list(source.frames())
    assert [f.error for f in frames if f.image is None] == errors
    assert len([f for f in frames if f.image is not None]) == n_good


def _measure_cli(cli, tmp_path: Path, video: Path) -> tuple[int, str]:
    """``camrange measure VIDEO --out DIR`` with a camera of the 160x120 test videos: (exit code, stderr)."""
    camera = save_camera(
        Camera(Pinhole(100.0, 100.0, 79.5, 59.5, 160, 120), Pose(1.5)), tmp_path / "cam.json"
    )
    code, _, err = cli(
        "measure", video, "--camera", camera, "--detector", "synth:", "--out", tmp_path / "out"
    )
    return code, err


def test_cli_measure_exits_1_on_a_corrupt_last_frame(tmp_path, cli, clean):
    video = _corrupt(clean, tmp_path / "v.avi", (N_FRAMES - 1,))
    code, err = _measure_cli(cli, tmp_path, video)
    assert code == 1, err
    assert f"skipped {video}#11: frame 11 could not be decoded {WHOLE}" in err


def _cut(clean: Path, path: Path, frame: int, extra_bytes: int = 0) -> Path:
    """A copy of *clean* that ends *extra_bytes* into frame *frame*'s JPEG data (a truly cut file)."""
    data = clean.read_bytes()
    starts = [i for i in range(len(data) - 2) if data[i : i + 3] == b"\xff\xd8\xff"]  # JPEG SOI
    assert len(starts) == N_FRAMES
    path.write_bytes(data[: starts[frame] + extra_bytes])
    return path


# A cut file and one whose last frames are corrupt fail the same reads; what tells them apart
# is whether the reader held the failed frames' data (CAP_PROP_LRF_HAS_KEY_FRAME) and where
# that leaves the file's end. Measured with OpenCV 5.1 (libavcodec 63), 12-frame MJPG files:
# corrupt last 1, 2 or 3 frames, the packet held on each of them (AVI, MKV, MOV alike); cut
# AVI and MKV files (every offset within 40 bytes of frames 9, 10 and 11's starts, and every
# 97th byte after), none held but for an AVI cut within its frame's first ~250 bytes (the JPEG
# header), whose part is held: one frame's data, then the end, short of the claimed count. A
# cut MOV (its index written last) does not open. So held frames then the end, by the claimed
# count, are corrupt; the end short of it, even after held frames, is a cut, said as before.


@pytest.mark.parametrize("suffix", [".avi", ".mkv", ".mov"])
def test_the_last_frames_corrupt_are_said_as_corrupt_in_any_container(tmp_path, suffix):
    clean = _video(tmp_path / f"clean{suffix}")
    for bad in [(10, 11), (9, 10, 11)]:
        frames = list(open_source(_corrupt(clean, tmp_path / f"v{suffix}", bad)).frames())
        assert [f.index for f in frames] == list(range(bad[0] + 1))
        said = WHOLE if suffix in (".avi", ".mkv") else AT_END_OF_11
        assert frames[-1].error == f"frames {bad[0]} to 11 could not be decoded {said}"
        assert all(f.image is not None for f in frames[:-1])


@pytest.mark.parametrize("suffix", [".avi", ".mkv"])
@pytest.mark.parametrize("extra_bytes", [0, 10, 300])  # at a frame's start, in its header, in its data
def test_a_cut_file_is_still_said_as_truncated(tmp_path, suffix, extra_bytes):
    clean = _video(tmp_path / f"clean{suffix}")
    frames = list(open_source(_cut(clean, tmp_path / f"t{suffix}", 8, extra_bytes)).frames())
    assert [f.index for f in frames] == list(range(9))
    # the part of frame 8 decodes, grey below what is there, where its data starts (AVI): its
    # chunk runs past the file's end, so it is not measured (it was, and frame 9 said as lost)
    cause = "the file ends before its data does: " if extra_bytes == 300 and suffix == ".avi" else ""
    assert frames[-1].error == (
        f"frame 8 of a claimed {N_FRAMES} could not be decoded ({cause}truncated video?); stopping there"
    )


def test_corrupt_frames_then_a_cut_are_said_as_the_cut(tmp_path, clean):
    """Frames 7 and 8 corrupt, the file cut at frame 9: where it stops is the news (one item, as before).

    With frame 8 good between, frames 6 and 7 are a corrupt stretch of their own.
    """
    n_bytes = len(_cut(clean, tmp_path / "t.avi", 9).read_bytes())  # the corruption keeps the offsets
    video = tmp_path / "v.avi"
    video.write_bytes(_corrupt(clean, tmp_path / "c.avi", (7, 8)).read_bytes()[:n_bytes])
    assert [(f.index, f.error) for f in open_source(video).frames() if f.image is None] == [
        (7, f"frame 7 of a claimed {N_FRAMES} could not be decoded (truncated video?); stopping there")
    ]
    video.write_bytes(_corrupt(clean, tmp_path / "c.avi", (6, 7)).read_bytes()[:n_bytes])
    assert [(f.index, f.error) for f in open_source(video).frames() if f.image is None] == [
        (6, "frames 6 to 7 could not be decoded (corrupt?)"),
        (9, f"frame 9 of a claimed {N_FRAMES} could not be decoded (truncated video?); stopping there"),
    ]


def test_with_a_stride_a_cut_is_said_and_corrupt_last_frames_only_when_wanted(tmp_path, clean):
    """--stride 4 wants 0, 4 and 8, all decoded in both files.

    Corrupt frames 9 to 11 are the frames' own fault, one by one, as in the
    middle: not reported when none was wanted. A cut at frame 9 is the file's:
    it holds fewer frames than it says (an interrupted recording or copy), so it
    is reported whatever the stride, as README's --stride section says.
    """
    corrupt = list(open_source(_corrupt(clean, tmp_path / "c.avi", (9, 10, 11)), stride=4).frames())
    assert [(f.index, f.error) for f in corrupt] == [(0, ""), (4, ""), (8, "")]
    cut = list(open_source(_cut(clean, tmp_path / "t.avi", 9), stride=4).frames())
    assert [(f.index, f.error) for f in cut] == [
        (0, ""),
        (4, ""),
        (8, ""),
        (9, f"frame 9 of a claimed {N_FRAMES} could not be decoded (truncated video?); stopping there"),
    ]
    wanted = _corrupt(clean, tmp_path / "w.avi", (7, 8, 9, 10, 11))
    frames = list(open_source(wanted, stride=4).frames())
    assert [(f.index, f.error) for f in frames] == [
        (0, ""),
        (4, ""),
        (7, f"frames 7 to 11 could not be decoded {WHOLE}"),
    ]


def test_cli_measure_says_corrupt_last_frames_as_corrupt(tmp_path, cli, clean):
    video = _corrupt(clean, tmp_path / "v.avi", (9, 10, 11))
    code, err = _measure_cli(cli, tmp_path, video)
    assert code == 1, err
    assert f"skipped {video}#9: frames 9 to 11 could not be decoded {WHOLE}" in err
    assert "truncated" not in err


def _zero_tail(clean: Path, path: Path, frame: int) -> Path:
    """A copy of *clean* zeroed from frame *frame*'s JPEG data to its end, same length (a crash)."""
    data = bytearray(clean.read_bytes())
    starts = [i for i in range(len(data) - 2) if data[i : i + 3] == b"\xff\xd8\xff"]  # JPEG SOI
    assert len(starts) == N_FRAMES
    data[starts[frame] :] = bytes(len(data) - starts[frame])
    path.write_bytes(bytes(data))
    return path


# A tail zeroed from frame 10's data on: the reader holds frame 10's data, and then, the
# container's next chunk header zeroed too, finds no more (OpenCV 5.1, AVI and MKV alike):
# 11 frames of the 12 claimed. Within the 2.5 intervals of slack that an MKV's estimated
# count needs, so it was said as frame 10 alone, corrupt, frame 11 lost in silence (before
# the held data was read, as a cut: "frame 10 of a claimed 12 could not be decoded (truncated video?)").


@pytest.mark.parametrize("suffix", [".avi", ".mkv"])
def test_a_zeroed_tail_says_every_frame_lost_up_to_the_count(tmp_path, suffix):
    clean = _video(tmp_path / f"clean{suffix}")
    video = _zero_tail(clean, tmp_path / f"z{suffix}", 10)
    said = (  # whole by its RIFF or Segment size (zeroed, not cut): corrupt
        f"frame 10 could not be decoded, and the video ends there, short of a claimed {N_FRAMES} "
        f"frames {WHOLE}"
    )
    frames = list(open_source(video).frames())
    assert [(f.index, f.error) for f in frames if f.image is None] == [(10, said)]
    assert [f.index for f in frames if f.image is not None] == list(range(10))
    assert frames[-1].time_s == pytest.approx(1.0)
    # a possible cut: said whatever the stride (4 wants 0, 4 and 8), as a cut is
    assert [(f.index, f.error) for f in open_source(video, stride=4).frames()] == [
        (0, ""),
        (4, ""),
        (8, ""),
        (10, said),
    ]


def test_cli_measure_says_a_zeroed_tail(tmp_path, cli, clean):
    video = _zero_tail(clean, tmp_path / "z.avi", 10)
    code, err = _measure_cli(cli, tmp_path, video)
    assert code == 1, err
    assert (
        f"skipped {video}#10: frame 10 could not be decoded, and the video ends there, short of a "
        f"claimed 12 frames {WHOLE}" in err
    )
