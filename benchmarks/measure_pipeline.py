"""End-to-end throughput and memory of ``camrange measure`` on 640x480 video.

    python benchmarks/measure_pipeline.py [--frames 200] [--memory-frames 1000] [--rounds 3]
                                          [--paired-frames 400] [--video FILE]

1. Throughput: the default YOLOv3-tiny at 416 on a 640x480 video (a KITTI
   frame resized and panned, so every frame differs), through the whole
   pipeline (decode -> detect -> distance -> track -> JSONL rows), compared
   with onnxruntime alone on the same frames (same session, same input blobs) and
   with the pipeline's own onnxruntime calls, in alternating rounds. Prints
   medians and the ratios: the issue's target is >= 25 fps end to end and
   < 10 % added to onnxruntime. The pipeline decodes ahead on the core that
   idles between inferences, so decoding is mostly off the critical path; the
   same pipeline on frames already in memory is printed too, and its floor: the
   same video read ahead and detected (decode, letterbox, onnxruntime, box
   decoding, NMS) with nothing else, so that what distances, tracking and rows
   add between inferences is printed apart from reading and detecting. The drift-free
   figure is "between inferences": per frame, the frame's interval minus its
   own onnxruntime call, as a share of onnxruntime alone. What that leaves out,
   whether the pipeline's work slows the next inference, is measured paired too
   (each frame's own call against the same frame run as onnxruntime alone runs
   it), and the two add up to the drift-free overhead. The same interleaving
   gives end to end over onnxruntime alone frame by frame ("end to end,
   paired": each frame's interval less the inserted work, against the
   inserted run), the drift-free form of the ratio of medians, printed with
   95 % bootstrap intervals (blocks of frames, as the host drifts over
   seconds) of the paired mean (the throughput view) and of the median of
   the per-frame differences (``--paired-frames``, default 400; 2000 gives
   intervals about +-1 % wide here).
   ``--video FILE`` times a video of your own instead (its first ``--frames``
   frames; another codec, e.g. H.264, costs more to decode: see the README).
   It ends with the issue's "< 10 %" read each way it can be (the work between
   inferences, a 3 ms budget, the paired median's and the paired mean's 95 %
   upper ends), each met or not: which one is the measure is the planners' call.
2. Memory: peak RSS after 10 % and after 100 % of a long video
   (``--memory-frames``, default 1000): streamed, not accumulated, so flat.
"""

from __future__ import annotations

import argparse
import contextlib
import itertools
import os
import resource
import statistics
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from camrange.camera import Camera, Pinhole, Pose
from camrange.detect import make_detector
from camrange.errors import CamrangeError
from camrange.measure.readahead import ReadAhead
from camrange.measure.run import READ_AHEAD, MeasureOptions, MeasureSummary, measure_source
from camrange.measure.sources import Frame, FrameSource, open_source
from camrange.measure.writers import open_writer

REPO = Path(__file__).resolve().parents[1]


def base_frame() -> np.ndarray:
    root = Path(os.environ.get("CAMRANGE_DATA", REPO.parent / "shared" / "data"))
    path = root / "kitti" / "object" / "image_2" / "000003.png"
    image = cv2.imread(str(path)) if path.is_file() else None  # no OpenCV warning when absent
    if image is None:  # no shared data: a synthetic street-like frame
        image = np.random.default_rng(0).integers(0, 255, (375, 1242, 3), dtype=np.uint8)
    return image


def write_video(path: Path, n: int) -> None:
    image = base_frame()
    w = image.shape[1]
    out = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, (640, 480))
    for i in range(n):
        x0 = int((w - 600) * (0.5 + 0.5 * np.sin(i / 15.0)))
        out.write(cv2.resize(image[:, x0 : x0 + 600], (640, 480), interpolation=cv2.INTER_AREA))
    out.release()


@dataclass(frozen=True)
class InMemory(FrameSource):
    """Decoded frames as a video-like source (the pipeline without video decoding)."""

    images: tuple[np.ndarray, ...] = ()

    def frames(self) -> Iterator[Frame]:
        for i, image in enumerate(self.images):
            yield Frame(i, i / 10.0, f"memory#{i}", image)


def describe(video: Path) -> str:
    """The video's codec as FFmpeg names its FourCC (``MJPG``, ``avc1``, ``h264``, ...)."""
    cap = cv2.VideoCapture(str(video))
    fourcc = int(cap.get(cv2.CAP_PROP_FOURCC))
    cap.release()
    return "".join(chr((fourcc >> (8 * k)) & 0xFF) for k in range(4)).strip("\0 ") or "?"


