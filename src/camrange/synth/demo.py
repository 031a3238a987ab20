"""The end-to-end demo: render a street, detect by colour keys, estimate distances, score.

:func:`run_demo` is what ``camrange demo`` runs, without the printing and file
writing: a :func:`~camrange.synth.generate.random_street` of fences, pillars
and people seen by a camera (by default the navigation-aid paper's: 416 x 416,
FOV 49.61 x 53.07 deg, 1.2 m high, rendered as an ideal pinhole), the
:class:`~camrange.detect.colour_keys.ColourKeyDetector` on the rendered colour
image, :func:`camrange.distance.estimate_distances` with every method and both
position models, and the MAPE of each against the exact nearest-point
distances, within and beyond the effective range.

Why a pinhole: a real lens is close to a pinhole (plus distortion), so the
honest demo renders with one and estimates with the exact model; the paper's
FOV-linear model (eq. 4-5) applied to the same pixels is reported next to it
(``summary_paper_model``) to show what that approximation costs.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from camrange.camera import Camera
from camrange.detect.colour_keys import ColourKeyDetector
from camrange.detect.detections import Detections
from camrange.distance import DistanceMethod
from camrange.synth.generate import random_street, with_class_priors
from camrange.synth.render import Rendering, render

__all__ = ["DEMO_CLASSES", "DEMO_METHODS", "DemoRun", "mape_pct", "match_detections", "run_demo"]

#: Object classes of the demo street.
DEMO_CLASSES: tuple[str, ...] = ("fence", "pillar", "person")
#: The distance methods scored (the names of :data:`camrange.distance.DISTANCE_METHODS`).
DEMO_METHODS: tuple[DistanceMethod, ...] = ("position", "size", "fused")


@dataclass(frozen=True, eq=False)
class DemoRun:
    """Everything one demo run produced.

    Attributes
    ----------
    rendering : Rendering
        The synthetic frame and its truth.
    camera : Camera
        The camera used for estimation (with the scene's class-height priors).
    detections : Detections
        Colour-key detections.
    results : dict of str to DistanceResult
        ``"position"``, ``"size"``, ``"fused"`` with the exact position model and
        ``"paper:position"``, ``"paper:size"``, ``"paper:fused"`` with the paper's.
    match : numpy.ndarray, shape (M,), int
        Per scene object, the index of its detection or -1 (missed / not in view).
    effective_range_m : (float, float)
        Near and far limits for ``max_error_pct`` (m); NaN for both when the
        camera has no effective range, far ``inf`` for exact box edges (``box_px = 0``).
    document : dict
        The ``results.json`` document (see :func:`run_demo`).
    """

    rendering: Rendering
    camera: Camera
    detections: Detections
    results: dict[str, Any]
    match: np.ndarray
    effective_range_m: tuple[float, float]
    document: dict[str, Any]


def _iou(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """IoU matrix of boxes ``a (N, 4)`` and ``b (M, 4)``."""
    x1 = np.maximum(a[:, None, 0], b[None, :, 0])
    y1 = np.maximum(a[:, None, 1], b[None, :, 1])
    x2 = np.minimum(a[:, None, 2], b[None, :, 2])
    y2 = np.minimum(a[:, None, 3], b[None, :, 3])
    inter = np.clip(x2 - x1, 0, None) * np.clip(y2 - y1, 0, None)
    area_a = (a[:, 2] - a[:, 0]) * (a[:, 3] - a[:, 1])
    area_b = (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        iou = inter / (area_a[:, None] + area_b[None, :] - inter)
    return np.nan_to_num(iou, nan=0.0)


def match_detections(
    truth_xyxy: np.ndarray, truth_class: list[str], detections: Detections, min_iou: float = 0.3
) -> np.ndarray:
    """Greedy one-to-one matching of truth boxes to detections of the same class.

    Parameters
    ----------
    truth_xyxy : numpy.ndarray, shape (M, 4)
        Truth boxes; NaN rows (not in view) stay unmatched.
    truth_class : list of str, length M
    detections : Detections
    min_iou : float
        Smallest IoU of a match.

    Returns
    -------
    numpy.ndarray, shape (M,), int64
        Detection index per truth box, -1 if unmatched.

    Examples
    --------
    >>> d = Detections([[0, 0, 10, 10], [20, 0, 30, 10]], [1, 1], [0, 0], ("fence",))
    >>> match_detections(np.array([[21, 0, 30, 10], [np.nan] * 4]), ["fence", "fence"], d).tolist()
    [1, -1]
    """
    m = truth_xyxy.shape[0]
    out = np.full(m, -1, dtype=np.int64)
    if m == 0 or len(detections) == 0:
        return out
    iou = _iou(np.nan_to_num(truth_xyxy, nan=-1.0), detections.xyxy)
    same = np.array([[tc == dc for dc in detections.class_name] for tc in truth_class])
    iou = np.where(same & np.isfinite(truth_xyxy).all(axis=1)[:, None], iou, 0.0)
    while True:
        i, j = np.unravel_index(int(np.argmax(iou)), iou.shape)
        if iou[i, j] < min_iou:
            break
        out[i] = j
        iou[i, :] = 0.0
        iou[:, j] = 0.0
    return out


def mape_pct(estimate: np.ndarray, truth: np.ndarray) -> float:
    """Mean absolute percentage error over the finite pairs (%); NaN if none.

    Examples
    --------
    >>> mape_pct(np.array([9.0, 11.0, np.nan]), np.array([10.0, 10.0, 5.0]))
    10.0
    """
    ok = np.isfinite(estimate) & np.isfinite(truth) & (truth > 0)
    if not ok.any():
        return float("nan")
    return float(np.mean(np.abs(estimate[ok] - truth[ok]) / truth[ok]) * 100.0)


def run_demo(
    camera: Camera,
    *,
    seed: int = 0,
    objects: int = 10,
    distance_range_m: tuple[float, float] = (2.0, 20.0),
    max_error_pct: float = 3.0,
    classes: tuple[str, ...] = DEMO_CLASSES,
) -> DemoRun:
    """Render, detect, estimate and score one demo street.

    Parameters
    ----------
    camera : Camera
        The camera; the scene's class heights are added to its priors where it
        has none of its own for a class.
    seed : int
        Seed of the scene and of the imaging noise.
    objects : int
        Objects wanted (fewer if they do not fit whole and apart in the view).
    distance_range_m : (float, float)
        Range of the true nearest-point distances (m).
    max_error_pct : float
        Tolerance defining the effective range (a shift of the bottom edge by the
        camera's ``box_px`` moves the distance by at most this,
        :func:`camrange.distance.camera_effective_range_m`, the range of ``in_range``).
    classes : tuple of str
        Object classes drawn in turn.

    Returns
    -------
    DemoRun
        ``document`` is the ``results.json`` content::

            {"format": "camrange-demo/1", "seed", "camera": {...}, "effective_range_m": [near, far],
             "max_error_pct", "objects": [per-object rows], "detections": n, "recall": r,
             "summary": {method: {"mape_pct", "mape_in_range_pct", "mape_beyond_range_pct",
                                   "n", "n_in_range", "n_beyond_range"}},   # exact model
             "summary_paper_model": {...same keys...},                     # the paper's eq. 4-5, 11
             "timing_s": {"render", "detect", "estimate", "total"}}
    """
    from camrange.camera import camera_to_dict
    from camrange.distance import camera_effective_range_m, estimate_distances

    t0 = time.perf_counter()
    cam = with_class_priors(camera, classes)
    scene = random_street(cam, seed=seed, objects=objects, distance_range_m=distance_range_m, classes=classes)
    rendering = render(scene, cam, seed=seed)
    t1 = time.perf_counter()
    detections = ColourKeyDetector()(rendering.image)
    t2 = time.perf_counter()
    names = list(detections.class_name)
    results: dict[str, Any] = {}
    for model in ("exact", "paper"):
        for method in DEMO_METHODS:
            key = method if model == "exact" else f"paper:{method}"
            results[key] = estimate_distances(
                cam, detections.xyxy, names, method=method, position_model=model, max_error_pct=max_error_pct
            )
    t3 = time.perf_counter()
    near, far = camera_effective_range_m(cam, max_error_pct)  # in_range's: NaN if none, far inf at box_px 0

    truths = rendering.objects
    truth_xyxy = np.array([t.xyxy for t in truths], dtype=np.float64).reshape(-1, 4)
    match = match_detections(truth_xyxy, [t.class_name for t in truths], detections)
    true_d = np.array([t.distance_m for t in truths])
    in_range = (true_d >= near) & (true_d <= far)
    rows = []
    for k, t in enumerate(truths):
        j = int(match[k])
        row: dict[str, Any] = {
            "instance_id": t.instance_id,
            "class_name": t.class_name,
            "true_distance_m": t.distance_m,
            "true_xyxy": list(t.xyxy),
            "in_effective_range": bool(in_range[k]),
            "detected": j >= 0,
        }
        if j >= 0:
            fused = results["fused"]
            row.update(
                xyxy=detections.xyxy[j].tolist(),
                distance_m=float(fused.distance_m[j]),
                sigma_m=float(fused.sigma_m[j]),
                distance_position_m=float(fused.distance_position_m[j]),
                distance_size_m=float(fused.distance_size_m[j]),
                distance_paper_position_m=float(results["paper:position"].distance_m[j]),
                distance_paper_size_m=float(results["paper:size"].distance_m[j]),
                distance_paper_fused_m=float(results["paper:fused"].distance_m[j]),
                bearing_deg=float(fused.bearing_deg[j]),
                status=str(fused.status[j]),
            )
        rows.append(row)

    def summary(prefix: str) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for method in DEMO_METHODS:
            est = np.full(len(truths), np.nan)
            hit = match >= 0
            est[hit] = results[prefix + method].distance_m[match[hit]]
            out[method] = {
                "mape_pct": mape_pct(est, true_d),
                "mape_in_range_pct": mape_pct(est[in_range], true_d[in_range]),
                "mape_beyond_range_pct": mape_pct(est[~in_range], true_d[~in_range]),
                "n": int(np.isfinite(est).sum()),
                "n_in_range": int(np.isfinite(est[in_range]).sum()),
                "n_beyond_range": int(np.isfinite(est[~in_range]).sum()),
            }
        return out

    visible = np.isfinite(truth_xyxy).all(axis=1)
    doc: dict[str, Any] = {
        "format": "camrange-demo/1",
        "seed": int(seed),
        "camera": camera_to_dict(cam),
        "distance_range_m": list(distance_range_m),
        "max_error_pct": max_error_pct,
        "effective_range_m": [near, far],
        "objects": rows,
        "detections": len(detections),
        "recall": float((match >= 0).sum() / max(int(visible.sum()), 1)),
        "summary": summary(""),
        "summary_paper_model": summary("paper:"),
    }
    doc["timing_s"] = {
        "render": t1 - t0,
        "detect": t2 - t1,
        "estimate": t3 - t2,
        "total": time.perf_counter() - t0,
    }
    return DemoRun(rendering, cam, detections, results, match, (near, far), doc)
