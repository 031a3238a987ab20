"""The frame a cut video's end falls in, told by the file's own tables, is not measured.

Real files, cut with plain file operations, read by OpenCV's real FFmpeg reader
(measured with OpenCV 5.1, PyAV 18.1 writing the MP4s and the FFmpeg AVI):

- an AVI cut 10 % or more into a frame's JPEG data: FFmpeg decodes what is there,
  grey below the cut, and the reads go on to the end; the frame was measured as
  a good one, in silence (the cut said, if at all, at the next frame);
- a faststart MP4 (``moov`` before ``mdat``, phones' layout) cut in its last frame
  or two: silent, by the time rule's slack of 2.5 frame intervals, a partial
  last frame measured;
- an FFmpeg AVI with an empty chunk for a dropped frame (no read returns it),
  cut in its index after the frames: every frame read whole, yet said as
  ``frame 10 of a claimed 11 could not be decoded (truncated video?)``, exit 1.

The frames' places come from the writers' side: the JPEG start markers of the
AVI's frames, the packets' positions and sizes as PyAV's demuxer gives them.
A sweep of such cuts (every frame of 12-frame files, 0 %, 15 %, 50 %, 95 % into
it and 4 bytes before it; OpenCV's and FFmpeg's MJPEG AVIs, MPEG-4 and H.264 MP4
and MOV with and without B-frames and audio) found the frame named always the
first that reads different from the whole file's, or past the reads' end.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from camrange.camera import Camera, Pinhole, Pose, save_camera
from camrange.errors import CamrangeError
from camrange.measure.sources import open_source
from tests.conftest import write_mjpg

N = 20  # frames of the AVIs (OpenCV's MJPG writer, 64x48 at 10 fps)
N_MP4 = 12  # frames of the MP4s (25 fps)


def cut_short(frame: int, claimed: int) -> str:
    """The failure said for a frame the file's end cuts into (read, not measured)."""
    return (
        f"frame {frame} of a claimed {claimed} could not be decoded "
        "(the file ends before its data does: truncated video?); stopping there"
    )


def lost(frame: int, claimed: int) -> str:
    """The failure said, as before, where the reads end short of a cut file's claimed frames."""
    return f"frame {frame} of a claimed {claimed} could not be decoded (truncated video?); stopping there"


def _starts(data: bytes, n: int = N) -> list[int]:
    """Offsets of an MJPEG AVI's frames' JPEG data (their SOI markers)."""
    starts = [i for i in range(len(data) - 2) if data[i : i + 3] == b"\xff\xd8\xff"]
    assert len(starts) == n
    return starts


def _avi(tmp_path: Path) -> Path:
    return write_mjpg(tmp_path / "clean.avi", N, (64, 48))


def _cut(clean: Path, path: Path, end: int) -> Path:
    path.write_bytes(clean.read_bytes()[:end])
    return path


def _said(path: Path, stride: int = 1) -> tuple[list[int], list[tuple[int, str]]]:
    """The frames measured (indices) and the failures (index, error) of a video."""
    frames = list(open_source(path, stride=stride).frames())
    return [f.index for f in frames if f.image is not None], [(f.index, f.error) for f in frames if f.error]


def _reads(path: Path) -> list[np.ndarray]:
    """Every image OpenCV's reads return, up to the first failed read."""
    cap = cv2.VideoCapture(str(path))
    images = []
    while True:
        ok, image = cap.read()
        if not ok:
            return images
        images.append(image)


@pytest.mark.parametrize("fraction", [0.2, 0.5, 0.9])
def test_an_avi_cut_partway_into_its_last_frame_does_not_measure_it(tmp_path, fraction):
    """FFmpeg returns frame 19 from what is there of it: it was measured, and nothing said."""
    clean = _avi(tmp_path)
    starts = _starts(clean.read_bytes())
    video = _cut(clean, tmp_path / "v.avi", starts[N - 1] + int(fraction * (starts[1] - starts[0])))
    images, whole = _reads(video), _reads(clean)
    assert len(images) == N and not np.array_equal(images[-1], whole[-1])  # read, and not the frame
    assert all(np.array_equal(a, b) for a, b in zip(images[:-1], whole[:-1], strict=True))
    assert _said(video) == (list(range(N - 1)), [(19, cut_short(19, N))])


