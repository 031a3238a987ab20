"""``camrange synth street|corridor`` through the CLI."""

from __future__ import annotations

import json

import pytest

from camrange.camera import Camera, Pinhole, Pose, save_camera
from camrange.synth.io import load_rendering


def test_street_json_and_files(cli, tmp_path):
    code, out, err = cli(
        "synth",
        "street",
        "--out",
        tmp_path,
        "--seed",
        "4",
        "--objects",
        "3",
        "--distance-range-m",
        "3",
        "12",
        "--frames",
        "2",
        "--json",
    )
    assert code == 0, err
    doc = json.loads(out)
    assert [f["seed"] for f in doc["frames"]] == [4, 5]
    for frame in doc["frames"]:
        r = load_rendering(frame["json"])
        assert len(r.objects) == frame["objects"] == 3
        assert all(3.0 <= d <= 12.0 for d in frame["distances_m"])
    assert sorted(p.name for p in tmp_path.iterdir())[:5] == [
        "street_s0004.instance.png",
        "street_s0004.json",
        "street_s0004.labels.png",
        "street_s0004.png",
        "street_s0004.range_m.npy",
    ]


def test_corridor_with_camera_file_and_height(cli, tmp_path):
    cam_file = save_camera(
        Camera(Pinhole(200.0, 200.0, 159.5, 119.5, 320, 240), Pose(1.0)), tmp_path / "c.json"
    )
    code, out, err = cli(
        "synth",
        "corridor",
        "--camera",
        cam_file,
        "--camera-height-m",
        "1.6",
        "--width-m",
        "3",
        "--height-m",
        "2.5",
        "--length-m",
        "12",
        "--position-m",
        "0.5",
        "-2",
        "--out",
        tmp_path / "o",
        "--json",
    )
    assert code == 0, err
    frame = json.loads(out)["frames"][0]
    r = load_rendering(frame["json"])
    assert r.camera.pose.height_m == 1.6 and r.position_m == (0.5, -2.0)
    assert r.scene.width_m == 3.0 and r.scene.height_m == 2.5 and r.scene.length_m == 12.0


def test_table_output(cli, tmp_path):
    code, out, _ = cli("synth", "street", "--out", tmp_path, "--objects", "2")
    assert code == 0 and "street_s0000.json" in out and f"wrote 1 frame(s) to {tmp_path}" in out


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["street", "--camera", "nope"], "neither a preset"),
        (["street", "--distance-range-m", "9", "3"], "--distance-range-m must be LO HI"),
        (["street", "--classes", "fence,dragon"], "unknown class 'dragon'"),
        (["street", "--camera-height-m", "-1"], "--camera-height-m"),
        (["corridor", "--width-m", "-2"], "--width-m must be a positive, finite number of metres"),
        (["corridor", "--position-m", "5", "0"], "outside the corridor"),
        (["corridor", "--camera-height-m", "4"], "outside the corridor"),
        # empty class lists (were a ZeroDivisionError)
        (["street", "--classes", ""], "an empty argument (after --classes)"),  # refused before synth runs
        (["street", "--classes", " , "], "--classes: give at least one class"),
        # every float option finite, the message naming the flag and the value given
        (["corridor", "--length-m", "inf"], "--length-m must be a positive, finite number of metres"),
        (
            ["corridor", "--height-m", "-1"],
            "--height-m must be a positive, finite number of metres up to 10000, got -1",
        ),
        (["corridor", "--width-m", "nan"], "--width-m must be a positive, finite number of metres"),
        (
            ["corridor", "--height-m", "1e308"],
            "--height-m must be a positive, finite number of metres up to 10000",
        ),
        (["corridor", "--position-m", "nan", "0"], "--position-m must be finite X Y (m), got nan 0"),
        (["corridor", "--length-m", "1"], "--length-m must be at least 1.1 m for --doors"),
        (["street", "--distance-range-m", "2", "inf"], "--distance-range-m must be LO HI"),
        (["street", "--camera-height-m", "inf"], "--camera-height-m must be a positive, finite number"),
        # named by the flag, not Pose's field (was `--camera-height-m: height_m must be at most ...`)
        (
            ["street", "--camera-height-m", "20000"],
            "error: --camera-height-m must be at most 10000 m, got 20000",
        ),
        (["street", "--seed", "-1"], "--seed must be a non-negative integer, got -1"),
        (["corridor", "--seed", "-1"], "--seed must be a non-negative integer, got -1"),
    ],
)
def test_bad_input_is_one_line_exit_2(cli, tmp_path, args, message):
    code, _, err = cli("synth", *args, "--out", tmp_path)
    assert code == 2
    assert message in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


