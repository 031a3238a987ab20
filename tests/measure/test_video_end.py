"""How a video's end is said: cut partway into its last frames, or a frame count that claims too many.

Real files from OpenCV's writer (MJPG, 64x48, 20 frames at 10 fps), cut or
patched with plain file operations, read by OpenCV's real FFmpeg reader.
Measured with OpenCV 5.1: an AVI's count is its header's (exact), an MKV's
is estimated from its duration (the Segment's ``Duration``, written at the
start, so a cut MKV still claims all 20); a cut through the last frame's
JPEG header leaves that part held (it fails as a corrupt frame does), a cut
further into an AVI's frame decodes what is there (grey below: the frame is
named as cut, not measured, by its chunk's size), a cut anywhere in an MKV's
last frame drops the frame.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest

from camrange.camera import Camera, Pinhole, Pose, save_camera
from camrange.measure.sources import open_source
from tests.conftest import write_mjpg

N = 20


def _video(path: Path) -> Path:
    return write_mjpg(path, N, (64, 48))


def _starts(data: bytes) -> list[int]:
    """Offsets of the frames' JPEG data (SOI markers)."""
    starts = [i for i in range(len(data) - 2) if data[i : i + 3] == b"\xff\xd8\xff"]
    assert len(starts) == N
    return starts


def _cut(clean: Path, path: Path, frame: int, fraction: float) -> Path:
    """*clean* cut *fraction* of a frame's length into frame *frame*."""
    data = clean.read_bytes()
    starts = _starts(data)
    path.write_bytes(data[: starts[frame] + int(fraction * (starts[1] - starts[0]))])
    return path


def _failures(path: Path) -> list[tuple[int, str]]:
    return [(f.index, f.error) for f in open_source(path).frames() if f.image is None]


@pytest.mark.parametrize("suffix", [".avi", ".mkv"])
def test_a_whole_file_ends_with_nothing_said(tmp_path, suffix):
    source = open_source(_video(tmp_path / f"v{suffix}"))
    assert [f.error for f in source.frames()] == [""] * N


def test_an_avi_cut_at_its_last_frame_is_said_as_cut(tmp_path):
    """Its RIFF chunk runs past the file's end: 19 frames of 20 is a cut (it ended in silence)."""
    video = _cut(_video(tmp_path / "clean.avi"), tmp_path / "v.avi", N - 1, 0.0)
    assert _failures(video) == [
        (19, "frame 19 of a claimed 20 could not be decoded (truncated video?); stopping there")
    ]


def test_an_avi_cut_through_the_last_frames_header_is_not_said_as_only_corrupt(tmp_path):
    """The header's part is held and fails as a corrupt frame does: it was said ``(corrupt?)``."""
    video = _cut(_video(tmp_path / "clean.avi"), tmp_path / "v.avi", N - 1, 0.01)
    assert _failures(video) == [
        (19, "frame 19 could not be decoded (corrupt, or the file ends partway into it?)")
    ]


def test_an_avi_cut_partway_into_its_second_last_frame_says_that_one_cut(tmp_path):
    """FFmpeg decodes frame 18's half, grey below: it was measured, and frame 19 said as missing."""
    video = _cut(_video(tmp_path / "clean.avi"), tmp_path / "v.avi", N - 2, 0.5)
    assert _failures(video) == [
        (
            18,
            "frame 18 of a claimed 20 could not be decoded (the file ends before its data does: "
            "truncated video?); stopping there",
        )
    ]


@pytest.mark.parametrize("fraction", [0.0, 0.5, 0.99])
def test_an_mkv_cut_in_its_last_frame_is_said_as_cut(tmp_path, fraction):
    """Its Segment runs past the file's end: cut (it was silent, a frame short of an estimated count)."""
    video = _cut(_video(tmp_path / "clean.mkv"), tmp_path / "v.mkv", N - 1, fraction)
    frames = list(open_source(video).frames())
    assert [f.index for f in frames if f.image is not None] == list(range(N - 1))
    assert [f.error for f in frames if f.error] == [
        "frame 19 of a claimed 20 could not be decoded (truncated video?); stopping there"
    ]


