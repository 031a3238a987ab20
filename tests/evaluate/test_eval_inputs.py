"""``camrange eval kitti|synth``: repeated folders, and KITTI objects behind the camera (no shared data)."""

from __future__ import annotations

import json
from pathlib import PurePath

import cv2
import numpy as np
import pytest

from camrange.errors import CamrangeError
from camrange.evaluate.frames import folder_prefixes
from camrange.evaluate.kitti import KittiFrame, evaluate_frame

P2 = "P2: 721.5 0 609.6 44.9 0 721.5 172.9 0.2 0 0 1 0.003\n"
CAR = "Car 0.00 0 -1.57 599.4 156.4 629.8 189.3 2.2 1.6 3.9 1.5 1.6 30.0 -1.56\n"
VAN = "Van 0.00 0 -1.57 300.0 150.0 380.0 200.0 2.2 1.9 4.5 -6.0 1.6 20.0 -1.56\n"


@pytest.fixture
def kitti(tmp_path):
    """A two-frame KITTI object folder (one car, then one car and one van)."""
    root = tmp_path / "object"
    for sub in ("label_2", "image_2", "calib"):
        (root / sub).mkdir(parents=True)
    for name, labels in (("000000", CAR), ("000001", CAR + VAN)):
        (root / "label_2" / f"{name}.txt").write_text(labels)
        (root / "calib" / f"{name}.txt").write_text(P2)
        cv2.imwrite(str(root / "image_2" / f"{name}.png"), np.zeros((375, 1242, 3), np.uint8))
    return root


def run_json(cli, *args):
    code, out, err = cli("eval", *args, "--json")
    return code, (json.loads(out) if out.strip() else None), err


def test_the_same_kitti_folder_twice_is_evaluated_once(cli, kitti, tmp_path):
    """``eval kitti D D`` counted every frame twice (4 frames, 6 objects) and said nothing."""
    code, once, _ = run_json(cli, "kitti", kitti)
    assert code == 0 and (once["n_frames"], once["n"]) == (2, 3)
    link = tmp_path / "link"
    link.symlink_to(kitti, target_is_directory=True)
    code, doc, err = run_json(cli, "kitti", kitti, kitti, link)
    assert code == 0 and (doc["n_frames"], doc["n"]) == (2, 3)
    assert doc["abs_rel"] == once["abs_rel"] and doc["dirs"] == [str(kitti)]
    assert err.splitlines() == [
        f"camrange: warning: {kitti} given twice; evaluated once",
        f"camrange: warning: {link} is the same folder as {kitti}; evaluated once",
    ]


def test_the_same_synth_folder_twice_is_evaluated_once(cli, tmp_path):
    frames = tmp_path / "frames"
    assert cli("synth", "street", "--out", frames, "--objects", "2")[0] == 0
    code, once, _ = run_json(cli, "synth", frames)
    code, doc, err = run_json(cli, "synth", frames, frames)
    assert code == 0 and doc["n_frames"] == once["n_frames"] == 1 and doc["n"] == once["n"]
    assert err == f"camrange: warning: {frames} given twice; evaluated once\n"


@pytest.mark.parametrize(
    ("z", "shown"),
    [("-3.0", "-3"), ("0.0", "0"), ("-1000", "-1000")],  # -1000: KITTI's "no 3D box" (results files)
)
def test_an_object_behind_the_camera_skips_its_frame_with_the_reason(cli, kitti, z, shown):
    """A label whose location z <= 0 was evaluated against a box that cannot be it (exit 0)."""
    path = kitti / "label_2" / "000001.txt"
    path.write_text(CAR + VAN.replace(" 20.0 ", f" {z} "))
    code, doc, err = run_json(cli, "kitti", kitti)
    assert code == 1  # the batch goes on, then says a frame was skipped
    assert doc["n_frames"] == 1 and doc["n"] == 1
    reason = f"{path}: object 1 (Van) of frame 000001: behind the camera (location z = {shown} m; "
    assert doc["skipped"] == [
        {"frame": "000001", "reason": reason + "a labelled object must be in front, z > 0)"}
    ]
    assert err.startswith(f"camrange: skipped 000001: {reason}") and err.count("\n") == 1


def test_evaluate_frame_refuses_an_object_behind_the_camera(kitti):
    label = kitti / "label_2" / "000000.txt"
    label.write_text(CAR.replace(" 30.0 ", " -30.0 "))
    frame = KittiFrame("000000", kitti / "image_2" / "000000.png", kitti / "calib" / "000000.txt", label)
    with pytest.raises(CamrangeError, match=r"object 0 \(Car\) of frame 000000: behind the camera"):
        evaluate_frame(frame)


def test_two_kitti_folders_of_one_name_get_distinct_frame_names(cli, kitti, tmp_path):
    """``a/object`` and ``b/object`` were both prefixed ``object/``: two frames took each name."""
    import shutil

    a, b = tmp_path / "a" / "object", tmp_path / "b" / "object"
    for folder in (a, b):
        shutil.copytree(kitti, folder)
    (b / "image_2" / "000001.png").unlink()
    code, doc, err = run_json(cli, "kitti", a, b)
    assert code == 1 and doc["n_frames"] == 3
    assert doc["skipped"] == [{"frame": "b/object/000001", "reason": doc["skipped"][0]["reason"]}]
    assert "camrange: skipped b/object/000001: " in err
    report = tmp_path / "report"
    assert run_json(cli, "kitti", a, b, "--report", report)[0] == 1
    frames = [line.split(",")[0] for line in (report / "objects.csv").read_text().splitlines()[1:]]
    assert frames == ["a/object/000000", "a/object/000001", "a/object/000001", "b/object/000000"]


@pytest.mark.parametrize(
    ("roots", "prefixes"),
    [
        ([], []),
        (["data/run"], [""]),  # one folder: the frame names as they are
        (["data/kitti/object", "data/kitti/tracking/0001"], ["object/", "0001/"]),  # names differ: as before
        (["a/run", "b/run"], ["a/run/", "b/run/"]),
        (["a/run", "b/run", "other"], ["a/run/", "b/run/", "other/"]),
        (["run", "x/run"], ["run/", "x/run/"]),  # the whole path as given at most
        (["a/x/run", "b/x/run"], ["a/x/run/", "b/x/run/"]),
        (["/d/a/run", "/d/b/run"], ["a/run/", "b/run/"]),
        # "." and paths with "..": read resolved (test_eval_folder_checks.py)
        (["run", "./run"], ["run/", "run/"]),  # the same path (eval says it once and evaluates it once)
    ],
)
def test_folder_prefixes(roots, prefixes):
    assert folder_prefixes(roots) == prefixes
    if len({PurePath(r) for r in roots}) == len(roots):  # paths that differ: prefixes that differ
        assert len(set(prefixes)) == len(prefixes)