@pytest.mark.parametrize("kind", ["street", "corridor"])
def test_out_naming_a_file_is_one_line_exit_2(cli, tmp_path, kind):
    taken = tmp_path / "taken"
    taken.write_text("")
    code, _, err = cli("synth", kind, "--out", taken)
    assert code == 2 and err == f"camrange: error: --out {taken}: exists and is not a folder\n"
    code, _, err = cli("synth", kind, "--out", taken / "sub")
    assert (
        code == 2 and err == f"camrange: error: --out {taken / 'sub'}: {taken} exists and is not a folder\n"
    )


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--seed", "-1"], "--seed must be a non-negative integer, got -1"),
        (["--max-error-pct", "nan"], "--max-error-pct must be a positive, finite number of percent, got nan"),
        (
            ["--distance-range-m", "2", "inf"],
            "--distance-range-m must be LO HI with 0 < LO <= HI (m), both finite",
        ),
    ],
)
def test_demo_bad_options_name_their_flag(cli, tmp_path, args, message):
    code, _, err = cli("demo", "--out", tmp_path / "d", *args)
    assert code == 2 and message in err and len(err.splitlines()) == 1
    assert not (tmp_path / "d").exists()  # refused before any work


@pytest.mark.parametrize(
    ("args", "message"),
    [
        # no upper bound before: a huge count ran for hours (10,000 people: 90 s) or exhausted memory
        (["street", "--frames", "100001"], "--frames must be from 1 to 100000, got 100001"),
        (["corridor", "--frames", "9223372036854775807"], "--frames must be from 1 to 100000"),
        # beyond int64: refused as the flag is read (tests/test_cli_whole_flags.py)
        (
            ["corridor", "--frames", "10000000000000000000"],
            "Invalid value for '--frames': '10000000000000000000' is",
        ),
        (["street", "--objects", "1001"], "--objects must be from 0 to 1000, got 1001"),
        (["corridor", "--objects", "1000000"], "--objects must be from 0 to 1000, got 1000000"),
        (["corridor", "--doors", "5000"], "--doors must be from 0 to 1000, got 5000"),
        (["corridor", "--windows", "1001"], "--windows must be from 0 to 1000, got 1001"),
        # the lower bounds, as before (click's range check), now worded as the caps
        (["street", "--frames", "0"], "--frames must be from 1 to 100000, got 0"),
        (["corridor", "--doors", "-1"], "--doors must be from 0 to 1000, got -1"),
    ],
)
def test_counts_are_capped_with_the_cap_in_the_message(cli, tmp_path, args, message):
    code, out, err = cli("synth", *args, "--out", tmp_path / "o")
    assert code == 2 and out == "" and err.startswith(f"camrange: error: {message}")
    assert len(err.splitlines()) == 1
    assert not (tmp_path / "o").exists()  # refused before any work


def test_counts_at_their_caps_are_accepted():
    from camrange.cli.synth import MAX_FRAMES, MAX_PER_FRAME, check_count

    check_count("--frames", MAX_FRAMES, 1, MAX_FRAMES)
    check_count("--objects", 0, 0, MAX_PER_FRAME)
    check_count("--doors", MAX_PER_FRAME, 0, MAX_PER_FRAME)
