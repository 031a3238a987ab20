"""Live sources: the newest-frame reader, and network streams read by OpenCV's real FFmpeg capture.

CI has no camera device; tests/measure/mjpeg_server.py serves a real MJPEG
stream over HTTP on localhost, paced like a camera (it skips the frames a slow
reader left no room for), and numbers each frame in its pixels, so that the
frames a reader gets can be aged against the stream's own progress.
"""

from __future__ import annotations

import json
import queue
import socket
import threading
import time

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from camrange.camera import save_camera
from camrange.errors import CamrangeError
from camrange.measure.latest import LatestFrame
from camrange.measure.run import measure_source
from camrange.measure.sources import open_source, redact_url
from camrange.measure.writers import open_writer
from tests.measure.mjpeg_server import MjpegServer, UdpMpegTs, frame_number, stamp
from tests.measure.test_measure import CAM, VFR_TIMES_S, FixedBoxes

# ---- LatestFrame on a source the test feeds by hand -------------------------------------


class Fed:
    """A source that yields what the test puts, ends on ``None`` and raises an exception put."""

    def __init__(self) -> None:
        self.q: queue.Queue[object] = queue.Queue()
        self.closed = False

    def __iter__(self):
        try:
            while True:
                item = self.q.get(timeout=10)
                if item is None:
                    return
                if isinstance(item, BaseException):
                    raise item
                yield item
        finally:
            self.closed = True


def _wait_read(frames: LatestFrame, n: int) -> None:
    deadline = time.monotonic() + 10
    while frames.n_read < n:
        assert time.monotonic() < deadline, "the worker did not read"
        time.sleep(0.001)


def test_latest_frame_hands_out_the_newest_and_counts_the_dropped():
    fed = Fed()
    it = iter(fed)
    frames = LatestFrame(it)
    for k in range(3):
        fed.q.put(k)
    _wait_read(frames, 3)
    assert next(frames) == 2 and frames.n_dropped == 2  # 0 and 1 were replaced before use
    fed.q.put(3)
    assert next(frames) == 3  # waits for a new one: never the same item twice
    fed.q.put(4)
    fed.q.put(None)  # the source ends: the item waiting comes first, then the end
    _wait_read(frames, 5)
    assert next(frames) == 4
    with pytest.raises(StopIteration):
        next(frames)
    with pytest.raises(StopIteration):
        next(frames)
    frames.close()
    assert fed.closed and frames.n_read == 5 and frames.n_dropped == 2


def test_latest_frame_raises_the_source_error_once_after_the_waiting_item():
    fed = Fed()
    frames = LatestFrame(iter(fed))
    fed.q.put("a")
    fed.q.put(OSError("device gone"))
    _wait_read(frames, 1)
    time.sleep(0.05)
    assert next(frames) == "a"
    with pytest.raises(OSError, match="device gone"):
        next(frames)
    with pytest.raises(StopIteration):
        next(frames)


def test_latest_frame_close_stops_the_worker_and_closes_the_source():
    fed = Fed()
    it = iter(fed)
    with LatestFrame(it) as frames:
        fed.q.put(1)
        assert next(frames) == 1
        fed.q.put(2)  # the worker's read in flight ends with it, then the worker stops
    assert fed.closed and not any(t.name == "camrange-latest-frame" for t in threading.enumerate())


def test_latest_frame_never_drops_kept_items_nor_lets_them_displace_the_newest():
    fed = Fed()
    frames = LatestFrame(iter(fed), keep=lambda x: isinstance(x, str))  # str: a failed frame
    for item in (0, "cannot read #1", 2, 3):
        fed.q.put(item)
    _wait_read(frames, 4)
    fed.q.put(None)
    assert list(frames) == ["cannot read #1", 3] and frames.n_dropped == 2  # 0 and 2


