"""What ``camrange measure``'s ``--stride`` and ``--selfcal`` cost or save on 640x480 MJPG video.

    python benchmarks/measure_options.py [--frames 300] [--strides 1 3 10]
                                         [--selfcal none pitch pitch_roll] [--rounds 3]

The benchmark video of ``measure_pipeline.py`` (a KITTI frame panned, or random
pixels without the shared data) through ``measure_source`` with the default
detector, the settings alternating in rounds:

1. ``--stride N``: frames of the video processed per second (measured ones and
   skipped ones alike), best of the rounds;
2. ``--selfcal``: milliseconds per frame at stride 1, each round's figure
   (the fit, and the effective range of each new pose for ``in_range``);
   then the effective range alone: its median time over the fitted poses of
   the last round, each computed afresh (``in_range``'s cache cleared).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from camrange.camera import Camera, Pinhole, Pose
from camrange.detect import make_detector
from camrange.distance import camera_effective_range_m
from camrange.distance.effective_range import _camera_range
from camrange.errors import CamrangeError
from camrange.measure.run import MeasureOptions, measure_source
from camrange.measure.sources import open_source

sys.path.insert(0, str(Path(__file__).resolve().parent))
from measure_pipeline import write_video


class PoseLog:
    """A row writer that keeps each frame's pose (pitch, roll, height) and nothing else."""

    def __init__(self, poses: set[tuple[float, float, float]]) -> None:
        self.poses = poses

    def write_frame(self, frame: dict, rows: list) -> None:
        self.poses.add((frame["pitch_deg"], frame["roll_deg"], frame["camera_height_m"]))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=300)
    parser.add_argument("--strides", type=int, nargs="+", default=[1, 3, 10])
    parser.add_argument("--selfcal", nargs="+", default=["none", "pitch", "pitch_roll"])
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args(argv)
    try:
        detector = make_detector(None)
    except CamrangeError as exc:
        print(f"measure_options: {exc}", file=sys.stderr)
        return 2
    camera = Camera(Pinhole(520.0, 520.0, 319.5, 239.5, 640, 480), Pose(1.5))
    for _ in range(5):  # warm-up
        detector(np.zeros((480, 640, 3), np.uint8))
    with tempfile.TemporaryDirectory() as tmp:
        video = Path(tmp) / "pan.avi"
        write_video(video, args.frames)
        best: dict[int, float] = {}
        measured: dict[int, int] = {}
        for _ in range(args.rounds):
            for stride in args.strides:
                t0 = time.perf_counter()
                summary = measure_source(open_source(video, stride=stride), camera, detector)
                seconds = time.perf_counter() - t0
                best[stride] = min(best.get(stride, np.inf), seconds)
                measured[stride] = summary.n_frames
        for stride in args.strides:
            print(
                f"stride {stride:3d}: {args.frames / best[stride]:6.1f} source frames/s "
                f"({measured[stride]} of {args.frames} measured, {best[stride]:.2f} s, best of {args.rounds})"
            )
        per_frame: dict[str, list[float]] = {}
        fitted: dict[str, int] = {}
        poses: dict[str, set[tuple[float, float, float]]] = {}
        for _ in range(args.rounds):
            for choice in args.selfcal:
                poses[choice] = set()
                t0 = time.perf_counter()
                options = MeasureOptions(selfcal=choice)  # type: ignore[arg-type]
                summary = measure_source(
                    open_source(video), camera, detector, PoseLog(poses[choice]), options
                )
                per_frame.setdefault(choice, []).append(1000 * (time.perf_counter() - t0) / summary.n_frames)
                fitted[choice] = summary.selfcal["n_frames_fitted"] if summary.selfcal else 0
        for choice in args.selfcal:
            runs = ", ".join(f"{v:.1f}" for v in per_frame[choice])
            print(f"--selfcal {choice:<17} {runs} ms/frame ({fitted[choice]} of {args.frames} frames fitted)")
        for choice in args.selfcal:
            if len(poses[choice]) < 2:
                continue
            times = []
            for pitch, roll, height in sorted(poses[choice]):
                _camera_range.cache_clear()
                fitted_camera = camera.with_pose(Pose(height, pitch_deg=pitch, roll_deg=roll))
                t0 = time.perf_counter()
                camera_effective_range_m(fitted_camera)
                times.append(time.perf_counter() - t0)
            print(
                f"--selfcal {choice:<17} effective range of a fitted pose: median "
                f"{1000 * float(np.median(times)):.2f} ms ({len(times)} poses)"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
