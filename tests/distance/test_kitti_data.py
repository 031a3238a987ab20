"""The engine on real driving data: the KITTI frames of shared/data (labelled 2D boxes as detections).

Reference: the 3D labels (nearest point of the footprint from camera 2), as the
evaluation harness computes them. Thresholds are loose bounds on what the model
measures on these frames (README: size 0.060, fused 0.064 AbsRel on the visible
subset, position 0.41), so that a broken model fails and a better one passes.
"""

from __future__ import annotations

import numpy as np
import pytest

from camrange.camera import Camera, Pose, read_kitti_calib
from camrange.detect.labels.kitti import read_kitti_label
from camrange.distance import estimate_distances, estimate_pitch
from tests.conftest import data_path

pytestmark = pytest.mark.data


def _frames():
    from camrange.evaluate.kitti import footprint_distance_m, image_size, read_kitti_tracking_label

    root = data_path("kitti")
    out = []
    for label in sorted((root / "object" / "label_2").glob("*.txt")):
        fid = label.stem
        w, h = image_size(root / "object" / "image_2" / f"{fid}.png")
        calib = read_kitti_calib(root / "object" / "calib" / f"{fid}.txt", w, h)
        out.append((calib, read_kitti_label(label)))
    seq = root / "tracking" / "0001"
    w, h = image_size(seq / "image_2" / "0001" / "000000.png")
    calib = read_kitti_calib(seq / "calib" / "0001.txt", w, h)
    for _, labels in sorted(read_kitti_tracking_label(seq / "label_2" / "0001.txt").items()):
        out.append((calib, labels))
    rows = []
    for (model, centre), labels in out:
        det = labels.detections
        truth = footprint_distance_m(
            labels.location_xyz_m[:, [0, 2]],
            labels.dimensions_hwl_m[:, [2, 1]],
            labels.rotation_y_rad,
            centre[[0, 2]],
        )
        visible = (labels.truncation < 0.15) & (labels.occlusion <= 1)
        rows.append((model, det.xyxy, list(det.class_name), truth, visible))
    return rows


@pytest.fixture(scope="module")
def frames():
    return _frames()


def _abs_rel(frames, method, **kw):
    err, vis, status = [], [], []
    for model, xyxy, names, truth, visible in frames:
        r = estimate_distances(Camera(model, Pose(1.65)), xyxy, names, method=method, **kw)
        err.append(np.abs(r.distance_m / truth - 1))
        vis.append(visible)
        status.append(r.status)
    return np.concatenate(err), np.concatenate(vis), np.concatenate(status)


def test_models_on_kitti(frames) -> None:
    pos, vis, status = _abs_rel(frames, "position")
    size, _, _ = _abs_rel(frames, "size")
    fused, _, _ = _abs_rel(frames, "fused", poi="nearest_corner")
    assert len(pos) > 200 and np.all(np.isfinite(fused))
    assert np.mean(size[vis]) < 0.08  # KITTI class priors: 0.060 measured
    assert np.mean(fused[vis]) < 0.08  # 0.064 measured
    assert np.mean(fused[vis]) < 0.3 * np.mean(pos[vis])  # flat-ground model alone: 0.41
    # truncated objects are flagged: every box reaching the right or bottom image edge
    assert (status == "touches_border").sum() >= 20


def test_selfcal_on_kitti_sequence(frames) -> None:
    seq = frames[7:]  # tracking 0001: one camera, 31 frames
    xyxy = np.concatenate([f[1] for f in seq])
    names = [n for f in seq for n in f[2]]
    level = Camera(seq[0][0], Pose(1.65))
    fit = estimate_pitch(level, xyxy, names)
    assert abs(fit.pitch_deg) < 3.0 and fit.n_used > 150
    assert 0 < fit.residual_rms < 1.0  # rms of log-ratios, outliers included

    # the fitted pitch makes position and size agree better (median log-ratio) than the level guess
    def disagreement(cam):
        r = estimate_distances(cam, xyxy, names)
        return np.nanmedian(np.abs(np.log(r.distance_position_m / r.distance_size_m)))

    assert disagreement(fit.camera) < disagreement(level)