@settings(max_examples=60, deadline=None)
@given(st.lists(st.lists(st.booleans(), max_size=4), min_size=1, max_size=10))
def test_latest_frame_property_order_kept_items_and_accounting(steps):
    """Any schedule of reads (each kept or not) and takes: items come out in order, every
    kept one and the newest droppable one among those waiting come out, and
    taken + dropped = read."""
    fed = Fed()
    frames = LatestFrame(iter(fed), keep=lambda x: x[1])
    taken: list[tuple[int, bool]] = []
    n = 0
    waiting: list[tuple[int, bool]] = []  # a model of what waits
    for kept_flags in steps:
        for kept in kept_flags:
            item = (n, kept)
            if not kept:
                waiting = [w for w in waiting if w[1]]
            waiting.append(item)
            fed.q.put(item)
            n += 1
        _wait_read(frames, n)
        if waiting:  # something is there: next() must not block, and gives the model's first
            taken.append(next(frames))
            assert taken[-1] == waiting.pop(0)
    fed.q.put(None)
    rest = list(frames)
    assert rest == waiting
    taken += rest
    assert [t[0] for t in taken] == sorted({t[0] for t in taken})
    all_items = [(i, k) for i, k in enumerate(f for s in steps for f in s)]
    assert {it for it in all_items if it[1]} <= set(taken)  # kept: never dropped
    assert len(taken) + frames.n_dropped == frames.n_read == n
    frames.close()


# ---- real network streams through OpenCV's FFmpeg capture -------------------------------


def _ages(server: MjpegServer, numbers: list[int]) -> list[int]:
    """For each frame number read (mod 256), how many frames the stream had sent since."""
    newest = max(server.sent_s)
    return [(newest - k) % 256 for k in numbers]


def test_stream_url_is_a_live_camera_with_wall_clock_times():
    with MjpegServer(fps=10) as server:
        source = open_source(server.url)
        assert (source.kind, source.n_frames, source.name) == ("camera", None, server.url)
        frames = source.frames()
        first = [next(frames) for _ in range(6)]
        frames.close()
    assert [f.index for f in first] == list(range(6))  # the reader's count
    numbers = [frame_number(f.image) for f in first]  # the stream's (it skips when it runs late)
    assert numbers == sorted(set(numbers))
    times = [f.time_s for f in first]
    assert times[0] == 0.0 and np.all(np.diff(times) > 0)
    # arrival times of a 10 fps stream, after the frames FFmpeg buffered while probing it:
    # its own timestamps for this format would be a made-up 25 fps (0.04 s apart)
    assert (times[5] - times[2]) / 3 >= 0.07


def test_stream_is_opened_once_the_probe_capture_reads_the_frames():
    """open_source's probe is the capture frames() reads: one connection (an IP camera may allow one)."""
    with MjpegServer(fps=30) as server:
        source = open_source(server.url)
        frames = source.frames()
        first = [next(frames) for _ in range(3)]
        frames.close()
        assert server.n_connections == 1
        again = source.frames()  # a second pass opens its own capture
        assert next(again).image is not None
        again.close()
        assert server.n_connections == 2
    assert all(f.image is not None for f in first)


def test_newest_frame_stays_fresh_where_reading_every_frame_lags_behind():
    """A reader 3x slower than the camera: the newest frame keeps up, in-order reading falls behind."""
    lags = {}
    for every_frame in (False, True):
        with MjpegServer(fps=30) as server:
            frames = open_source(server.url).frames()
            reader = frames if every_frame else LatestFrame(frames)
            numbers = []
            for frame in reader:
                numbers.append(frame_number(frame.image))
                lags.setdefault(every_frame, []).append(_ages(server, numbers[-1:])[0])
                time.sleep(0.1)  # the pipeline's work: 3 camera intervals
                if len(numbers) == 10:
                    break
            reader.close()
    # the newest frame: at most a frame or two behind the stream (decode + wake-up)
    assert np.median(lags[False][1:]) <= 2, lags
    # every frame in order: two more frames behind with each frame read
    assert lags[True][-1] >= 12, lags


def test_measure_a_stream_newest_frames_rows_and_summary(tmp_path):
    class Slow(FixedBoxes):
        def __call__(self, image, source_path=None):
            time.sleep(0.08)
            return super().__call__(image, source_path)

    path = tmp_path / "rows.jsonl"
    writer = open_writer(path)
    with MjpegServer(fps=30, n_frames=45) as server:  # 1.5 s, then the stream ends
        summary = measure_source(open_source(server.url), CAM.scaled(320, 240), Slow(), writer)
        n_sent = len(server.sent_s)
    writer.close()
    rows = [json.loads(line) for line in path.read_text().splitlines()]
    frames = [r["frame"] for r in rows]
    # the newest when the stream ended, at least: the end's failed frame is reported
    # without displacing it
    assert len(frames) >= 2, (frames, summary)
    assert frames == sorted(set(frames))
    # every frame sent was read once: measured, or dropped for a newer one
    assert summary.n_dropped > 0 and len(frames) + summary.n_dropped == n_sent
    assert max(np.diff(frames)) >= 2  # the gaps are the frames dropped
    assert "distance_smoothed_m" in rows[-1]  # tracking is on for cameras
    assert len(summary.failures) == 1 and "stopped sending frames" in summary.failures[0][1]
    assert summary.as_dict()["n_dropped"] == summary.n_dropped