def _claim(clean: Path, path: Path, n_claimed: int) -> Path:
    """*clean* (an MKV) whose Segment Duration (EBML 0x4489, a float) claims *n_claimed* frames."""
    data = bytearray(clean.read_bytes())
    at = data.find(b"\x44\x89")
    size = data[at + 2] & 0x7F
    fmt = ">d" if size == 8 else ">f"
    (duration,) = struct.unpack(fmt, bytes(data[at + 3 : at + 3 + size]))
    data[at + 3 : at + 3 + size] = struct.pack(fmt, duration * n_claimed / N)
    path.write_bytes(bytes(data))
    return path


def test_a_whole_mkv_whose_duration_claims_a_frame_more_is_silent(tmp_path, cli):
    """As a clean MKV with an audio track a little longer than its video (sweep S2): exit 0, no word."""
    video = _claim(_video(tmp_path / "clean.mkv"), tmp_path / "v.mkv", N + 1)
    assert open_source(video).n_frames == N + 1
    assert _failures(video) == []
    camera = save_camera(Camera(Pinhole(60.0, 60.0, 31.5, 23.5, 64, 48), Pose(1.5)), tmp_path / "cam.json")
    code, _, err = cli("measure", video, "--camera", camera, "--detector", "synth:", "--out", tmp_path / "o")
    assert code == 0 and "warning" not in err, err


def test_an_mkv_claiming_a_frame_more_names_no_frame_past_its_own(tmp_path):
    """Its last frame corrupt: said as frame 19 and the end, not ``frames 19 to 20 of 21`` (no frame 20)."""
    clean = _video(tmp_path / "clean.mkv")
    data = bytearray(_claim(clean, tmp_path / "c.mkv", N + 1).read_bytes())
    last = _starts(bytes(data))[-1]
    data[last : last + 600] = bytes(600)  # its JPEG header and the start of its data
    video = tmp_path / "v.mkv"
    video.write_bytes(bytes(data))
    assert open_source(video).n_frames == N + 1
    assert _failures(video) == [
        (
            19,
            "frame 19 could not be decoded, and the video ends there, short of a claimed 21 frames "
            "(corrupt?)",  # whole by its Segment's size
        )
    ]


def test_a_bogus_frame_count_is_said_as_claimed(tmp_path):
    """An AVI whose header claims 2000 frames for its 20: the count is not stated as a fact."""
    data = bytearray(_video(tmp_path / "clean.avi").read_bytes())
    for chunk, offset in ((b"avih", 16), (b"strh", 32)):  # dwTotalFrames, the stream's dwLength
        at = data.find(chunk) + 8 + offset
        data[at : at + 4] = struct.pack("<I", 2000)
    video = tmp_path / "v.avi"
    video.write_bytes(bytes(data))
    assert _failures(video) == [
        (
            20,
            "frames 20 to 119 of a claimed 2000 could not be decoded (the file is whole: 100 corrupt "
            "frames in a row, or a frame count too high?); stopping there",
        )
    ]


def _damaged(clean: Path, path: Path, start: int, stop: int) -> Path:
    data = bytearray(clean.read_bytes())
    data[start:stop] = bytes(stop - start)
    path.write_bytes(bytes(data))
    return path


