"""`camrange range` through main() and once through a subprocess."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from camrange.camera import Camera, FovLinear, Pose, save_camera


@pytest.fixture
def paper_camera(tmp_path):
    return save_camera(Camera(FovLinear(49.61, 53.07, 416, 416), Pose(1.2)), tmp_path / "paper.json")


def test_range_json(cli, paper_camera) -> None:
    code, out, err = cli(
        "range", "--camera", paper_camera, "--max-error-pct", "5", "--pixel-error-px", "2.5", "--json"
    )
    assert code == 0, err
    doc = json.loads(out)
    assert doc["near_m"] == pytest.approx(2.403, abs=1e-3)  # blind area (paper: 2.4 m)
    assert 9.5 < doc["far_m"] < 11.0  # paper: 10 m
    assert doc["blind_area_m"] == pytest.approx(doc["near_m"])
    rows = {round(r["distance_m"], 6): r for r in doc["table"]}
    assert rows[round(doc["far_m"], 6)]["error_pct"] == pytest.approx(5.0, rel=1e-6)
    assert all(r["error_m"] > 0 for r in doc["table"])


def test_range_text(cli, paper_camera) -> None:
    code, out, _ = cli("range", "--camera", paper_camera, "--max-error-pct", "5")
    assert code == 0
    assert "effective range for 5 % error at 1 px: 2.403 m (near)" in out
    assert "10.000     0.192" in out  # 1 px at 10 m (0.196 in the paper's 2a/416 arithmetic)


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--max-error-pct", "0"], "--max-error-pct"),
        (["--pixel-error-px", "-1"], "--pixel-error-px"),
    ],
)
def test_range_bad_numbers(cli, paper_camera, args, needle) -> None:
    code, out, err = cli("range", "--camera", paper_camera, *args)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and needle in err


def test_range_bad_camera_file(cli, tmp_path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text('{"model": "pinhole"}')
    code, _, err = cli("range", "--camera", bad)
    assert code == 2 and err.count("\n") == 1 and "intrinsics is missing" in err
    code, _, err = cli("range", "--camera", tmp_path / "missing.json")
    assert code == 2 and "cannot read camera file" in err


def test_range_subprocess(paper_camera) -> None:
    proc = subprocess.run(
        [
            sys.executable,
            "-c",
            "import sys; from camrange.cli import main; sys.exit(main())",
            "range",
            "--camera",
            str(paper_camera),
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["far_m"] > 20.0  # 1 px, 5 %


def test_range_camera_seeing_no_ground(cli, tmp_path) -> None:
    from camrange.camera import Pinhole

    up = save_camera(
        Camera(Pinhole(300.0, 300.0, 319.5, 239.5, 640, 480), Pose(2.0, pitch_deg=-60.0)),
        tmp_path / "sky.json",
    )
    code, out, _ = cli("range", "--camera", up)
    assert code == 0 and "none (near) to none (far)" in out
    code, out, _ = cli("range", "--camera", up, "--json")
    doc = json.loads(out)
    assert doc["near_m"] is None and doc["far_m"] is None and doc["table"] == []
