"""``camrange eval kitti`` on the real KITTI frames of shared/data, through the CLI.

The figures are checked against an independent recomputation from the
per-object CSV the report writes, and against the ballpark of issue 3 (a
level camera at 1.65 m gets AbsRel about 0.18 position-based and 0.10
size-based on these frames), with wide margins: the distance model is
measured by the benchmark, not pinned here.
"""

from __future__ import annotations

import csv
import json
import shutil

import numpy as np
import pytest

from camrange.detect.labels.kitti import read_kitti_label
from tests.conftest import data_path

pytestmark = pytest.mark.data


def run_json(cli, *args):
    code, out, err = cli("eval", "kitti", *args, "--json")
    return code, (json.loads(out) if out.strip() else None), err


def read_objects(path):
    with path.open(newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def column(rows, key):
    return np.array([float(r[key]) if r[key] else np.nan for r in rows])


def test_object_frames_json_and_report(cli, tmp_path):
    root = data_path("kitti", "object")
    code, doc, err = run_json(cli, root, "--report", tmp_path)
    assert code == 0, err
    n_labels = sum(len(read_kitti_label(p)) for p in sorted((root / "label_2").glob("*.txt")))
    assert doc["n"] == n_labels == 22
    assert doc["n_frames"] == 7 and doc["skipped"] == []
    assert set(doc["methods"]) == {"position", "size", "fused"}
    for m in doc["methods"].values():
        assert list(m["bins"]) == ["0-10", "10-20", "20-40", "40+"]
        assert sum(b["n_objects"] for b in m["bins"].values()) == doc["n"]
    assert doc["abs_rel"] == doc["methods"]["fused"]["abs_rel"]
    assert 0 < doc["visible"]["n"] < doc["n"]

    rows = read_objects(tmp_path / "objects.csv")
    assert len(rows) == 22
    truth = column(rows, "truth_m")
    for method in ("position", "size", "fused"):
        est = column(rows, f"distance_{method}_m")
        ok = np.isfinite(est)
        # the CSV keeps 4 decimals
        assert doc["methods"][method]["abs_rel"] == pytest.approx(
            np.mean(np.abs(est[ok] - truth[ok]) / truth[ok]), abs=1e-4
        )
        assert doc["methods"][method]["rmse_m"] == pytest.approx(
            np.sqrt(np.mean((est[ok] - truth[ok]) ** 2)), abs=1e-3
        )
    vis = np.array([r["visible"] == "1" for r in rows])
    trunc, occ = column(rows, "truncation"), column(rows, "occlusion")
    assert (vis == ((trunc < 0.15) & (occ <= 1))).all()
    assert vis.sum() == doc["visible"]["n"]
    # issue 3's ballpark for a level camera at 1.65 m (0.18 position, 0.10 size), with wide margins
    assert doc["methods"]["position"]["abs_rel"] < 0.3
    assert doc["methods"]["size"]["abs_rel"] < 0.2

    text = (tmp_path / "report.md").read_text(encoding="utf-8")
    assert "| **fused** |" in text and "## Truncation < 0.15 and occlusion <= 1" in text
    for name in ("error_vs_distance.png", "estimate_vs_truth.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_center_target_is_never_nearer():
    from camrange.evaluate.frames import concat_results
    from camrange.evaluate.kitti import KittiSetup, iter_kitti_results

    root = [data_path("kitti", "object")]
    near = concat_results(list(iter_kitti_results(root, KittiSetup(target="nearest")))).truth_m
    centre = concat_results(list(iter_kitti_results(root, KittiSetup(target="center")))).truth_m
    assert near.shape == centre.shape == (22,)
    assert (centre >= near).all() and (centre > near).any()


def test_tracking_sequence_and_both_folders(cli):
    code, doc, err = run_json(cli, data_path("kitti", "tracking", "0001"), "--method", "size")
    assert code == 0, err
    assert doc["n"] == 247 and doc["n_frames"] == 31
    assert doc["abs_rel"] == doc["methods"]["size"]["abs_rel"]
    code, both, _ = run_json(cli, data_path("kitti", "object"), data_path("kitti", "tracking", "0001"))
    assert code == 0 and both["n"] == 269 and both["n_frames"] == 38
    assert set(both["classes"]) >= {"Car", "Van", "Pedestrian", "Cyclist", "Truck", "Misc"}


def test_selfcal_reports_the_fitted_pitch(cli):
    code, doc, err = run_json(cli, data_path("kitti", "object"), "--selfcal", "pitch")
    assert code == 0, err
    assert doc["selfcal"] == "pitch"
    assert -5 < doc["selfcal_pitch_deg"]["median"] < 5


def copy_kitti(src, dst, drop=()):
    """Copy a KITTI folder, leaving out the relative paths in *drop*."""
    for path in src.rglob("*"):
        rel = path.relative_to(src)
        if path.is_file() and str(rel) not in drop and rel.parts[0] not in drop:
            (dst / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy(path, dst / rel)


def test_missing_frame_is_reported_and_skipped(cli, tmp_path):
    root = tmp_path / "object"
    copy_kitti(data_path("kitti", "object"), root, drop={"image_2/000001.png"})
    (root / "image_2" / "000002.png").write_bytes(b"broken")
    code, doc, err = run_json(cli, root)
    assert code == 1  # the batch finishes, then reports the failure
    assert [s["frame"] for s in doc["skipped"]] == ["000001", "000002"]
    assert "no image" in doc["skipped"][0]["reason"]
    assert "not a readable image" in doc["skipped"][1]["reason"]
    assert doc["n_frames"] == 5
    assert "skipped 000001" in err


def test_tracking_without_calib_needs_the_calib_option(cli, tmp_path):
    src = data_path("kitti", "tracking", "0001")
    root = tmp_path / "0001"
    copy_kitti(src, root, drop={"calib"})
    code, doc, _ = run_json(cli, root)
    # said once for the sequence, as a bad label file or calib is (it was 31 times, a line per frame)
    assert code == 1 and doc["n_frames"] == 0 and [s["frame"] for s in doc["skipped"]] == ["0001/*"]
    assert "--calib" in doc["skipped"][0]["reason"]
    code, doc, err = run_json(cli, root, "--calib", src / "calib" / "0001.txt")
    assert code == 0, err
    assert doc["n"] == 247


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("{tmp}/nope",), "no such folder"),
        (("{tmp}",), "not a KITTI"),
        (("{obj}", "--camera-height-m", "-1"), "--camera-height-m"),
        (("{obj}", "--pitch-deg", "120"), "--pitch-deg"),
        (("{obj}", "--sigma-pitch-deg", "-1"), "pitch_deg"),
        (("{obj}", "--method", "bogus"), "bogus"),
    ],
)
def test_bad_input_exit_2_one_line(cli, tmp_path, args, message):
    obj = data_path("kitti", "object")
    argv = [a.format(tmp=tmp_path, obj=obj) for a in args]
    code, _, err = cli("eval", "kitti", *argv)
    assert code == 2
    assert message in err
    assert "Traceback" not in err