def test_cli_measure_stream_url_hides_its_password(tmp_path, cli):
    camera_file = tmp_path / "cam.json"
    save_camera(CAM.scaled(320, 240), camera_file)
    out = tmp_path / "out"
    with MjpegServer(fps=30, n_frames=20) as server:
        url = server.url.replace("http://", "http://viewer:s3cret@")
        code, stdout, err = cli("measure", url, "--camera", camera_file, "--detector", "synth:", "--out", out)
    assert code == 1, err  # the stream ended by itself: reported, one line
    shown = url.replace("s3cret", "***")
    assert err.strip().startswith(f"camrange: skipped {shown}#") and "stopped sending frames" in err
    assert "s3cret" not in err + stdout + (out / "results.jsonl").read_text()
    assert "older frame(s) dropped" in stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["n_frames"] >= 1 and "n_dropped" in summary


def test_unreachable_stream_is_one_line_and_exit_2(tmp_path, cli):
    with socket.socket() as s:  # a port nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    url = f"rtsp://admin:hunter2@127.0.0.1:{port}/stream1"
    with pytest.raises(CamrangeError, match=r"cannot open stream rtsp://admin:\*\*\*@127\.0\.0\.1"):
        open_source(url)
    camera_file = tmp_path / "cam.json"
    save_camera(CAM, camera_file)
    code, _, err = cli("measure", url, "--camera", camera_file, "--detector", "synth:")
    assert code == 2 and len(err.strip().splitlines()) == 1 and "hunter2" not in err


@pytest.mark.parametrize(
    ("url", "shown"),
    [
        ("rtsp://cam.local/live", "rtsp://cam.local/live"),
        ("rtsp://user:pw@cam.local:8554/live?x=1", "rtsp://user:***@cam.local:8554/live?x=1"),
        ("http://:pw@10.0.0.2/video.mjpg", "http://:***@10.0.0.2/video.mjpg"),
        ("http://user@10.0.0.2/", "http://user@10.0.0.2/"),  # no password: nothing to hide
    ],
)
def test_redact_url(url, shown):
    assert redact_url(url) == shown


def test_frame_numbers_survive_jpeg():
    import cv2

    rng = np.random.default_rng(1)
    base = rng.integers(0, 255, (240, 320, 3), dtype=np.uint8)
    for n in (0, 1, 15, 16, 200, 255, 256 + 7):
        jpeg = cv2.imencode(".jpg", stamp(base, n), [cv2.IMWRITE_JPEG_QUALITY, 90])[1]
        assert frame_number(cv2.imdecode(jpeg, cv2.IMREAD_COLOR)) == n % 256


def test_video_file_over_http_is_a_video_with_its_own_times():
    """A URL with a frame count is a file served over the network: every frame, container times."""
    import functools
    import http.server
    import socketserver

    from tests.conftest import FIXTURES

    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):
            pass

    handler = functools.partial(Quiet, directory=str(FIXTURES))
    with socketserver.ThreadingTCPServer(("127.0.0.1", 0), handler) as httpd:
        httpd.daemon_threads = True
        threading.Thread(target=httpd.serve_forever, daemon=True).start()
        try:
            source = open_source(f"http://127.0.0.1:{httpd.server_address[1]}/vfr.mp4")
            frames = list(source.frames())
        finally:
            httpd.shutdown()
    assert (source.kind, source.n_frames) == ("video", 8)
    # tests/data/make_vfr.py's uneven timestamps, as from the file itself
    assert [f.time_s for f in frames] == pytest.approx(VFR_TIMES_S, abs=1e-9)


