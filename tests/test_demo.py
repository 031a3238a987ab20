"""``camrange demo``: the README's first command, run as a user runs it (a subprocess)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from camrange.synth.demo import mape_pct, match_detections

RUN = [sys.executable, "-c", "import sys; from camrange.cli import main; sys.exit(main())"]


def test_demo_subprocess_json_and_files(tmp_path):
    out = tmp_path / "demo"
    proc = subprocess.run(
        [*RUN, "demo", "--out", str(out), "--seed", "1", "--json"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    for name in ("annotated.png", "birdseye.png", "results.json", "scene.json", "scene.png"):
        assert (out / name).is_file()
    assert cv2.imread(str(out / "annotated.png")).shape == (416, 416, 3)
    saved = json.loads((out / "results.json").read_text())
    assert saved["summary"] == doc["summary"]
    assert set(doc["summary"]) == {"position", "size", "fused"}
    for method, s in doc["summary"].items():
        assert {"mape_pct", "mape_in_range_pct", "mape_beyond_range_pct"} <= set(s), method
    # recompute the fused MAPE within the effective range from the per-object rows
    near, far = doc["effective_range_m"]
    rows = [r for r in doc["objects"] if r["detected"] and near <= r["true_distance_m"] <= far]
    assert rows
    est = np.array([r["distance_m"] for r in rows])
    truth = np.array([r["true_distance_m"] for r in rows])
    assert doc["summary"]["fused"]["mape_in_range_pct"] == pytest.approx(mape_pct(est, truth))
    # the target on demo scenes: fused MAPE <= 3 % within the effective range
    assert doc["summary"]["fused"]["mape_in_range_pct"] <= 3.0
    assert doc["recall"] == 1.0
    assert all(2.0 <= r["true_distance_m"] <= 20.0 for r in doc["objects"])


def test_demo_table_and_open_without_display(cli, tmp_path, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    code, out, err = cli(
        "demo", "--out", tmp_path, "--objects", "4", "--camera", "paper-fov-linear", "--open"
    )
    assert code == 0, err
    assert "MAPE" in out and "fused" in out
    if sys.platform.startswith("linux"):
        assert "no display found" in err


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--camera", "nope"], "neither a preset"),
        (["--distance-range-m", "5", "1"], "--distance-range-m must be LO HI"),
        (["--max-error-pct", "0"], "--max-error-pct must be a positive"),
        (["--max-error-pct", "nan"], "--max-error-pct must be a positive"),
    ],
)
def test_demo_bad_input(cli, tmp_path, args, message):
    code, _, err = cli("demo", "--out", tmp_path, *args)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1


def test_demo_caps_objects_as_synth_does(cli, tmp_path):
    """--objects had no cap (10^6 ran for hours); synth's counts stop at 1000 per frame, in the same words."""
    for value in ("0", "1001", "1000000"):
        code, out, err = cli("demo", "--out", tmp_path / "out", "--objects", value)
        assert code == 2 and out == ""
        assert err == f"camrange: error: --objects must be from 1 to 1000, got {value}\n"
    assert not (tmp_path / "out").exists()


def test_match_detections_respects_class_and_iou():
    from camrange.detect import Detections

    d = Detections(
        [[0, 0, 10, 10], [0, 0, 10, 10], [50, 50, 60, 60]], [1, 1, 1], [1, 0, 0], ("fence", "person")
    )
    truth = np.array([[0, 0, 10, 10], [52, 52, 62, 62], [80, 80, 90, 90]], dtype=float)
    assert match_detections(truth, ["fence", "fence", "fence"], d).tolist() == [1, 2, -1]
    assert match_detections(truth, ["person", "person", "person"], d).tolist() == [0, -1, -1]


def _rolled_paper_camera(tmp_path, roll_deg, box_px=1.0):
    import dataclasses

    from camrange.camera import save_camera
    from camrange.synth.generate import SYNTH_CAMERAS

    paper = SYNTH_CAMERAS["paper"]
    camera = dataclasses.replace(
        paper,
        pose=paper.pose.replace(roll_deg=roll_deg),
        uncertainty=dataclasses.replace(paper.uncertainty, box_px=box_px),
    )
    return save_camera(camera, tmp_path / f"roll{roll_deg:g}_box{box_px:g}.json")


