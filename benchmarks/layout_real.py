"""The automatic boundary finder on the real annotated panoramas of shared/data/pano: auto vs annotation.

For each panorama (LayoutMP3D's example and LGT-Net's demo, both with their room-corner annotation
and camera height) it prints the room measured from ``find_boundaries`` (what ``camrange layout PANO
--camera-height-m H`` does) next to the annotated room (``--corners JSON``): width, length and height
errors in %, the mean |error| of the wall distances that can be matched (an automatic wall is matched
to the annotated wall of the same bearing, within 10 deg, with the nearest distance), the confidence
and the seconds taken (finder + fit, after one warm-up run).

The row "fit limit" is the annotated room's own boundary, one point per column (dense, as a finder
would give it), through the same point fit: the best any point finder can reach. Both rooms are
L-shaped; the fit keeps both parallel walls of a side when the points outline the room whole (every
joining wall seen) and measures its bounding box, as ``--corners`` does (before, it kept the convex
part: example.jpg length -40.2 %, demo.png width -47.6 %). The row "limit rows" is the same boundary
on whole pixel rows (``floor(v) + 0.5``, between two rows, as a label mask gives it).

    .venv/bin/python benchmarks/layout_real.py [--data ../shared/data]
"""

from __future__ import annotations

import argparse
import math
import os
import time
from pathlib import Path

import cv2
import numpy as np

from camrange.omni import estimate_layout, find_boundaries
from camrange.omni.layout import Boundaries, RoomLayout, predicted_boundaries
from camrange.omni.layout_io import read_layout_json

REPO = Path(__file__).resolve().parents[1]
PANORAMAS = (("layoutmp3d_example", "example.jpg"), ("lgt_demo", "demo.png"))


def pct(est: float, true: float) -> float:
    return (est / true - 1.0) * 100.0 if math.isfinite(est) else math.nan


def wall_error(lay: RoomLayout, truth: RoomLayout) -> tuple[float, int]:
    """Mean |distance error| (m) of the walls matched by bearing (10 deg), and how many matched."""
    errors = []
    for w in lay.walls:
        same = [
            t.distance_m
            for t in truth.walls
            if abs((w.bearing_deg - t.bearing_deg + 180.0) % 360.0 - 180.0) <= 10.0
        ]
        if same:
            errors.append(min(abs(w.distance_m - d) for d in same))
    return (float(np.mean(errors)) if errors else math.nan), len(errors)


def dense(truth: RoomLayout, width: int, height: int, rows: bool = False) -> Boundaries:
    f, c = predicted_boundaries(truth, width, height)
    f, c = f[np.isfinite(f).all(axis=1)], c[np.isfinite(c).all(axis=1)]
    if rows:  # between two pixel rows, as a label mask's boundary
        f[:, 1], c[:, 1] = np.floor(f[:, 1]) + 0.5, np.floor(c[:, 1]) + 0.5
    return Boundaries(f, c, width, height, "dense")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument(
        "--data", type=Path, default=Path(os.environ.get("CAMRANGE_DATA", REPO.parent / "shared" / "data"))
    )
    args = ap.parse_args()
    print("errors in % of the annotated size; walls: mean |distance error| of the matched walls (m, n)")
    print(
        f"{'panorama':<12} {'what':<10} {'W m':>6} {'W %':>7} {'L m':>6} {'L %':>7} {'H m':>6} {'H %':>6} | "
        f"{'walls':>10} | {'conf':>4} | {'s':>5}"
    )
    for folder, name in PANORAMAS:
        image_path = args.data / "pano" / folder / name
        ann = read_layout_json(image_path.with_suffix(".json"))
        h_c = ann.camera_height_m
        image = cv2.imread(str(image_path))
        truth = estimate_layout(ann.boundaries, h_c)
        estimate_layout(find_boundaries(image, h_c), h_c)  # warm-up (imports, caches)
        t0 = time.perf_counter()
        b = find_boundaries(image, h_c)
        auto = estimate_layout(b, h_c)
        dt = time.perf_counter() - t0
        limit = estimate_layout(dense(truth, b.width, b.height), h_c)
        limit_rows = estimate_layout(dense(truth, b.width, b.height, rows=True), h_c)
        rows = (
            ("annotation", truth, math.nan),
            ("fit limit", limit, math.nan),
            ("limit rows", limit_rows, math.nan),
            ("auto", auto, dt),
        )
        for what, lay, sec in rows:
            err, n = wall_error(lay, truth)
            print(
                f"{name:<12} {what:<10} {lay.width_m:>6.3f} {pct(lay.width_m, truth.width_m):>+7.1f} "
                f"{lay.length_m:>6.3f} {pct(lay.length_m, truth.length_m):>+7.1f} "
                f"{lay.height_m:>6.3f} {pct(lay.height_m, truth.height_m):>+6.1f} | "
                f"{err:>6.3f} ({n}) | {lay.confidence:>4.2f} | {sec:>5.2f}"
            )


if __name__ == "__main__":
    main()
