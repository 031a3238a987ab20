"""``camrange demo``: the README's first command, run as a user runs it (a subprocess)."""

from __future__ import annotations

import json
import subprocess
import sys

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