def test_a_whole_avi_that_reads_short_is_not_said_as_truncated(tmp_path):
    """Its RIFF chunk ends where the file does: not cut, whatever the reads (sweep S1 and S2).

    A zeroed '00dc' header (8 bytes before frame 10's JPEG data) hides that frame: 19 reads of
    20 and no failed one (an index's empty frame, FFmpeg's for a dropped frame, reads alike);
    zeros from frame 9's data through frame 10's header fail frame 9 and hide frame 10. Neither
    end is a cut: 'truncated video?' was said, and after the session's first AVI rule 'a
    damaged frame skipped?' of clean FFmpeg AVIs. The frames after a hidden one are numbered
    one early (README, Known limits).
    """
    clean = _video(tmp_path / "clean.avi")
    starts = _starts(clean.read_bytes())
    header = _damaged(clean, tmp_path / "h.avi", starts[10] - 8, starts[10])
    assert _failures(header) == []
    both = _damaged(clean, tmp_path / "b.avi", starts[9] + 50, starts[10] + 20)
    assert _failures(both) == [(9, "frame 9 could not be decoded (corrupt?)")]
    # cut at frame 19: its RIFF chunk runs past the file's end, so cut it is
    cut = _failures(_cut(clean, tmp_path / "c.avi", N - 1, 0.0))
    assert cut == [(19, "frame 19 of a claimed 20 could not be decoded (truncated video?); stopping there")]


def test_a_clean_ffmpeg_avi_with_an_empty_frame_is_silent(tmp_path):
    """FFmpeg's AVI muxer writes a 0-byte '00dc' chunk for a dropped frame (a gap in the times).

    Its index counts 11 frames for the 10 that read (sweep S2: `frame 10 of a claimed 11 could
    not be decoded (the file is whole: a damaged frame skipped?)`, exit 1, for a clean file).
    """
    av = pytest.importorskip("av")
    path = tmp_path / "gap.avi"
    with av.open(str(path), "w") as container:
        stream = container.add_stream("mjpeg", rate=25)
        stream.width, stream.height, stream.pix_fmt = 64, 48, "yuvj420p"
        for pts in (0, 1, 2, 3, 5, 6, 7, 8, 9, 10):  # frame 4 dropped
            frame = av.VideoFrame.from_ndarray(np.zeros((48, 64, 3), np.uint8), format="bgr24")
            frame.pts = pts
            for packet in stream.encode(frame):
                container.mux(packet)
        for packet in stream.encode():
            container.mux(packet)
    source = open_source(path)
    assert source.n_frames == 11
    frames = list(source.frames())
    assert len(frames) == 10 and all(f.image is not None for f in frames)


def test_a_whole_mkv_whose_audio_runs_past_its_video_is_silent(tmp_path):
    """OpenCV counts an MKV's frames from the whole file's duration, audio's included.

    31 frames at 25 fps with 0.5 s more of audio claim 44: `frame 31 of a claimed 44 could not
    be decoded (truncated video?)`, exit 1, for a clean file (sweep S2; from before this
    session). Its Segment ends where the file does: whole, and silent.
    """
    av = pytest.importorskip("av")
    path = tmp_path / "a.mkv"
    with av.open(str(path), "w") as container:
        video = container.add_stream("mjpeg", rate=25)
        video.width, video.height, video.pix_fmt = 64, 48, "yuvj420p"
        audio = container.add_stream("pcm_s16le", rate=8000)
        for k in range(31):
            frame = av.VideoFrame.from_ndarray(np.full((48, 64, 3), 8 * k, np.uint8), format="bgr24")
            frame.pts = k
            for packet in video.encode(frame):
                container.mux(packet)
        for packet in video.encode():
            container.mux(packet)
        samples = av.AudioFrame.from_ndarray(
            np.zeros((1, 8000 * 174 // 100), np.int16), format="s16", layout="mono"
        )
        samples.sample_rate, samples.pts = 8000, 0
        for packet in audio.encode(samples):
            container.mux(packet)
        for packet in audio.encode():
            container.mux(packet)
    source = open_source(path)
    assert source.n_frames is not None and source.n_frames > 31 + 2  # the duration's estimate, audio's
    frames = list(source.frames())
    assert len(frames) == 31 and all(f.image is not None for f in frames)
