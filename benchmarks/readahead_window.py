"""Timeline of the serial window between two inferences, reader pinned and unpinned.

    python benchmarks/readahead_window.py [--frames 200] [--rounds 2]

The ``measure`` pipeline decodes the next frames on a second thread
(:class:`camrange.measure.readahead.ReadAhead`) between inferences only. This
script times, in every window of a 640x480 MJPG video (the pan of
``measure_pipeline.py``, default model at 416), when after the end of the
inference the reading thread starts and ends its read, when the main thread is
back from the GIL hand-off (``time.sleep(0)``) and reaches the next inference,
and when that inference may start (after waiting for the read in flight). The
runs alternate the reader pinned to one CPU (camrange's default) and unpinned.
A "stalled hand-off" is a main thread back from the hand-off more than 0.5 ms
after the inference: it queued behind the decode on the reader's CPU.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

import camrange.measure.readahead as readahead
import camrange.measure.run as run
from camrange.camera import Camera, Pinhole, Pose
from camrange.detect import make_detector
from camrange.errors import CamrangeError
from camrange.measure.run import MeasureOptions, measure_source
from camrange.measure.sources import open_source

sys.path.insert(0, str(Path(__file__).resolve().parent))
from measure_pipeline import write_video  # the same video

EVENTS: list[tuple[str, float]] = []  # (what, perf_counter time)


class _TimedItems:
    """The reader's items, noting when each read starts and ends."""

    def __init__(self, items: Iterator[Any]) -> None:
        self.items = items

    def __next__(self) -> Any:
        EVENTS.append(("read_start", time.perf_counter()))
        item = next(self.items)
        EVENTS.append(("read_end", time.perf_counter()))
        return item

    def close(self) -> None:
        close = getattr(self.items, "close", None)
        if close is not None:
            close()


class TimedReadAhead(readahead.ReadAhead[Any]):
    """:class:`ReadAhead` with timestamps around its pause (the pause itself unchanged)."""

    def __init__(self, items: Iterator[Any], depth: int = 2, pin: bool = True) -> None:
        super().__init__(_TimedItems(items), depth, pin)  # type: ignore[arg-type]

    @contextmanager
    def paused(self) -> Iterator[None]:
        EVENTS.append(("main_arrives", time.perf_counter()))
        with super().paused():  # waits for the read in flight; at its end, the GIL hand-off
            EVENTS.append(("inference_starts", time.perf_counter()))
            yield
            EVENTS.append(("inference_ended", time.perf_counter()))
        EVENTS.append(("main_back", time.perf_counter()))


def windows() -> list[dict[str, float]]:
    """Per window, each event's first time after the inference that opened it (ms)."""
    out, current = [], None
    for what, t in EVENTS:
        if what == "inference_ended":
            current = {"t0": t}
        elif current is not None:
            current.setdefault(what, t)
            if what == "inference_starts":
                if {"read_start", "read_end", "main_arrives", "main_back"} <= current.keys():
                    out.append({k: 1000 * (v - current["t0"]) for k, v in current.items() if k != "t0"})
                current = None
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=200)
    parser.add_argument("--rounds", type=int, default=2, help="alternations of pinned / unpinned")
    args = parser.parse_args(argv)
    try:
        detector = make_detector(None)
    except CamrangeError as exc:
        print(f"readahead_window: {exc}", file=sys.stderr)
        return 2
    camera = Camera(Pinhole(520.0, 520.0, 319.5, 239.5, 640, 480), Pose(1.5))
    pin = readahead._pin_to_last_cpu
    run.ReadAhead = TimedReadAhead  # type: ignore[misc]  (instrumentation only)
    found: dict[str, list[dict[str, float]]] = {"pinned": [], "unpinned": []}
    with tempfile.TemporaryDirectory() as tmp:
        video = Path(tmp) / "pan.avi"
        write_video(video, args.frames)
        for i in range(2 * args.rounds):
            kind = ("pinned", "unpinned")[i % 2]
            readahead._pin_to_last_cpu = pin if kind == "pinned" else (lambda: None)  # type: ignore[assignment]
            EVENTS.clear()
            measure_source(open_source(video), camera, detector, None, MeasureOptions())
            found[kind] += windows()[5:]  # the first windows open the video
    readahead._pin_to_last_cpu = pin  # type: ignore[assignment]
    run.ReadAhead = readahead.ReadAhead  # type: ignore[misc]
    labels = (
        ("read_start", "reader starts its read"),
        ("read_end", "reader's read done"),
        ("main_back", "main back from the hand-off"),
        ("main_arrives", "main reaches the next inference"),
        ("inference_starts", "next inference may start"),
    )
    print(f"{args.frames} frames 640x480 MJPG, {args.rounds} rounds; ms after the inference ended")
    for kind, rows in found.items():
        print(f"reader {kind} ({len(rows)} windows): median (p10, p90)")
        for key, label in labels:
            v = np.array([r[key] for r in rows])
            p10, p90 = np.percentile(v, [10, 90])
            print(f"  {label:33s} {statistics.median(v):6.3f} ({p10:.3f}, {p90:.3f})")
        stalled = np.mean([r["main_back"] > 0.5 for r in rows])
        waits = np.mean([r["inference_starts"] - r["main_arrives"] > 0.02 for r in rows])
        print(
            f"  stalled hand-offs {100 * stalled:.0f} %; "
            f"main waits for the read in {100 * waits:.0f} % of windows"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