@dataclass(frozen=True)
class Head(FrameSource):
    """The first ``n_frames`` frames of a video, read as the video is (ahead, by OpenCV)."""

    video: Path = Path()

    def frames(self) -> Iterator[Frame]:
        with contextlib.closing(open_source(self.video).frames()) as frames:
            yield from itertools.islice(frames, self.n_frames)


def head(video: Path, n: int) -> Head:
    """The first *n* frames of *video*; ``CamrangeError`` when it is not a video."""
    source = open_source(video)
    if source.kind != "video":
        raise CamrangeError(f"not a video: {video}")
    n = min(n, source.n_frames or n)
    return Head("video", source.name, n, source.fps, video)


def rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


BLOCK_FRAMES = 25  # the host's speed drifts over seconds: resample blocks, not frames


def block_interval(
    stat: Callable[..., np.ndarray], *series: np.ndarray, n_boot: int = 2000, seed: int = 0
) -> tuple[float, float]:
    """95 % moving-block bootstrap interval of ``stat(*series)``.

    Parameters
    ----------
    stat : callable
        Takes one array per series, shape (B, N), and reduces along axis 1.
    *series : numpy.ndarray, shape (N,)
        Per-frame series, resampled together (pairs stay paired) in blocks of
        ``BLOCK_FRAMES`` consecutive frames.

    Returns
    -------
    (low, high) : float
        The 2.5th and 97.5th percentiles of the bootstrap distribution.
    """
    n = len(series[0])
    block = min(BLOCK_FRAMES, n)
    rng = np.random.default_rng(seed)
    starts = rng.integers(0, n - block + 1, (n_boot, -(-n // block)))
    index = (starts[:, :, None] + np.arange(block)).reshape(n_boot, -1)[:, :n]
    low, high = np.percentile(stat(*(s[index] for s in series)), [2.5, 97.5])
    return float(low), float(high)


def paired_overhead(
    e2e_s: np.ndarray, alone_s: np.ndarray, stat: Callable[..., np.ndarray]
) -> tuple[float, float, float]:
    """Paired overhead ``stat(e2e - alone) / stat(alone)`` with its 95 % interval.

    Parameters
    ----------
    e2e_s, alone_s : numpy.ndarray, shape (N,), seconds
        Per frame, the pipeline's interval (less the inserted work) and
        onnxruntime alone on the same frame.
    stat : callable
        ``numpy.mean`` (throughput: fps is one over the mean interval) or
        ``numpy.median`` (of the per-frame differences, robust to host hiccups).

    Returns
    -------
    (point, low, high) : float
        Overhead as a fraction of onnxruntime alone, and its interval
        (:func:`block_interval`).
    """
    diff = e2e_s - alone_s
    low, high = block_interval(lambda d, a: stat(d, axis=1) / stat(a, axis=1), diff, alone_s)
    return float(stat(diff) / stat(alone_s)), low, high


def at_least(low: int) -> Callable[[str], int]:
    """An argparse ``type``: a whole number of at least *low* (the run's first frames are dropped)."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"must be at least {low}, got {value}")
        return value

    return parse


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=at_least(20), default=200, help="frames per round (>= 20)")
    parser.add_argument(
        "--memory-frames", type=at_least(20), default=1000, help="frames of the memory check (>= 20)"
    )
    parser.add_argument(
        "--rounds", type=at_least(1), default=3, help="alternations of the three timings (>= 1)"
    )
    parser.add_argument(
        "--paired-frames",
        type=at_least(1),
        default=400,
        help="frames in the paired end-to-end run (passes over the video)",
    )
    parser.add_argument(
        "--video",
        type=Path,
        help="time this video instead of the generated MJPG (its first --frames frames; "
        "the memory check still uses a generated one)",
    )
    args = parser.parse_args(argv)
    try:
        detector = make_detector(None)
    except CamrangeError as exc:
        print(f"measure_pipeline: {exc}", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        video = Path(tmp) / "pan.avi"
        if args.video is None:
            write_video(video, args.frames)
        else:
            video = args.video
        try:
            clip = head(video, args.frames)
        except CamrangeError as exc:
            print(f"measure_pipeline: {exc}", file=sys.stderr)
            return 2
        frames = [f.image for f in clip.frames() if f.image is not None]
        if len(frames) < 20:  # its first frames open the video and are left out of every figure
            print(
                f"measure_pipeline: {len(frames)} frame(s) decoded from {video}; the timing needs 20 or more",
                file=sys.stderr,
            )
            return 2
        h, w = frames[0].shape[:2]  # the 640x480 camera, scaled to the video's width
        camera = Camera(Pinhole(520.0 * w / 640, 520.0 * w / 640, (w - 1) / 2, (h - 1) / 2, w, h), Pose(1.5))
        codec = describe(video)
        for image in frames[:10]:  # warm-up
            detector(image)
        session = detector.session  # type: ignore[attr-defined]
        input_name = session.get_inputs()[0].name
        # the detector's own onnxruntime call, timed inside the pipeline (instrumentation only)
        infer, in_pipeline = detector.infer, []  # type: ignore[attr-defined]

        def timed_infer(blob: np.ndarray) -> list[np.ndarray]:
            t0 = time.perf_counter()
            out = infer(blob)
            in_pipeline.append(time.perf_counter() - t0)
            return out

        detector.infer = timed_infer  # type: ignore[attr-defined]
        alone: list[float] = []
        per_frame: list[float] = []
        in_memory: list[float] = []
        decode: list[float] = []
        last = [time.perf_counter()]
        times = per_frame

        def tick(_result: object) -> None:
            now = time.perf_counter()
            times.append(now - last[0])
            last[0] = now

        # per frame, the time between two inferences: the frame's interval minus its own
        # onnxruntime call (both measured on the same frame, so host drift cancels out)
        between: dict[str, list[float]] = {"video": [], "memory": []}

        def run(source: FrameSource, into: list[float]) -> MeasureSummary:
            nonlocal times
            times = into
            writer = open_writer(Path(tmp) / "rows.jsonl")
            n_before, n_calls = len(into), len(in_pipeline)
            last[0] = time.perf_counter()
            summary = measure_source(source, camera, detector, writer, MeasureOptions(), on_frame=tick)
            writer.close()
            intervals, calls = into[n_before:], in_pipeline[n_calls:]
            if len(intervals) == len(calls):  # one inference per frame (no frame failed)
                between["memory" if isinstance(source, InMemory) else "video"].extend(
                    i - c for i, c in zip(intervals[5:], calls[5:], strict=True)
                )
            del into[n_before : n_before + 5]  # the first frames of a run open the video
            return summary

        # The floor under "between inferences": the same video read ahead and detected as
        # the pipeline does it (decode beside the serial window, letterbox, onnxruntime,
        # box decoding and NMS) and nothing else: no distances, tracking or rows.
        floor: list[float] = []

        def detect_only(source: FrameSource) -> None:
            n_calls, gaps = len(in_pipeline), []
            with ReadAhead(source.frames(), depth=READ_AHEAD) as ahead:
                t_last = time.perf_counter()
                for frame in ahead:
                    if frame.image is not None:
                        detector.detect(frame.image, ahead.paused())  # type: ignore[attr-defined]
                    now = time.perf_counter()
                    gaps.append(now - t_last)
                    t_last = now
            calls = in_pipeline[n_calls:]
            if len(calls) == len(gaps):
                floor.extend(g - c for g, c in zip(gaps[5:], calls[5:], strict=True))
            del in_pipeline[n_calls:]

        # rounds alternate onnxruntime alone / the pipeline / decoding alone, so that all
        # three see the same machine load (this VM's speed drifts by 20-30 % over minutes)
        med = statistics.median
        round_ratios: list[float] = []  # pipeline / onnxruntime alone within one round
        for _ in range(args.rounds):
            n_alone, n_e2e = len(alone), len(per_frame)
            for image in frames:
                blob, _ = detector.preprocess(image)  # type: ignore[attr-defined]
                t0 = time.perf_counter()
                session.run(None, {input_name: blob})
                alone.append(time.perf_counter() - t0)
            summary = run(clip, per_frame)
            round_ratios.append(med(per_frame[n_e2e:]) / med(alone[n_alone:]))
            n_ort = len(in_pipeline)
            run(InMemory("video", "memory", len(frames), 10.0, tuple(frames)), in_memory)
            del in_pipeline[n_ort:]  # the pipeline's own calls: those of the video runs
            detect_only(clip)
            cap = cv2.VideoCapture(str(video))
            while True:
                t0 = time.perf_counter()
                ok, _ = cap.read()
                if not ok:
                    break
                decode.append(time.perf_counter() - t0)
            cap.release()
        # "between inferences" leaves one thing out: whether the pipeline's work between two
        # inferences slows the next one (caches, woken threads). Paired per frame, so drift
        # cancels: the pipeline's own call, then the same frame letterboxed again and run as
        # onnxruntime alone runs it (preprocess, then run), both inside the reader's pause.
        frame_image: list[np.ndarray] = []
        detect = detector.detect  # type: ignore[attr-defined]

        def noting_detect(image: np.ndarray, guard: object = None) -> object:
            frame_image[:] = [image]
            return detect(image, guard)

        # The same interleaving gives end to end against onnxruntime alone without drift:
        # per frame, its interval less the inserted work, against the inserted run.
        slowdown: list[float] = []
        inserted: list[float] = []  # (letterbox + run) inserted into each frame
        alone_paired: list[float] = []
        intervals: list[float] = []

        def paired_infer(blob: np.ndarray) -> list[np.ndarray]:
            t0 = time.perf_counter()
            out = infer(blob)
            t1 = time.perf_counter()
            again, _ = detector.preprocess(frame_image[0])  # type: ignore[attr-defined]
            t2 = time.perf_counter()
            session.run(None, {input_name: again})
            t3 = time.perf_counter()
            slowdown.append((t1 - t0) - (t3 - t2))
            inserted.append(t3 - t1)
            alone_paired.append(t3 - t2)
            return out

        def paired_tick(_result: object) -> None:
            now = time.perf_counter()
            intervals.append(now - last[0])
            last[0] = now

        detector.detect, detector.infer = noting_detect, paired_infer  # type: ignore[attr-defined]
        e2e_paired: list[float] = []
        alone_kept: list[float] = []
        for _ in range(max(1, -(-args.paired_frames // args.frames))):
            n0, m0 = len(intervals), len(inserted)
            last[0] = time.perf_counter()
            measure_source(clip, camera, detector, None, MeasureOptions(), on_frame=paired_tick)
            got, ins = intervals[n0:], inserted[m0:]
            if len(got) == len(ins):  # one inference per frame
                e2e_paired += [i - x for i, x in zip(got[5:], ins[5:], strict=True)]
                alone_kept += alone_paired[m0 + 5 :]
        detector.detect, detector.infer = detect, infer  # type: ignore[attr-defined]
        ort, e2e, ort_in, dec = med(alone), med(per_frame), med(in_pipeline), med(decode)
        decoded = med(in_memory)
        load = os.getloadavg()[0]
        print(
            f"frames: {summary.n_frames} x {w}x{h} {codec}, objects: {summary.n_objects}/run, "
            f"{args.rounds} rounds, load avg {load:.1f}"
        )
        print(f"onnxruntime alone          median {1000 * ort:6.1f} ms/frame  ({1 / ort:5.1f} fps)")
        print(f"onnxruntime in the pipeline median {1000 * ort_in:6.1f} ms/frame")
        print(f"measure end to end         median {1000 * e2e:6.1f} ms/frame  ({1 / e2e:5.1f} fps)")
        print(f"video decoding alone       median {1000 * dec:6.2f} ms/frame (done ahead)")
        print(f"measure on decoded frames  median {1000 * decoded:6.1f} ms/frame  ({1 / decoded:5.1f} fps)")
        print(
            f"pipeline overhead          {100 * (e2e / ort - 1):+.1f} % over onnxruntime alone, "
            f"{100 * (e2e / ort_in - 1):+.1f} % over its own onnxruntime calls (target < 10 %); "
            f"on decoded frames {100 * (decoded / ort - 1):+.1f} % over onnxruntime alone"
        )
        for kind, label in (("video", "video"), ("memory", "decoded frames")):
            if between[kind]:
                gap = med(between[kind])
                print(
                    f"between inferences         median {1000 * gap:6.2f} ms/frame on {label} "
                    f"(frame interval - its own onnxruntime call): {100 * gap / ort:+.1f} % of "
                    f"onnxruntime alone; 10 % is {100 * ort:.2f} ms"
                )
        if floor and between["video"]:
            gap, low = med(between["video"]), med(floor)
            print(
                f"of which reading + detect  median {1000 * low:6.2f} ms/frame ({100 * low / ort:+.1f} %): "
                "the same video read ahead and detected, nothing else; distances, tracking and rows "
                f"add {1000 * (gap - low):+.2f} ms ({100 * (gap - low) / ort:+.1f} %)"
            )
        mean_ort = statistics.fmean(alone)
        for kind, label in (("video", "video"), ("memory", "decoded frames")):
            if between[kind]:  # the throughput view: host hiccups count, as they do in fps
                mean, p90 = statistics.fmean(between[kind]), float(np.percentile(between[kind], 90))
                print(
                    f"between inferences         mean   {1000 * mean:6.2f} ms/frame on {label} "
                    f"(p90 {1000 * p90:.2f} ms): {100 * mean / mean_ort:+.1f} % of onnxruntime "
                    f"alone's mean ({1000 * mean_ort:.1f} ms)"
                )
        slower = med(slowdown[5:])
        slow_a = np.asarray(slowdown[5:])
        low, high = block_interval(lambda x: x.mean(axis=1), slow_a)
        print(
            f"inference after the work   median {1000 * slower:+6.2f} ms/frame against the same frame "
            f"run as onnxruntime alone runs it (paired, {len(slow_a)} frames); mean "
            f"{1000 * slow_a.mean():+.2f} ms (95 % CI {1000 * low:+.2f} to {1000 * high:+.2f})"
        )
        if between["video"]:
            total = med(between["video"]) + slower
            print(
                f"overhead, drift-free       {1000 * total:6.2f} ms/frame (between inferences on video + "
                f"that slowdown): {100 * total / ort:+.1f} % of onnxruntime alone (target < 10 %)"
            )
        if e2e_paired:
            print(
                f"end to end, paired         median {1000 * med(e2e_paired):6.2f} ms/frame against "
                f"{1000 * med(alone_kept):.2f} ms onnxruntime alone in the same frames: "
                f"{100 * (med(e2e_paired) / med(alone_kept) - 1):+.1f} %; means "
                f"{100 * (statistics.fmean(e2e_paired) / statistics.fmean(alone_kept) - 1):+.1f} % "
                "(target < 10 %)"
            )
            e2e_a, alone_a = np.asarray(e2e_paired), np.asarray(alone_kept)
            for name, (point, low, high) in (
                ("mean", paired_overhead(e2e_a, alone_a, np.mean)),
                ("median of differences", paired_overhead(e2e_a, alone_a, np.median)),
            ):
                print(
                    f"end to end, paired {name:<22} {100 * point:+.1f} % (95 % CI {100 * low:+.1f} to "
                    f"{100 * high:+.1f} %, {len(e2e_a)} frames, blocks of {BLOCK_FRAMES}; target < 10 %)"
                )
        rounds = ", ".join(f"{100 * (r - 1):+.1f}" for r in round_ratios)
        print(
            f"overhead round by round    {rounds} % (median {100 * (med(round_ratios) - 1):+.1f} %: "
            "each round's pipeline over the onnxruntime-alone run just before it)"
        )
        # issue 4's "< 10 %" read each way it can be (which one is the measure is a planners' call)
        verdicts: list[tuple[str, bool, str]] = []
        if between["video"]:
            gap = med(between["video"])
            share = f"{100 * gap / ort:+.1f} %"
            verdicts.append(("work between inferences (median)", gap < 0.1 * ort, share))
            budget = "budget of 3 ms (10 % of the issue's 30 ms)"
            verdicts.append((budget, gap < 3e-3, f"{1000 * gap:.2f} ms"))
        if e2e_paired:
            for name, stat in (("median of differences", np.median), ("mean", np.mean)):
                _, _, high = paired_overhead(e2e_a, alone_a, stat)
                verdicts.append(
                    (f"end to end, paired {name}: 95 % CI upper end", high < 0.1, f"{100 * high:+.1f} %")
                )
        for label, met, figure in verdicts:
            print(f"< 10 % by {label:<60} {figure:>9}: {'met' if met else 'NOT met'}")

        video_long = Path(tmp) / "long.avi"
        write_video(video_long, args.memory_frames)
        marks: dict[int, float] = {}

        def mem(result: object) -> None:
            index = result.frame.index  # type: ignore[attr-defined]
            if index + 1 in (args.memory_frames // 10, args.memory_frames):
                marks[index + 1] = rss_mb()

        writer = open_writer(Path(tmp) / "long.jsonl")
        measure_source(open_source(video_long), camera, detector, writer, MeasureOptions(), on_frame=mem)
        writer.close()
        first, end = marks[args.memory_frames // 10], marks[args.memory_frames]
        print(
            f"peak RSS after {args.memory_frames // 10} frames {first:.0f} MB, after {args.memory_frames} "
            f"frames {end:.0f} MB ({end - first:+.0f} MB)"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
