"""KITTI accuracy of the distance methods with the labelled 2D boxes as detections.

Runs the evaluation of ``camrange eval kitti`` on the KITTI object frames and
the tracking sequence of shared/data (all classes but DontCare), for each
position model and point of interest, and prints AbsRel / RMSE / delta1 per
method: all objects, the clearly visible ones (truncation < 0.15, occlusion
<= 1), those whose box does not touch the image border, and each folder.
The first configuration is the plain level camera at 1.65 m (issue 3's
baseline); the last ones add camrange's options (a road-scene uncertainty,
per-frame pitch, height and roll self-calibration). Target (issue 3): fused, nearest point,
all objects, AbsRel <= 0.06.

Usage::

    .venv/bin/python benchmarks/kitti_accuracy.py [DATA_DIR]

DATA_DIR defaults to ``$CAMRANGE_DATA`` or ``../shared/data`` beside the repository.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np

from camrange.camera import PoseUncertainty
from camrange.evaluate.frames import EVAL_METHODS, FrameResult, ObjectSet, concat_results
from camrange.evaluate.kitti import KittiSetup, iter_kitti_results
from camrange.evaluate.metrics import distance_metrics

TARGET_ABS_REL = 0.06
REPO = Path(__file__).resolve().parents[1]


def data_root(argv: list[str]) -> Path:
    if len(argv) > 1:
        return Path(argv[1])
    env = os.environ.get("CAMRANGE_DATA")
    return Path(env) if env else REPO.parent / "shared" / "data"


#: A road scene's pose uncertainty: road grade and vehicle pitch change by 1-2 deg, the road height by 0.1 m.
ROAD_SIGMA = PoseUncertainty(height_m=0.1, pitch_deg=2.0, box_px=1.0)

CONFIGS: list[tuple[str, KittiSetup, str]] = [
    ("level 1.65 m, exact, bottom_center (baseline)", KittiSetup(), ""),
    (
        "level 1.65 m, paper (FOV-linear), bottom_center",
        KittiSetup(position_model="paper"),
        "--position-model paper",
    ),
    ("level 1.65 m, exact, nearest_corner", KittiSetup(poi="nearest_corner"), "--poi nearest_corner"),
    (
        "level 1.65 m, paper, nearest_corner",
        KittiSetup(position_model="paper", poi="nearest_corner"),
        "--position-model paper --poi nearest_corner",
    ),
    (
        "road sigma (0.1 m, 2 deg), exact, nearest_corner",
        KittiSetup(poi="nearest_corner", uncertainty=ROAD_SIGMA),
        "--poi nearest_corner --sigma-height-m 0.1 --sigma-pitch-deg 2",
    ),
    (
        "road sigma + per-frame pitch selfcal, exact, nearest_corner",
        KittiSetup(poi="nearest_corner", uncertainty=ROAD_SIGMA, selfcal="pitch"),
        "--poi nearest_corner --sigma-height-m 0.1 --sigma-pitch-deg 2 --selfcal pitch",
    ),
    (
        "road sigma + per-frame pitch and height selfcal, exact, nearest_corner",
        KittiSetup(poi="nearest_corner", uncertainty=ROAD_SIGMA, selfcal="pitch_height"),
        "--poi nearest_corner --sigma-height-m 0.1 --sigma-pitch-deg 2 --selfcal pitch_height",
    ),
    (
        "per-frame pitch and roll selfcal, exact, nearest_corner",
        KittiSetup(poi="nearest_corner", selfcal="pitch_roll"),
        "--poi nearest_corner --selfcal pitch_roll",
    ),
    (
        "road sigma + per-frame pitch and roll selfcal, exact, nearest_corner",
        KittiSetup(poi="nearest_corner", uncertainty=ROAD_SIGMA, selfcal="pitch_roll"),
        "--poi nearest_corner --sigma-height-m 0.1 --sigma-pitch-deg 2 --selfcal pitch_roll",
    ),
    (
        "per-frame pitch and roll selfcal, the roll taken as the camera's, exact, nearest_corner",
        KittiSetup(poi="nearest_corner", selfcal="pitch_roll", selfcal_roll="camera"),
        "--poi nearest_corner --selfcal pitch_roll --selfcal-roll camera",
    ),
]
DIAGNOSE = (0, 4)  # breakdowns printed for the baseline and the road-sigma configuration


def run(roots: list[Path], setup: KittiSetup) -> tuple[ObjectSet, list[FrameResult], int]:
    results: list[FrameResult] = []
    skipped = 0
    for item in iter_kitti_results(roots, setup):
        if isinstance(item, FrameResult):
            results.append(item)
        else:
            skipped += 1
            print(f"  skipped {item.frame}: {item.reason}")
    return concat_results(results), results, skipped


def breakdown(objects: ObjectSet) -> None:
    """Where the error comes from: share of the total AbsRel by group, per method."""
    n = len(objects)
    t = objects.truth_m
    border = objects.status["fused"] == "touches_border"
    groups: list[tuple[str, np.ndarray]] = [("touches border", border), ("whole box", ~border)]
    groups += [(f"class {c}", objects.class_name == c) for c in sorted(set(objects.class_name.tolist()))]
    for lo, hi in ((0, 10), (10, 20), (20, 40), (40, np.inf)):
        groups.append((f"whole box, {lo:g}-{hi:g} m", ~border & (t >= lo) & (t < hi)))
    for occ in range(4):
        groups.append((f"whole box, occlusion {occ}", ~border & (objects.occlusion == occ)))
    print("   breakdown (n; AbsRel position/size/fused; share of the total fused AbsRel sum):")
    total = np.nansum(np.abs(objects.estimate_m["fused"] - t) / t)
    for label, mask in groups:
        if not mask.any():
            continue
        rel = {m: np.abs(objects.estimate_m[m][mask] - t[mask]) / t[mask] for m in EVAL_METHODS}
        share = np.nansum(rel["fused"]) / total if total else np.nan
        print(
            f"     {label:<28} {int(mask.sum()):>4}  {fmt(np.nanmean(rel['position']))} "
            f"{fmt(np.nanmean(rel['size']))} {fmt(np.nanmean(rel['fused']))}  {100 * share:5.1f} %"
        )
    print(f"     (all: {n} objects)")


def fmt(x: float) -> str:
    return "   -  " if not np.isfinite(x) else f"{x:6.3f}"


def main(argv: list[str]) -> int:
    root = data_root(argv)
    roots = [root / "kitti" / "object", root / "kitti" / "tracking" / "0001"]
    missing = [r for r in roots if not r.is_dir()]
    if missing:
        print(f"KITTI data not found: {', '.join(map(str, missing))}")
        return 2
    print(
        f"KITTI accuracy, labelled boxes as detections, true distance to the nearest footprint point "
        f"from camera 2\ndata: {', '.join(map(str, roots))}\n"
    )
    headline = None
    best = (np.inf, "")
    for index, (name, setup, flags) in enumerate(CONFIGS):
        t0 = time.perf_counter()
        objects, results, skipped = run(roots, setup)
        seconds = time.perf_counter() - t0
        border = objects.status["fused"] == "touches_border"
        folder = np.array([f.split("/", 1)[0] for f in objects.frame])
        print(f"== {name}: {len(objects)} objects, {len(results)} frames, {skipped} skipped, {seconds:.2f} s")
        print(f"   camrange eval kitti {roots[0]} {roots[1]} {flags} --json".replace("  ", " "))
        print("   method     AbsRel  RMSE m  delta1 | visible | no-border | object  | tracking")
        for m in EVAL_METHODS:
            t, e = objects.truth_m, objects.estimate_m[m]
            a = distance_metrics(t, e)
            vis = distance_metrics(t[objects.visible], e[objects.visible]).abs_rel
            nob = distance_metrics(t[~border], e[~border]).abs_rel
            obj = distance_metrics(t[folder == "object"], e[folder == "object"]).abs_rel
            trk = distance_metrics(t[folder == "0001"], e[folder == "0001"]).abs_rel
            print(
                f"   {m:<9} {fmt(a.abs_rel)} {a.rmse_m:7.3f} {fmt(a.delta1)} | {fmt(vis)}  | {fmt(nob)}    "
                f"| {fmt(obj)}  | {fmt(trk)}"
            )
            if m == "fused":
                headline = a.abs_rel if headline is None else headline
                best = min(best, (a.abs_rel, name))
        print(f"   boxes touching the border: {int(border.sum())}")
        if index in DIAGNOSE:
            breakdown(objects)
        print()
    assert headline is not None
    verdict = "meets" if headline <= TARGET_ABS_REL else "misses"
    print(
        f"target: fused, nearest point, all objects, baseline setup: AbsRel {headline:.3f} "
        f"{verdict} the target <= {TARGET_ABS_REL}"
    )
    print(f"best fused configuration: {best[1]}: AbsRel {best[0]:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
