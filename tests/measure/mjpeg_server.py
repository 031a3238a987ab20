"""Live streams on localhost, paced like a camera: MJPEG over HTTP, MPEG-TS over UDP (tests, benchmarks).

CI has no camera, but OpenCV's real FFmpeg capture can read a real network
stream. This server sends ``multipart/x-mixed-replace`` JPEG frames, the format
of IP cameras' MJPEG URLs, at a fixed rate whether or not the reader keeps up:
like a camera, it sends the frame of *now* and skips the ones it could not send
while a slow reader held the socket full. Each frame carries its own number in
its top-left corner (:func:`frame_number` reads it back), and :attr:`sent_s`
records when each number was sent, so a reader's frames can be aged.
"""

from __future__ import annotations

import http.server
import math
import socket
import socketserver
import threading
import time
from collections.abc import Sequence
from fractions import Fraction

import cv2
import numpy as np

#: The number's corner: two blocks (high and low nibble of ``n % 256``) of this side, px.
BLOCK_PX = 32


def stamp(image: np.ndarray, n: int) -> np.ndarray:
    """A copy of *image* with ``n % 256`` written as two grey blocks in its top-left corner."""
    out = image.copy()
    out[:BLOCK_PX, :BLOCK_PX] = 8 + 16 * ((n % 256) // 16)
    out[:BLOCK_PX, BLOCK_PX : 2 * BLOCK_PX] = 8 + 16 * (n % 16)
    return out


def frame_number(image: np.ndarray) -> int:
    """The number :func:`stamp` wrote (``n % 256``), read through JPEG's losses."""
    m = BLOCK_PX // 4  # the blocks' centres: away from JPEG's ringing at their edges
    high = float(image[m : BLOCK_PX - m, m : BLOCK_PX - m].mean())
    low = float(image[m : BLOCK_PX - m, BLOCK_PX + m : 2 * BLOCK_PX - m].mean())
    return 16 * round((high - 8) / 16) + round((low - 8) / 16)


class MjpegServer:
    """Serve a paced MJPEG stream at ``http://127.0.0.1:<port>/stream.mjpg`` (a context manager).

    Parameters
    ----------
    fps : float
        Frames per second, kept whatever the reader does.
    n_frames : int
        The stream ends (the connection closes) after the frame numbered this.
    images : sequence of numpy.ndarray, optional
        BGR frames, cycled; by default one mid-grey 320x240 frame.
    stall_after : int, optional
        After the frame numbered this, send nothing more but keep the
        connection open (a stalled camera or network), until the server stops.

    Attributes
    ----------
    url : str
    sent_s : dict of int to float
        ``time.monotonic()`` when each frame number was sent on the latest
        connection (numbers skipped while the socket was full are absent).
    n_connections : int
        How many times a reader has connected.
    """

    def __init__(
        self,
        fps: float = 30.0,
        n_frames: int = 10_000,
        images: Sequence[np.ndarray] = (),
        stall_after: int | None = None,
    ) -> None:
        self.fps, self.n_frames, self.stall_after = float(fps), int(n_frames), stall_after
        self.images = list(images) or [np.full((240, 320, 3), 128, np.uint8)]
        self.sent_s: dict[int, float] = {}
        self.n_connections = 0
        server = self

        class Handler(http.server.BaseHTTPRequestHandler):
            def do_GET(self) -> None:
                server.n_connections += 1
                self.send_response(200)
                self.send_header("Content-Type", "multipart/x-mixed-replace; boundary=frame")
                self.end_headers()
                try:
                    server._stream(self.wfile)
                except (BrokenPipeError, ConnectionResetError):
                    pass

            def log_message(self, *args: object) -> None:
                pass

        self._http = socketserver.ThreadingTCPServer(("127.0.0.1", 0), Handler)
        self._http.daemon_threads = True
        self.url = f"http://127.0.0.1:{self._http.server_address[1]}/stream.mjpg"
        self._thread = threading.Thread(target=self._http.serve_forever, daemon=True)
        self._stop = threading.Event()

    def _stream(self, wfile: object) -> None:
        sent: dict[int, float] = {}
        self.sent_s = sent  # this connection's, from now on
        t0 = time.monotonic()
        last = -1
        while not self._stop.is_set():
            n = max(last + 1, math.floor((time.monotonic() - t0) * self.fps))  # the frame of now
            if n > self.n_frames:
                return
            if self.stall_after is not None and n > self.stall_after:
                self._stop.wait()  # silent, connection open
                return
            wait = t0 + n / self.fps - time.monotonic()
            if wait > 0:
                time.sleep(wait)
            image = stamp(self.images[n % len(self.images)], n)
            jpeg = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, 90])[1].tobytes()
            head = b"--frame\r\nContent-Type: image/jpeg\r\nContent-Length: %d\r\n\r\n" % len(jpeg)
            sent[n] = time.monotonic()
            wfile.write(head + jpeg + b"\r\n")  # type: ignore[attr-defined]
            last = n

    def __enter__(self) -> MjpegServer:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._http.shutdown()
        self._http.server_close()


class UdpMpegTs:
    """Send a paced MPEG-TS stream (MPEG-2 video) to ``udp://127.0.0.1:<port>`` (a context manager).

    Robots' usual low-latency feed, a second real protocol beside MJPEG over
    HTTP. Sent by PyAV's FFmpeg (the ``video`` extra): construct it only where
    ``av`` imports. Frames are numbered with :func:`stamp`.

    Parameters
    ----------
    fps : float
        Frames per second.
    n_frames : int
        The sender stops after this many.
    size_wh : tuple of int
        Frame size, px.
    gap : tuple of (int, int), optional
        ``(after, n)``: after the frame numbered *after*, the sender skips *n*
        frame times (a camera that paused): the next frame's time, in its
        timestamps and in when it is sent, is *n* intervals later.
    """

    def __init__(
        self,
        fps: float = 30.0,
        n_frames: int = 300,
        size_wh: tuple[int, int] = (320, 240),
        gap: tuple[int, int] | None = None,
    ) -> None:
        import av  # noqa: F401  (fails here, not on the sending thread)

        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
        self.url = f"udp://127.0.0.1:{port}"
        self.fps, self.n_frames, self.size_wh, self.gap = float(fps), int(n_frames), size_wh, gap
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._send, daemon=True)

    def _send(self) -> None:
        import av

        out = av.open(self.url + "?pkt_size=1316", "w", format="mpegts")
        stream = out.add_stream("mpeg2video", rate=round(self.fps))
        stream.width, stream.height, stream.pix_fmt = *self.size_wh, "yuv420p"
        tick = Fraction(1, round(self.fps))
        stream.codec_context.time_base = tick
        grey = np.full((self.size_wh[1], self.size_wh[0], 3), 128, np.uint8)
        t0 = time.monotonic()
        for i in range(self.n_frames):
            if self._stop.is_set():
                break
            k = i + (self.gap[1] if self.gap is not None and i > self.gap[0] else 0)  # its time, in frames
            frame = av.VideoFrame.from_ndarray(stamp(grey, i), format="bgr24")
            frame.pts, frame.time_base = k, tick
            for packet in stream.encode(frame):
                out.mux(packet)
            time.sleep(max(0.0, t0 + (k + 1) / self.fps - time.monotonic()))
        out.close()

    def __enter__(self) -> UdpMpegTs:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join(5)
