"""How old a live camera's frame is when its distances come out: the newest frame against every frame.

    python benchmarks/live_latency.py [--seconds 10] [--fps 30] [--input-size 416 832]

A local MJPEG stream over HTTP (tests/measure/mjpeg_server.py: 640x480 frames
of a KITTI image panned, 30 fps, paced like a camera, each frame numbered in
its pixels) is measured by ``measure_source`` with the default detector, read
through OpenCV's real FFmpeg capture, for ``--seconds`` per run:

- the default: :class:`~camrange.measure.latest.LatestFrame` reads the stream
  continuously and the newest frame is measured;
- ``every_frame=True`` (``camrange measure --every-frame``): every frame in order.

Per measured frame, its age is the time from the stream sending it to the
pipeline handing over its rows (``on_frame``): what a user of the distances
waits. Prints medians and 90th percentiles, frames measured and dropped, per
network input size (416: about the camera's rate on this CPU; 832: about 4x the
compute, a slower detector). The two modes alternate, twice each.

First, the start-up: from ``open_source(url)`` to the first frame out of
``frames()``, ``--startup-runs`` times, on that MJPEG stream (with the
connections the server saw) and on MPEG-TS over UDP sent by PyAV (skipped,
with the reason, without the ``video`` extra).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import cv2
import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from tests.measure.mjpeg_server import MjpegServer, UdpMpegTs, frame_number  # noqa: E402

from camrange.camera import Camera, Pinhole, Pose  # noqa: E402
from camrange.detect import make_detector  # noqa: E402
from camrange.errors import CamrangeError  # noqa: E402
from camrange.measure.run import MeasureOptions, measure_source  # noqa: E402
from camrange.measure.sources import open_source  # noqa: E402

sys.path.insert(0, str(REPO / "benchmarks"))
from measure_pipeline import base_frame  # noqa: E402


def pan_frames(n: int = 90) -> list[np.ndarray]:
    """640x480 views of a KITTI frame (random pixels without the shared data), panned."""
    image = base_frame()
    w = image.shape[1]
    out = []
    for i in range(n):
        x0 = int((w - 600) * (0.5 + 0.5 * np.sin(i / 15.0)))
        out.append(cv2.resize(image[:, x0 : x0 + 600], (640, 480), interpolation=cv2.INTER_AREA))
    return out


def run(detector: object, every_frame: bool, seconds: float, fps: float, images: list[np.ndarray]) -> dict:
    """One run on a fresh stream; the ages (s) of the measured frames and the counts."""
    camera = Camera(Pinhole(520.0, 520.0, 319.5, 239.5, 640, 480), Pose(1.5))
    ages: list[float] = []
    with MjpegServer(fps=fps, images=images) as server:
        source = open_source(server.url)
        t_end = time.monotonic() + seconds

        def on_frame(result: object) -> None:
            now = time.monotonic()
            k = frame_number(result.frame.image)  # type: ignore[attr-defined]
            sent = [n for n in server.sent_s if n % 256 == k and server.sent_s[n] <= now]
            if sent:
                ages.append(now - server.sent_s[max(sent)])
            if now > t_end:
                raise KeyboardInterrupt  # ends the run as Ctrl-C would

        summary = measure_source(
            source, camera, detector, None, MeasureOptions(every_frame=every_frame), on_frame=on_frame
        )
    return {"ages": ages[5:], "n": summary.n_frames, "dropped": summary.n_dropped, "fps": summary.fps}


def first_frame_s(url: str) -> float:
    """Seconds from opening *url* to its first frame."""
    t0 = time.monotonic()
    frames = open_source(url).frames()
    next(frames)
    elapsed = time.monotonic() - t0
    frames.close()
    return elapsed


def startup(runs: int) -> None:
    """Print the start-up of the two stream protocols."""
    times, connections = [], []
    for _ in range(runs):
        with MjpegServer(fps=30) as server:
            times.append(first_frame_s(server.url))
            connections.append(server.n_connections)
    print(
        f"start-up, MJPEG over HTTP: open to first frame median {statistics.median(times):.2f} s "
        f"(min {min(times):.2f}, max {max(times):.2f}; {runs} runs), {max(connections)} connection(s) per run"
    )
    try:
        import av  # noqa: F401
    except ImportError:
        print("start-up, MPEG-TS over UDP: skipped (PyAV, the video extra, sends it)")
        return
    times = []
    for _ in range(runs):
        with UdpMpegTs(fps=30) as sender:
            times.append(first_frame_s(sender.url))
    print(
        f"start-up, MPEG-TS over UDP: open to first frame median {statistics.median(times):.2f} s "
        f"(min {min(times):.2f}, max {max(times):.2f}; {runs} runs)"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--fps", type=float, default=30.0, help="the stream's frame rate")
    parser.add_argument("--input-size", type=int, nargs="+", default=[416, 832])
    parser.add_argument("--startup-runs", type=int, default=5, help="0 skips the start-up figures")
    args = parser.parse_args(argv)
    if args.startup_runs > 0:
        startup(args.startup_runs)
    images = pan_frames()
    for size in args.input_size:
        try:
            detector = make_detector(None, input_size=(size, size))
        except CamrangeError as exc:
            print(f"live_latency: {exc}", file=sys.stderr)
            return 2
        for image in images[:5]:  # warm-up
            detector(image)
        results: dict[bool, list[dict]] = {False: [], True: []}
        for _ in range(2):
            for every_frame in (False, True):
                results[every_frame].append(run(detector, every_frame, args.seconds, args.fps, images))
        for every_frame, label in ((False, "newest frame (default)"), (True, "every frame (--every-frame)")):
            rs = results[every_frame]
            ages = np.concatenate([r["ages"] for r in rs]) * 1000
            print(
                f"{size}x{size} {label:<28} frame age when its rows are out: "
                f"median {np.median(ages):6.0f} ms, "
                f"p90 {np.percentile(ages, 90):6.0f} ms, last {1000 * rs[-1]['ages'][-1]:6.0f} ms; "
                f"{statistics.fmean(r['fps'] for r in rs):4.1f} fps measured, "
                f"{sum(r['dropped'] for r in rs)} of {sum(r['n'] + r['dropped'] for r in rs)} frames dropped "
                f"({len(rs)} runs of {args.seconds:.0f} s, stream at {args.fps:.0f} fps)"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