def test_an_avi_cut_in_its_middle_stops_at_that_frame_whatever_the_stride(tmp_path):
    """It was measured and the cut said at frame 11; --stride 4 measured frames 0, 4 and 8 only."""
    clean = _avi(tmp_path)
    starts = _starts(clean.read_bytes())
    video = _cut(clean, tmp_path / "v.avi", (starts[10] + starts[11]) // 2)
    assert _said(video) == (list(range(10)), [(10, cut_short(10, N))])
    assert _said(video, stride=4) == ([0, 4, 8], [(10, cut_short(10, N))])


@pytest.mark.parametrize(
    ("where", "said"),
    [
        ("chunk", [(19, lost(19, N))]),  # at frame 19's '00dc' chunk header: no data of it read
        ("data", [(19, lost(19, N))]),  # its header there, its data not
        ("index", []),  # in the index after the frames (idx1): every frame whole
    ],
)
def test_an_avi_cut_where_no_frame_is_read_in_part_says_what_it_did(tmp_path, where, said):
    """Guards: these ends read as before (the first two a cut, the last whole)."""
    clean = _avi(tmp_path)
    data = clean.read_bytes()
    end = {"chunk": _starts(data)[-1] - 8, "data": _starts(data)[-1], "index": data.find(b"idx1") + 40}
    video = _cut(clean, tmp_path / "v.avi", end[where])
    assert _said(video) == (list(range(N if where == "index" else N - 1)), said)


def _ffmpeg_avi(path: Path, pts: tuple[int, ...]) -> Path:
    """An MJPEG AVI from FFmpeg's muxer (PyAV): a gap in *pts* writes an empty '00dc' chunk."""
    av = pytest.importorskip("av")
    rng = np.random.default_rng(0)
    with av.open(str(path), "w") as container:
        stream = container.add_stream("mjpeg", rate=25)
        stream.width, stream.height, stream.pix_fmt = 64, 48, "yuvj420p"
        for t in pts:
            image = rng.integers(0, 255, (48, 64, 3), dtype=np.uint8)
            frame = av.VideoFrame.from_ndarray(image, format="bgr24")
            frame.pts = t
            for packet in stream.encode(frame):
                container.mux(packet)
        for packet in stream.encode():
            container.mux(packet)
    return path


GAP = (0, 1, 2, 3, 5, 6, 7, 8, 9, 10)  # frame 4 dropped: 11 chunks, the fifth empty; 10 reads


def test_an_ffmpeg_avi_cut_in_its_index_is_silent(tmp_path, cli):
    """Its 10 frames all read whole: it failed ``frame 10 of a claimed 11 ... (truncated video?)``, exit 1."""
    clean = _ffmpeg_avi(tmp_path / "gap.avi", GAP)
    data = clean.read_bytes()
    video = _cut(clean, tmp_path / "v.avi", data.find(b"idx1") + 8 + 16 * 3)  # 3 of its 11 entries
    source = open_source(video)
    assert source.n_frames == 11
    assert _said(video) == (list(range(10)), [])
    camera = save_camera(Camera(Pinhole(60.0, 60.0, 31.5, 23.5, 64, 48), Pose(1.5)), tmp_path / "cam.json")
    code, _, err = cli("measure", video, "--camera", camera, "--detector", "synth:", "--out", tmp_path / "o")
    assert code == 0 and "skipped" not in err and "warning" not in err, err


def test_an_ffmpeg_avi_with_an_empty_chunk_is_cut_at_the_frame_the_reads_number(tmp_path):
    """The empty chunk is no read's frame: the 9th chunk holds the 8th frame read (index 7).

    Cut halfway into it, frames 0 to 6 read as in the whole file and frame 7 is
    named (it was measured, grey below the cut, and frame 8 said as lost).
    """
    clean = _ffmpeg_avi(tmp_path / "gap.avi", GAP)
    data = clean.read_bytes()
    starts = _starts(data, len(GAP))  # the empty chunk has no JPEG: 10 starts for 11 chunks
    video = _cut(clean, tmp_path / "v.avi", (starts[7] + starts[8]) // 2)
    images, whole = _reads(video), _reads(clean)
    assert len(images) == 8 and all(np.array_equal(a, b) for a, b in zip(images[:7], whole[:7], strict=True))
    assert not np.array_equal(images[7], whole[7])
    assert _said(video) == (list(range(7)), [(7, cut_short(7, 11))])


def _mp4(path: Path, codec: str = "mpeg4", b_frames: int = 0, movflags: str = "faststart") -> Path:
    """A 12-frame MP4 of random 64x48 frames from PyAV (FFmpeg's muxer), its layout by *movflags*."""
    av = pytest.importorskip("av")
    if codec not in av.codecs_available:
        pytest.skip(f"PyAV's FFmpeg has no {codec} encoder")
    rng = np.random.default_rng(0)
    with av.open(str(path), "w", options={"movflags": movflags} if movflags else {}) as container:
        stream = container.add_stream(codec, rate=25)
        stream.width, stream.height, stream.pix_fmt = 64, 48, "yuv420p"
        if b_frames:
            stream.codec_context.max_b_frames = b_frames
        for _ in range(N_MP4):
            image = rng.integers(0, 255, (48, 64, 3), dtype=np.uint8)
            for packet in stream.encode(av.VideoFrame.from_ndarray(image, format="bgr24")):
                container.mux(packet)
        for packet in stream.encode():
            container.mux(packet)
    return path


def _samples(path: Path) -> list[tuple[int, int]]:
    """The video samples' (offset, size) in decoding order, by PyAV's demuxer."""
    import av

    with av.open(str(path)) as container:
        packets = container.demux(container.streams.video[0])
        return [(p.pos, p.size) for p in packets if p.size and p.pos is not None]


@pytest.mark.parametrize(
    ("sample", "fraction", "measured", "said"),
    [
        (11, 0.5, 11, [(11, cut_short(11, N_MP4))]),  # frame 11 read from half its data: measured
        (11, 0.0, 11, [(11, cut_short(11, N_MP4))]),  # frame 11 none of it: 11 of 12 frames, silent
        (6, 0.5, 6, [(6, cut_short(6, N_MP4))]),  # said at frame 7 once frame 6 was measured
    ],
)
def test_a_faststart_mp4_cut_in_a_frame_says_so(tmp_path, cli, sample, fraction, measured, said):
    clean = _mp4(tmp_path / "clean.mp4")
    offset, size = _samples(clean)[sample]
    video = _cut(clean, tmp_path / "v.mp4", offset + int(fraction * size))
    assert _said(video) == (list(range(measured)), said)
    camera = save_camera(Camera(Pinhole(60.0, 60.0, 31.5, 23.5, 64, 48), Pose(1.5)), tmp_path / "cam.json")
    code, _, err = cli("measure", video, "--camera", camera, "--detector", "synth:", "--out", tmp_path / "o")
    assert code == 1 and f"skipped {video}#{said[0][0]}: {said[0][1]}" in err, err


def test_a_faststart_mp4_with_b_frames_is_cut_in_display_order(tmp_path):
    """Its last sample (decoding order) is B-frame 10, shown before P-frame 11 (the sample before it).

    Cut in it, the reads return frames 0 to 9 as in the whole file, then P-frame 11
    in place of frame 10 (``ctts`` puts it there): frame 10 is named, at any stride.
    """
    clean = _mp4(tmp_path / "clean.mp4", b_frames=2)
    offset, size = _samples(clean)[-1]
    video = _cut(clean, tmp_path / "v.mp4", offset + size // 2)
    images, whole = _reads(video), _reads(clean)
    assert all(np.array_equal(a, b) for a, b in zip(images[:10], whole[:10], strict=True))
    assert _said(video) == (list(range(10)), [(10, cut_short(10, N_MP4))])
    assert _said(video, stride=4) == ([0, 4, 8], [(10, cut_short(10, N_MP4))])


@pytest.mark.parametrize("movflags", ["faststart", ""])  # moov before the frames, and after (the default)
def test_a_whole_mp4_is_silent(tmp_path, movflags):
    """A guard, as the sweep's 1,090 clean videos: whole files say nothing."""
    assert _said(_mp4(tmp_path / "v.mp4", movflags=movflags)) == (list(range(N_MP4)), [])


def test_an_mp4_cut_in_its_moov_does_not_open(tmp_path):
    """A guard: a cut ``moov`` (the sample tables) is no video, as before."""
    with pytest.raises(CamrangeError, match="cannot open video"):
        open_source(_cut(_mp4(tmp_path / "clean.mp4"), tmp_path / "m.mp4", 200))


@pytest.mark.parametrize("movflags", ["faststart", "", "frag_keyframe+empty_moov"])
def test_an_mp4_is_told_cut_only_when_its_tables_say_so(tmp_path, movflags):
    """Whole files, and fragments (``moof``: not told), keep the time rule: ``whole`` None, no cut frame.

    Cut in its last frame, a faststart file is told cut there; one whose ``moov``
    follows the frames (FFmpeg's default layout) loses it and does not open.
    """
    clean = _mp4(tmp_path / "clean.mp4", movflags=movflags)
    source = open_source(clean)
    assert (source.whole, source.cut_frame) == (None, None)
    offset, size = _samples(clean)[-1]
    video = _cut(clean, tmp_path / "v.mp4", offset + size // 2)
    if not movflags:
        with pytest.raises(CamrangeError, match="cannot open video"):
            open_source(video)
        return
    source = open_source(video)
    told = (False, N_MP4 - 1) if movflags == "faststart" else (None, None)
    assert (source.whole, source.cut_frame) == told


@pytest.mark.parametrize("codec", ["libx264", "mpeg4"])
def test_no_frame_after_a_cut_is_measured_under_another_number(tmp_path, codec):
    """Every cut of a B-frame MP4: each frame measured is the whole file's frame of the same number.

    When the read of the frame the end cuts into failed (H.264 with B-frames), the reads went
    on: a frame shown later but stored earlier decoded, one number early (frame 27's picture as
    frame 26; sweep S1 found it at half of 150 cuts of such a file). The end is that frame.
    """
    clean = _mp4(tmp_path / "clean.mp4", codec=codec, b_frames=2)
    whole = _reads(clean)
    samples = _samples(clean)
    for offset, size in samples[len(samples) // 2 :]:
        for fraction in (0.0, 0.3, 0.7):
            video = _cut(clean, tmp_path / "v.mp4", offset + int(fraction * size))
            frames = list(open_source(video).frames())
            for f in frames:
                if f.image is not None:
                    assert np.array_equal(f.image, whole[f.index]), (offset, fraction, f.index)
            assert frames[-1].image is None and "truncated video" in frames[-1].error


def test_a_corrupt_frame_just_before_a_cut_is_not_said_lost_to_it(tmp_path):
    """A read failing within the reorder window before the cut frame: its data is in the file, so the
    message says corrupt or held back, not that the file ends before it (sweep S2)."""
    clean = _mp4(tmp_path / "clean.mp4", codec="libx264", b_frames=2)
    samples = _samples(clean)
    data = bytearray(clean.read_bytes())
    offset, size = samples[6]
    data[offset + size // 4 : offset + 3 * size // 4] = bytes(
        255 - b for b in data[offset + size // 4 : offset + 3 * size // 4]
    )
    cut_at = samples[9][0] + samples[9][1] // 2
    video = tmp_path / "v.mp4"
    video.write_bytes(bytes(data[:cut_at]))
    frames = list(open_source(video).frames())
    last = frames[-1]
    assert last.image is None and last.error.endswith("truncated video?); stopping there")
    assert last.index < open_source(video).cut_frame == 9  # the decoder gave up before the cut frame
    assert "(corrupt, or held back by its decoder for frame 9, which the file's end cuts into" in last.error
    whole = _reads(clean)
    assert all(np.array_equal(f.image, whole[f.index]) for f in frames if f.image is not None and f.index < 6)
