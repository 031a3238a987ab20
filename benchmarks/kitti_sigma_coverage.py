"""How often the truth lies within one and two sigmas of the engine's distances on KITTI.

The engine's ``sigma_m`` comes from error propagation (pitch, height, box edge,
ground slope, class height spread; README "Uncertainty"). If the errors were
Gaussian and the sigmas right, 68 % of the objects would lie within 1 sigma of
the truth and 95 % within 2: a larger share means conservative sigmas, a smaller
one optimistic ones. The labelled 2D boxes of the KITTI object frames and of
tracking sequence 0001 are the detections; the camera is the level one at
1.65 m with the default uncertainties (``KittiSetup()``, as ``camrange eval kitti``).

Usage::

    .venv/bin/python benchmarks/kitti_sigma_coverage.py [DATA_DIR]

DATA_DIR defaults to ``$CAMRANGE_DATA`` or ``../shared/data`` beside the repository.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

from camrange.camera import Camera, Pose
from camrange.camera.io import read_kitti_calib
from camrange.distance import estimate_distances
from camrange.evaluate.kitti import (
    KittiSetup,
    image_size,
    iter_kitti_frames,
    true_distance_m,
    visible_mask,
)

REPO = Path(__file__).resolve().parents[1]

METHODS = ("position", "size", "fused")


def normalised_errors(root: Path, setup: KittiSetup) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """``|estimate - truth| / sigma`` per method for every measured object, and the visible mask."""
    z: dict[str, list[float]] = {m: [] for m in METHODS}
    visible: list[bool] = []
    for frame in iter_kitti_frames(root):
        labels = frame.read_labels()
        width, height = image_size(frame.image_path)
        model, center = read_kitti_calib(frame.calib_path, width, height)
        camera = Camera(model, Pose(setup.camera_height_m, pitch_deg=setup.pitch_deg), setup.uncertainty)
        truth = true_distance_m(labels, center, setup.target)
        names = list(labels.detections.class_name)
        results = {
            m: estimate_distances(
                camera,
                labels.detections.xyxy,
                names,
                method=m,
                poi=setup.poi,
                position_model=setup.position_model,
            )
            for m in METHODS
        }
        for m, r in results.items():
            z[m] += list(np.abs(r.distance_m - truth) / r.sigma_m)
        visible += list(visible_mask(labels))
    return {m: np.asarray(v) for m, v in z.items()}, np.asarray(visible)


def main(argv: list[str]) -> int:
    root = Path(
        argv[1] if len(argv) > 1 else os.environ.get("CAMRANGE_DATA", REPO.parent / "shared" / "data")
    )
    roots = [root / "kitti" / "object", root / "kitti" / "tracking" / "0001"]
    missing = [r for r in roots if not r.is_dir()]
    if missing:
        print(f"KITTI data not found: {', '.join(map(str, missing))}")
        return 2
    setup = KittiSetup()
    print("share of objects within 1 and 2 sigmas of the truth (Gaussian: 68 % and 95 %)")
    header = ("data", "objects", "method", "n", "<= 1 sigma", "<= 2 sigma", "median z")
    print("{:<16} {:<8} {:<9} {:>4} {:>11} {:>11} {:>9}".format(*header))
    for folder in roots:
        z, visible = normalised_errors(folder, setup)
        for subset, mask in (("all", np.ones_like(visible)), ("visible", visible)):
            for m in METHODS:
                v = z[m][mask]
                v = v[np.isfinite(v)]
                if not v.size:
                    continue
                print(
                    f"{folder.name:<16} {subset:<8} {m:<9} {v.size:>4} {100 * np.mean(v <= 1):>10.0f} % "
                    f"{100 * np.mean(v <= 2):>10.0f} % {np.median(v):>9.2f}"
                )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
