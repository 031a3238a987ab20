"""KITTI cars found by the default detector, per network input size.

For each input size, the default YOLOv3-tiny runs on the KITTI object frames
and the tracking sequence 0001 of shared/data (1242x375 and 1242x374 frames);
a labelled car (occlusion 0 or 1) counts as found when a detected ``car`` box
overlaps it with IoU >= 0.5. Prints found / labelled and the median time of
one detection (letterbox, onnxruntime, decoding). The sizes compared:

- ``416x416``: the model's own (a wide frame is letterboxed to 416x126);
- the ``--input-size auto`` size, :func:`camrange.detect.letterbox.aspect_input_size`
  (the frames' aspect ratio at the model's pixel count: 736x224);
- ``1248x384``: the frames' own resolution.

Usage::

    .venv/bin/python benchmarks/kitti_detection.py [DATA_DIR] [--sizes 416x416,auto,1248x384]

DATA_DIR defaults to ``$CAMRANGE_DATA`` or ``../shared/data`` beside the repository.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import cv2
import numpy as np

from camrange.detect import make_detector
from camrange.detect.labels.kitti import read_kitti_label, read_kitti_tracking_label
from camrange.detect.letterbox import aspect_input_size
from camrange.detect.nms import box_iou
from camrange.errors import CamrangeError

REPO = Path(__file__).resolve().parents[1]
IOU_FOUND = 0.5


def visible_cars(labels) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Boxes (N, 4) of the labelled cars that are visible or partly occluded."""
    det = labels.detections
    keep = np.array([n == "Car" for n in det.class_name], bool) & (labels.occlusion <= 1)
    return det.xyxy[keep]


def load(root: Path) -> dict[str, list[tuple[np.ndarray, np.ndarray]]]:
    """(image, car boxes) per frame, for the object frames and tracking 0001."""
    sets: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {"object": [], "tracking 0001": []}
    obj = root / "kitti" / "object"
    for path in sorted((obj / "image_2").glob("*.png")):
        cars = visible_cars(read_kitti_label(obj / "label_2" / f"{path.stem}.txt"))
        sets["object"].append((cv2.imread(str(path)), cars))
    seq = root / "kitti" / "tracking" / "0001"
    labels = read_kitti_tracking_label(seq / "label_2" / "0001.txt")
    for path in sorted((seq / "image_2" / "0001").glob("*.png")):
        frame = labels.get(int(path.stem))
        cars = visible_cars(frame) if frame is not None else np.zeros((0, 4))
        sets["tracking 0001"].append((cv2.imread(str(path)), cars))
    return sets


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("data", nargs="?", type=Path)
    parser.add_argument("--sizes", default="416x416,auto,1248x384")
    args = parser.parse_args(argv)
    env = os.environ.get("CAMRANGE_DATA")
    root = args.data or (Path(env) if env else REPO.parent / "shared" / "data")
    if not (root / "kitti" / "object").is_dir():
        print(
            f"kitti_detection: no KITTI data in {root} (give DATA_DIR or set CAMRANGE_DATA)", file=sys.stderr
        )
        return 2
    try:
        base = make_detector(None)
    except CamrangeError as exc:
        print(f"kitti_detection: {exc}", file=sys.stderr)
        return 2
    sets = load(root)
    h, w = sets["object"][0][0].shape[:2]
    print(
        f"default detector, {len(sets['object'])} object frames + "
        f"{len(sets['tracking 0001'])} tracking frames"
    )
    for text in args.sizes.split(","):
        if text == "auto":
            size = aspect_input_size((w, h), base.input_size_wh)  # type: ignore[attr-defined]
        else:
            size = tuple(int(v) for v in text.split("x"))  # type: ignore[assignment]
        det = make_detector(None, input_size=size)
        det(sets["object"][0][0])  # warm-up
        times: list[float] = []
        cells = []
        for name, frames in sets.items():
            found = total = 0
            for image, cars in frames:
                t0 = time.perf_counter()
                got = det(image)
                times.append(time.perf_counter() - t0)
                boxes = got.xyxy[np.array([n == "car" for n in got.class_name], bool)]
                total += len(cars)
                if len(cars) and len(boxes):
                    found += int((box_iou(cars, boxes).max(axis=1) >= IOU_FOUND).sum())
            cells.append(f"{name} {found}/{total} ({100 * found / max(total, 1):.0f} %)")
        label = f"{size[0]}x{size[1]}" + (" (auto)" if text == "auto" else "")
        print(
            f"{label:16s} cars found: {', '.join(cells)}; "
            f"detection median {1000 * statistics.median(times):.1f} ms"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