def test_demo_rolled_90_deg_prints_its_near_limit_before_its_far_limit(cli, tmp_path):
    """Sweep 3: ``demo --camera roll90.json`` printed ``effective range 31.2-28.6 m``."""
    from camrange.camera import load_camera
    from camrange.distance import pixel_shift_error_m

    path = _rolled_paper_camera(tmp_path, 90.0)
    code, out, err = cli("demo", "--out", tmp_path / "d", "--objects", "3", "--camera", path, "--json")
    assert code == 0, err
    near, far = json.loads(out)["effective_range_m"]
    assert 0.0 < near < far
    # the far limit is where a 1 px shift along the (turned) ground line ahead costs 3 %
    assert float(pixel_shift_error_m(load_camera(path), far, 1.0)) / far == pytest.approx(0.03, rel=1e-6)
    code, out, err = cli("demo", "--out", tmp_path / "t", "--objects", "3", "--camera", path)
    assert f"effective range {near:.1f}-{far:.1f} m (1 px <= 3 %)" in out


def test_demo_without_an_effective_range_says_so(cli, tmp_path):
    # the paper camera at 1 px: 0.6 % of error at its 2.4 m blind area, so 0.1 % is met nowhere
    code, out, err = cli("demo", "--out", tmp_path / "d", "--objects", "3", "--max-error-pct", "0.1")
    assert code == 0, err
    assert "no effective range (1 px <= 0.1 %)" in out and "nan" not in out
    code, out, err = cli(
        "demo", "--out", tmp_path / "j", "--objects", "3", "--max-error-pct", "0.1", "--json"
    )
    doc = json.loads(out)
    assert doc["effective_range_m"] == [None, None]
    assert not any(r["in_effective_range"] for r in doc["objects"])
    assert doc["summary"]["fused"]["n_in_range"] == 0


def test_demo_with_exact_box_edges_runs(cli, tmp_path):
    """A camera file with ``box_px: 0`` failed: 'pixel_error_px must be a positive number, got 0.0'."""
    path = _rolled_paper_camera(tmp_path, 0.0, box_px=0.0)
    code, out, err = cli("demo", "--out", tmp_path / "d", "--objects", "3", "--camera", path)
    assert code == 0, err
    assert "effective range 2.4 m to the horizon (exact box edges)" in out


def test_demo_warns_about_a_camera_rolled_beyond_what_a_box_can_tell(tmp_path, cli):
    """As measure does (sweep 3: a demo rolled 60 deg gave AbsRel 0.47 in silence)."""
    code, _, err = cli(
        "demo", "--camera", _rolled_paper_camera(tmp_path, 38.0), "--out", tmp_path / "o", "--objects", "3"
    )
    assert code == 0 and "camrange: warning: the camera is rolled 38 deg: beyond 30 deg" in err, err
    code, _, err = cli(
        "demo", "--camera", _rolled_paper_camera(tmp_path, 4.0), "--out", tmp_path / "p", "--objects", "3"
    )
    assert code == 0 and "rolled" not in err, err


def test_demo_in_a_removed_working_folder_blames_no_out_the_user_did_not_give(tmp_path, monkeypatch, cli):
    """Without --out the default folder cannot be made: it said ``--out camrange-demo: ...`` as if typed."""
    gone = tmp_path / "gone"
    gone.mkdir()
    monkeypatch.chdir(gone)
    gone.rmdir()
    code, out, err = cli("demo")
    assert (code, out) == (2, "")
    assert err.strip() == (
        "camrange: error: the working folder has been removed (the demo writes to camrange-demo in it); "
        "cd to a folder that exists, or give --out a full path"
    )
    code, _, err = cli("demo", "--out", "x")  # a relative --out the user gave is named
    assert code == 2 and err.startswith("camrange: error: --out x: the working folder has been removed")
    code, _, err = cli("demo", "--out", tmp_path / "out", "--objects", "2")  # a full path still works
    assert code == 0, err
    assert (tmp_path / "out" / "results.json").is_file()


def test_demo_writes_to_camrange_demo_without_out(tmp_path, monkeypatch, cli):
    monkeypatch.chdir(tmp_path)
    code, _, err = cli("demo", "--objects", "2")
    assert code == 0, err
    assert (tmp_path / "camrange-demo" / "results.json").is_file()


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="no /dev/full here")
@pytest.mark.parametrize("name", ["annotated.png", "results.json"])
def test_demo_on_a_full_disk_names_the_file(tmp_path, cli, name):
    """``/dev/full`` refuses writes as a full disk does; it said ``could not write images to OUT``
    (the folder, after libpng's ``Write Error``), or ``No space left on device`` alone for results.json."""
    out = tmp_path / "out"
    out.mkdir()
    (out / name).symlink_to("/dev/full")
    code, _, err = cli("demo", "--out", out, "--objects", "2")
    assert code == 2
    assert err.strip() == f"camrange: error: {out / name}: No space left on device"