@settings(max_examples=200, deadline=None)
@given(
    scheme=st.sampled_from(["rtsp", "rtsps", "http", "https", "rtmp", "srt"]),
    user=st.text("abcdefghijklmnopqrstuvwxyz._-", max_size=8),
    password=st.text("ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789!$&'()*+,;=%", min_size=6, max_size=16),
    host=st.from_regex(r"[a-z]{1,10}(\.[a-z]{1,6}){0,2}", fullmatch=True),
    port=st.one_of(st.none(), st.integers(1, 65535)),
    path=st.text("abcdefghijklmnopqrstuvwxyz0123456789/@?=&._-", max_size=20),
)
def test_redact_url_property_the_password_never_shows(scheme, user, password, host, port, path):
    netloc = f"{host}:{port}" if port else host
    url = f"{scheme}://{user}:{password}@{netloc}/{path}"
    shown = redact_url(url)
    assert shown == f"{scheme}://{user}:***@{netloc}/{path}"  # only the password changed
    assert redact_url(f"{scheme}://{netloc}/{path}") == f"{scheme}://{netloc}/{path}"  # nothing to hide


def test_ctrl_c_on_a_stalled_stream_ends_the_run_at_once(tmp_path):
    """The reading thread is stuck in a read (FFmpeg waits up to its 10 s timeout): not waited for."""
    path = tmp_path / "rows.jsonl"
    writer = open_writer(path)
    with MjpegServer(fps=30, stall_after=3) as server:  # 4 frames, then silence, connection open
        source = open_source(server.url)

        class CtrlCWhileStalled(FixedBoxes):
            def __call__(self, image, source_path=None):
                time.sleep(0.5)  # the stream stalls meanwhile, the reader blocks in its next read
                raise KeyboardInterrupt

        t0 = time.monotonic()
        summary = measure_source(source, CAM.scaled(320, 240), CtrlCWhileStalled(), writer)
        seconds = time.monotonic() - t0
    writer.close()
    assert summary.interrupted and summary.n_frames == 0
    assert seconds < 3.0  # 0.5 s of "work"; the stalled read would hold it for 10 s


def test_udp_mpegts_stream_is_a_live_camera():
    """A second real protocol: MPEG-TS over UDP (robots' usual low-latency feed), sent by PyAV's FFmpeg."""
    pytest.importorskip("av", reason="PyAV (the video extra) sends the stream")
    with UdpMpegTs(fps=30) as sender:
        source = open_source(sender.url)
        assert (source.kind, source.n_frames) == ("camera", None)
        with LatestFrame(source.frames()) as frames:
            got = []
            for frame in frames:
                got.append(frame)
                time.sleep(0.1)
                if len(got) == 5:
                    break
    assert all(f.image is not None and f.image.shape == (240, 320, 3) for f in got)
    numbers = [frame_number(f.image) for f in got]
    assert numbers == sorted(set(numbers)) and frames.n_dropped > 0  # the newest each time


def test_udp_mpegts_frames_keep_the_senders_times():
    """MPEG-TS carries its sender's times: a pause shows; the frames buffered at start are not bunched."""
    pytest.importorskip("av", reason="PyAV (the video extra) sends the stream")
    with UdpMpegTs(fps=30, gap=(20, 15)) as sender:  # after frame 20, 0.5 s without frames
        frames = open_source(sender.url).frames()
        got = [next(frames) for _ in range(30)]
        frames.close()
    numbers = [frame_number(f.image) for f in got]
    assert numbers == list(range(numbers[0], numbers[0] + 30))  # every frame, in order
    steps = np.diff([f.time_s for f in got])
    pause = numbers.index(21) - 1  # the step from frame 20 to frame 21
    # the sender's 1/30 s, also for the frames FFmpeg buffered while probing (all read at once)
    assert np.delete(steps, pause) == pytest.approx(1 / 30, abs=1e-6)
    assert steps[pause] == pytest.approx(16 / 30, abs=1e-6)


def test_stream_times_come_from_the_sender_only_where_it_sends_them():
    from camrange.measure.sources import _sender_times

    class Capture:
        def __init__(self, fourcc):
            self.fourcc = fourcc

        def get(self, prop):
            return float(cv2.VideoWriter.fourcc(*self.fourcc))

    assert _sender_times("rtsp://cam/stream1", Capture("h264"))
    assert _sender_times("UDP://0.0.0.0:5000", Capture("mpg2"))
    assert not _sender_times("rtsp://cam/mjpeg", Capture("MJPG"))  # MJPEG: none of its own
    assert not _sender_times("http://cam/video.mjpg", Capture("MJPG"))
    assert not _sender_times("https://cam/live.ts", Capture("h264"))  # HTTP: FFmpeg may invent them
