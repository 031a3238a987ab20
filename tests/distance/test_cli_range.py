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


def _sweep_camera(tmp_path, name: str, **pose: float):
    import math

    from camrange.camera import Pinhole

    # sweep 3's cameras: 640x480, 60 deg horizontal FOV (fx = 320 / tan 30 deg), 1.5 m
    f = 320.0 / math.tan(math.radians(30.0))
    return save_camera(Camera(Pinhole(f, f, 319.5, 239.5, 640, 480), Pose(1.5, **pose)), tmp_path / name)


def test_range_rolled_camera_table_agrees_with_its_limits(cli, tmp_path) -> None:
    """Sweep 3: roll30.json printed 3.530 m (near) to 45.679 m (far) and 30.85 % at 3.53 m."""
    path = _sweep_camera(tmp_path, "roll30.json", pitch_deg=3.0, roll_deg=30.0)
    code, out, err = cli("range", "--camera", path, "--json")
    assert code == 0, err
    doc = json.loads(out)
    level = json.loads(
        cli("range", "--camera", _sweep_camera(tmp_path, "lvl.json", pitch_deg=3.0), "--json")[1]
    )
    assert doc["far_m"] == pytest.approx(level["far_m"], rel=1e-9)  # 39.545 m: the roll turns the line
    assert doc["near_m"] < level["near_m"]  # the turned line leaves the 640 px wide image farther down
    inside = [r for r in doc["table"] if doc["near_m"] - 1e-9 <= r["distance_m"] <= doc["far_m"] + 1e-9]
    assert {round(r["distance_m"], 6) for r in inside} >= {round(doc["near_m"], 6), 5.0, 10.0, 20.0}
    assert all(abs(r["error_pct"]) <= 5.0 + 1e-6 for r in inside)


def test_range_roll_90_near_before_far(cli, tmp_path) -> None:
    """Sweep 3: roll90.json printed 31.186 m (near) to 28.622 m (far)."""
    code, out, err = cli(
        "range", "--camera", _sweep_camera(tmp_path, "r90.json", pitch_deg=3.0, roll_deg=90.0)
    )
    assert code == 0, err
    assert "effective range for 5 % error at 1 px: 2.310 m (near) to 39.545 m (far)" in out


def test_range_no_effective_range_is_one_line(cli, paper_camera) -> None:
    # the paper camera at 1 px: 1.41 % at its blind area (2.4 m), so 0.5 % is met nowhere
    code, out, err = cli("range", "--camera", paper_camera, "--max-error-pct", "0.5")
    assert code == 0 and err == ""
    assert out.splitlines()[0] == (
        "effective range for 0.5 % error at 1 px: none (near) to none (far): "
        "no ground straight ahead in view meets it"
    )
    doc = json.loads(cli("range", "--camera", paper_camera, "--max-error-pct", "0.5", "--json")[1])
    assert doc["near_m"] is None and doc["far_m"] is None


def test_range_camera_looking_straight_down_has_no_horizon_row(cli, tmp_path) -> None:
    """Sweep 3: cj_pitch_90.json printed horizon row: -9051691619296855040.000 px."""
    path = _sweep_camera(tmp_path, "down.json", pitch_deg=90.0)
    code, out, err = cli("range", "--camera", path)
    assert code == 0, err
    assert "horizon row: none (no horizon in view)" in out
    doc = json.loads(cli("range", "--camera", path, "--json")[1])
    assert doc["horizon_row_px"] is None
    # the ground straight ahead runs from the nadir (the principal point) up to the top row,
    # h cy / f = 0.650 m; one row there is h / f = 2.7 mm, 5 % of 0.054 m
    assert doc["near_m"] == pytest.approx(1.5 / (320 * 3**0.5) / 0.05, rel=0.01)
    assert doc["far_m"] == pytest.approx(1.5 * 240 / (320 * 3**0.5), rel=1e-6)
