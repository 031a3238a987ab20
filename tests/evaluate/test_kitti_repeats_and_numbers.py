"""``eval kitti`` bad input: frames reached twice, tracking frame numbers, absurd P2 translations.

Small KITTI folders written here (no shared data needed): the label line is
KITTI's format (``type truncated occluded alpha x0 y0 x1 y1 h w l x y z ry``),
the P2 line KITTI's calib/000000.txt rounded.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import cv2
import numpy as np
import pytest

from camrange.camera import read_kitti_calib
from camrange.errors import CamrangeError

P2 = "P2: 721.5 0 609.6 44.9 0 721.5 172.9 0.2 0 0 1 0.003\n"
CAR = "Car 0.00 0 -1.57 599.4 156.4 629.8 189.3 1.5 1.6 3.9 1.5 1.6 30.0 -1.56\n"


def _image(path):
    path.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(path), np.zeros((375, 1242, 3), np.uint8))


def _object_folder(root, names=("000000", "000001")):
    for sub in ("label_2", "image_2", "calib"):
        (root / sub).mkdir(parents=True)
    for name in names:
        (root / "label_2" / f"{name}.txt").write_text(CAR)
        (root / "calib" / f"{name}.txt").write_text(P2)
        _image(root / "image_2" / f"{name}.png")
    return root


def _tracking_folder(root, frames=(0, 1), first_field=None):
    """Sequence 0001, one car per frame; *first_field* replaces the last line's frame number."""
    for sub in ("label_2", "calib"):
        (root / sub).mkdir(parents=True)
    lines = [f"{n} 0 {CAR}" for n in frames]
    if first_field is not None:
        lines[-1] = f"{first_field} 0 {CAR}"
    (root / "label_2" / "0001.txt").write_text("".join(lines))
    (root / "calib" / "0001.txt").write_text(P2)
    for n in frames:
        _image(root / "image_2" / "0001" / f"{n:06d}.png")
    return root


def _link_frame(src, dst, name):
    for sub, ext in (("label_2", "txt"), ("calib", "txt"), ("image_2", "png")):
        (dst / sub).mkdir(parents=True, exist_ok=True)
        os.symlink(src / sub / f"{name}.{ext}", dst / sub / f"{name}.{ext}")


# --- a frame reached twice (sweep 12, finding 1) ---------------------------------------


def test_an_object_frame_linked_from_another_folder_is_evaluated_once(cli, tmp_path):
    obj = _object_folder(tmp_path / "obj")
    _link_frame(obj, tmp_path / "obj2", "000001")
    code, out, err = cli("eval", "kitti", obj, tmp_path / "obj2", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert (doc["n"], doc["n_frames"]) == (2, 2)  # was 3 objects in 3 frames, in silence
    assert err == (
        "camrange: warning: obj2/000001 is the same frame as obj/000001 (the same label file and image); "
        "evaluated once\n"
    )


def test_a_frame_linked_in_the_same_folder_is_evaluated_once(cli, tmp_path):
    obj = _object_folder(tmp_path / "obj", names=("000000",))
    for sub, ext in (("label_2", "txt"), ("calib", "txt"), ("image_2", "png")):
        os.symlink(f"000000.{ext}", obj / sub / f"000007.{ext}")
    code, out, err = cli("eval", "kitti", obj, "--json")
    assert code == 0, err
    assert json.loads(out)["n_frames"] == 1
    assert "000007 is the same frame as 000000" in err


def test_the_same_label_file_with_another_image_is_another_frame(cli, tmp_path):
    obj = _object_folder(tmp_path / "obj", names=("000000",))
    os.symlink("000000.txt", obj / "label_2" / "000001.txt")
    os.symlink("000000.txt", obj / "calib" / "000001.txt")
    _image(obj / "image_2" / "000001.png")
    code, out, err = cli("eval", "kitti", obj, "--json")
    assert code == 0 and err == ""
    assert json.loads(out)["n_frames"] == 2


def test_a_linked_tracking_sequence_is_said_in_one_line(cli, tmp_path):
    trk = _tracking_folder(tmp_path / "trk", frames=(0, 1, 2))
    trk2 = tmp_path / "trk2"
    for sub in ("label_2", "calib"):
        (trk2 / sub).mkdir(parents=True)
        os.symlink(trk / sub / "0001.txt", trk2 / sub / "0001.txt")
    (trk2 / "image_2").mkdir()
    os.symlink(trk / "image_2" / "0001", trk2 / "image_2" / "0001")
    code, out, err = cli("eval", "kitti", trk, trk2, "--json")
    assert code == 0, err
    assert json.loads(out)["n_frames"] == 3
    assert err == (
        "camrange: warning: 3 frames of trk2/0001 (000000 to 000002) are the same frames as in trk/0001 "
        "(the same label file and images); evaluated once\n"
    )


def test_tracking_frames_of_one_label_file_are_told_apart_by_number(cli, tmp_path):
    """Sequence 0002 links 0001's label file; its one image is 0001's frame 1: only frame 1 repeats."""
    trk = _tracking_folder(tmp_path / "trk", frames=(0, 1))
    os.symlink("0001.txt", trk / "label_2" / "0002.txt")
    os.symlink("0001.txt", trk / "calib" / "0002.txt")
    (trk / "image_2" / "0002").mkdir()
    os.symlink("../0001/000001.png", trk / "image_2" / "0002" / "000001.png")
    code, out, err = cli("eval", "kitti", trk, "--json")
    assert code == 1  # 0002/000000 has no image
    doc = json.loads(out)
    assert doc["n_frames"] == 2 and [s["frame"] for s in doc["skipped"]] == ["0002/000000"]
    assert "camrange: warning: 0002/000001 is the same frame as 0001/000001 " in err


# --- a frame reached twice with calib files that disagree ------------------------------
# The same image and objects through another P2 is another measurement: the true distance
# (from camera 2's centre, P2's 4th column) and every estimate (P2's focal length) change.
# It was deduplicated and the first folder's calib used, in silence; now both are evaluated,
# with a warning that names both calib files, so that the result does not depend on the
# order of the folders and the user learns that the objects count twice.

OTHER_P2 = "P2: 707.0 0 604.0 45.7 0 707.0 180.5 -0.3 0 0 1 0.005\n"  # KITTI's 2011_09_26 drives, rounded


def _link_objects(src, dst, name, p2):
    """Folder *dst* with links to *src*'s label file and image of frame *name*, and its own calib."""
    for sub, ext in (("label_2", "txt"), ("image_2", "png")):
        (dst / sub).mkdir(parents=True, exist_ok=True)
        os.symlink(src / sub / f"{name}.{ext}", dst / sub / f"{name}.{ext}")
    (dst / "calib").mkdir(exist_ok=True)
    (dst / "calib" / f"{name}.txt").write_text(p2)


def test_a_linked_object_frame_with_another_p2_is_evaluated_with_each(cli, tmp_path):
    obj = _object_folder(tmp_path / "obj")
    _link_objects(obj, tmp_path / "obj2", "000001", OTHER_P2)
    code, out, err = cli("eval", "kitti", obj, tmp_path / "obj2", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert (doc["n"], doc["n_frames"]) == (3, 3)  # was (2, 2): obj2's calib never read, in silence
    assert err == (
        "camrange: warning: obj2/000001 has the same label file and image as obj/000001 but another P2 "
        f"({tmp_path / 'obj2' / 'calib' / '000001.txt'}, not {obj / 'calib' / '000001.txt'}); "
        "evaluated with each, so its 1 object counts twice\n"
    )


def test_a_copy_of_the_calib_is_the_same_frame(cli, tmp_path):
    """Another file with the same P2 (CRLF line ends and another line too): nothing of it differs."""
    obj = _object_folder(tmp_path / "obj")
    copy = P2.replace("\n", "\r\n") + "R0_rect: 1 0 0 0 1 0 0 0 1\r\n"
    _link_objects(obj, tmp_path / "obj2", "000001", copy)
    code, out, err = cli("eval", "kitti", obj, tmp_path / "obj2", "--json")
    assert code == 0, err
    assert json.loads(out)["n_frames"] == 2
    assert err == (
        "camrange: warning: obj2/000001 is the same frame as obj/000001 (the same label file and image); "
        "evaluated once\n"
    )


def test_a_third_copy_is_the_repeat_of_the_one_with_its_p2(cli, tmp_path):
    obj = _object_folder(tmp_path / "obj", names=("000001",))
    _link_objects(obj, tmp_path / "b", "000001", OTHER_P2)
    _link_objects(obj, tmp_path / "c", "000001", OTHER_P2)
    code, out, err = cli("eval", "kitti", obj, tmp_path / "b", tmp_path / "c", "--json")
    assert code == 0, err
    assert json.loads(out)["n_frames"] == 2
    assert err.splitlines() == [  # left out: said before the frames; evaluated twice: said after them
        "camrange: warning: c/000001 is the same frame as b/000001 (the same label file and image); "
        "evaluated once",
        "camrange: warning: b/000001 has the same label file and image as obj/000001 but another P2 "
        f"({tmp_path / 'b' / 'calib' / '000001.txt'}, not {obj / 'calib' / '000001.txt'}); "
        "evaluated with each, so its 1 object counts twice",
    ]


def test_a_linked_tracking_sequence_with_another_p2_is_said_in_one_line(cli, tmp_path):
    trk = _tracking_folder(tmp_path / "trk", frames=(0, 1, 2))
    trk2 = tmp_path / "trk2"
    (trk2 / "label_2").mkdir(parents=True)
    os.symlink(trk / "label_2" / "0001.txt", trk2 / "label_2" / "0001.txt")
    (trk2 / "calib").mkdir()
    (trk2 / "calib" / "0001.txt").write_text(OTHER_P2)
    (trk2 / "image_2").mkdir()
    os.symlink(trk / "image_2" / "0001", trk2 / "image_2" / "0001")
    code, out, err = cli("eval", "kitti", trk, trk2, "--json")
    assert code == 0, err
    assert json.loads(out)["n_frames"] == 6
    assert err == (
        "camrange: warning: 3 frames of trk2/0001 (000000 to 000002) have the same label file and images "
        f"as in trk/0001 but another P2 ({trk2 / 'calib' / '0001.txt'}, not {trk / 'calib' / '0001.txt'}); "
        "evaluated with each, so their 3 objects count twice\n"
    )


@pytest.mark.parametrize("bad_first", [False, True])
def test_a_copy_with_an_unreadable_calib_is_skipped_without_counting_twice(cli, tmp_path, bad_first):
    """Only one copy is evaluated: its skip line says the calib, and no warning says "count twice"."""
    obj = _object_folder(tmp_path / "obj", names=("000000",))
    _link_objects(obj, tmp_path / "bad", "000000", "garbage\n")
    dirs = [tmp_path / "bad", obj] if bad_first else [obj, tmp_path / "bad"]
    code, out, err = cli("eval", "kitti", *dirs, "--json")
    assert code == 1  # the skipped frame
    doc = json.loads(out)
    assert doc["n_frames"] == 1
    reason = f"{tmp_path / 'bad' / 'calib' / '000000.txt'}: no P2 line"
    assert doc["skipped"] == [{"frame": "bad/000000", "reason": reason}]
    assert err == f"camrange: skipped bad/000000: {reason}\n"  # was a warning that its objects count twice


def test_a_copy_with_another_p2_is_compared_past_an_unreadable_one(cli, tmp_path):
    obj = _object_folder(tmp_path / "obj", names=("000000",))
    _link_objects(obj, tmp_path / "bad", "000000", "garbage\n")
    _link_objects(obj, tmp_path / "other", "000000", OTHER_P2)
    code, out, err = cli("eval", "kitti", tmp_path / "bad", obj, tmp_path / "other", "--json")
    assert code == 1
    assert json.loads(out)["n_frames"] == 2
    assert err.splitlines() == [  # the warning is said once the frames are evaluated, after the skip
        f"camrange: skipped bad/000000: {tmp_path / 'bad' / 'calib' / '000000.txt'}: no P2 line",
        "camrange: warning: other/000000 has the same label file and image as obj/000000 but another P2 "
        f"({tmp_path / 'other' / 'calib' / '000000.txt'}, not {obj / 'calib' / '000000.txt'}); "
        "evaluated with each, so its 1 object counts twice",
    ]


def test_one_calib_for_every_frame_keeps_a_repeat_a_repeat(cli, tmp_path):
    obj = _object_folder(tmp_path / "obj")
    _link_objects(obj, tmp_path / "obj2", "000001", OTHER_P2)
    calib = tmp_path / "one.txt"
    calib.write_text(P2)
    code, out, err = cli("eval", "kitti", obj, tmp_path / "obj2", "--calib", calib, "--json")
    assert code == 0, err
    assert json.loads(out)["n_frames"] == 2
    assert "obj2/000001 is the same frame as obj/000001" in err


# --- "count twice" said from what was evaluated ----------------------------------------
# The warning was decided when the frames were listed, before any was evaluated: a copy then
# skipped for a reason of its own (its P2 puts camera 2 inside a box, or an object behind the
# camera skips every copy) still "counted twice". It is now said after the last frame, from
# the copies evaluated, with the number of objects that count twice in the summary's n.

#: Camera 2's centre, -K^-1 p4 (read_kitti_calib), at (1.5, 0, 30) m: CAR's bottom centre, so
#: that its true distance is 0 and its frame is skipped (x: -(t1 - cx t3) / fx, with t3 = -30).
INSIDE_P2 = "P2: 721.5 0 609.6 -19370.25 0 721.5 172.9 -5187 0 0 1 -30.0\n"
#: Another car, 15 m ahead and 3 m to the left: outside CAR's footprint, valid with INSIDE_P2 too.
CAR_LEFT = CAR.replace(" 1.5 1.6 30.0 ", " -3.0 1.6 15.0 ")


def test_a_copy_skipped_with_its_p2_does_not_count_twice(cli, tmp_path):
    obj = _object_folder(tmp_path / "obj", names=("000000",))
    _link_objects(obj, tmp_path / "inside", "000000", INSIDE_P2)
    code, out, err = cli("eval", "kitti", obj, tmp_path / "inside", "--json")
    assert code == 1  # the skipped copy
    doc = json.loads(out)
    assert (doc["n"], doc["n_frames"]) == (1, 1)  # the figures were right: only the warning was wrong
    assert err == (  # was also "... evaluated with each, so its objects count twice"
        f"camrange: skipped inside/000000: {tmp_path / 'inside' / 'label_2' / '000000.txt'}: object 0 "
        "(Car) of frame 000000: its 3D box gives a true distance of 0 m (the camera would stand inside "
        "its footprint)\n"
    )


def test_a_frame_skipped_with_every_p2_does_not_count_twice(cli, tmp_path):
    obj = _object_folder(tmp_path / "obj", names=("000000",))
    (obj / "label_2" / "000000.txt").write_text(CAR.replace(" 30.0 ", " -5.0 "))  # behind the camera
    _link_objects(obj, tmp_path / "other", "000000", OTHER_P2)
    code, out, err = cli("eval", "kitti", obj, tmp_path / "other", "--json")
    assert code == 1
    assert json.loads(out)["n_frames"] == 0
    assert [line.split(":")[:2] for line in err.splitlines()] == [  # was a "count twice" line first
        ["camrange", " skipped obj/000000"],
        ["camrange", " skipped other/000000"],
    ]


def test_a_copy_is_compared_with_the_first_copy_evaluated(cli, tmp_path):
    """The first copy is skipped with its P2: the third is said against the second, not the first."""
    obj = _object_folder(tmp_path / "obj", names=("000000",))
    _link_objects(obj, tmp_path / "inside", "000000", INSIDE_P2)
    _link_objects(obj, tmp_path / "other", "000000", OTHER_P2)
    code, out, err = cli("eval", "kitti", tmp_path / "inside", obj, tmp_path / "other", "--json")
    assert code == 1
    assert json.loads(out)["n_frames"] == 2
    lines = err.splitlines()
    assert len(lines) == 2 and lines[0].startswith("camrange: skipped inside/000000: ")
    assert lines[1] == (  # was "... as inside/000000 but another P2 (..., not inside/calib/000000.txt)"
        "camrange: warning: other/000000 has the same label file and image as obj/000000 but another P2 "
        f"({tmp_path / 'other' / 'calib' / '000000.txt'}, not {obj / 'calib' / '000000.txt'}); "
        "evaluated with each, so its 1 object counts twice"
    )


def test_a_tracking_sequence_counts_only_its_frames_evaluated_with_each_p2(cli, tmp_path):
    """Frame 1's car surrounds camera 2 of trk2's P2: 2 of 3 frames, and their 3 objects, count twice."""
    trk = tmp_path / "trk"
    for sub in ("label_2", "calib"):
        (trk / sub).mkdir(parents=True)
    lines = [f"0 0 {CAR_LEFT}", f"0 1 {CAR_LEFT}", f"1 0 {CAR}", f"2 0 {CAR_LEFT}"]
    (trk / "label_2" / "0001.txt").write_text("".join(lines))
    (trk / "calib" / "0001.txt").write_text(P2)
    for n in (0, 1, 2):
        _image(trk / "image_2" / "0001" / f"{n:06d}.png")
    trk2 = tmp_path / "trk2"
    (trk2 / "label_2").mkdir(parents=True)
    os.symlink(trk / "label_2" / "0001.txt", trk2 / "label_2" / "0001.txt")
    (trk2 / "calib").mkdir()
    (trk2 / "calib" / "0001.txt").write_text(INSIDE_P2)
    (trk2 / "image_2").mkdir()
    os.symlink(trk / "image_2" / "0001", trk2 / "image_2" / "0001")
    code, out, err = cli("eval", "kitti", trk, trk2, "--json")
    assert code == 1
    doc = json.loads(out)
    assert (doc["n"], doc["n_frames"]) == (7, 5)  # 4 objects with trk's P2, 3 with trk2's
    assert [s["frame"] for s in doc["skipped"]] == ["trk2/0001/000001"]
    assert err.splitlines()[1:] == [  # was "3 frames ... so their objects count twice"
        "camrange: warning: 2 frames of trk2/0001 (000000 to 000002) have the same label file and images "
        f"as in trk/0001 but another P2 ({trk2 / 'calib' / '0001.txt'}, not {trk / 'calib' / '0001.txt'}); "
        "evaluated with each, so their 3 objects count twice"
    ]


def test_a_frame_without_objects_evaluated_with_each_p2_counts_twice_among_the_frames(cli, tmp_path):
    obj = _object_folder(tmp_path / "obj", names=("000000",))
    (obj / "label_2" / "000000.txt").write_text("")
    _link_objects(obj, tmp_path / "other", "000000", OTHER_P2)
    code, out, err = cli("eval", "kitti", obj, tmp_path / "other", "--json")
    assert code == 0, err
    assert (json.loads(out)["n"], json.loads(out)["n_frames"]) == (0, 2)
    assert err.endswith("evaluated with each, so the frame counts twice (it has no objects)\n")


def test_the_library_says_count_twice_once_the_frames_are_evaluated(tmp_path):
    from camrange.evaluate.kitti import iter_kitti_results

    obj = _object_folder(tmp_path / "obj", names=("000000",))
    _link_objects(obj, tmp_path / "other", "000000", OTHER_P2)
    warnings: list[str] = []
    results = iter_kitti_results([obj, tmp_path / "other"], warnings=warnings)
    assert warnings == []  # nothing is evaluated yet
    assert len(list(results)) == 2
    assert warnings == [
        f"other/000000 has the same label file and image as obj/000000 but another P2 "
        f"({tmp_path / 'other' / 'calib' / '000000.txt'}, not {obj / 'calib' / '000000.txt'}); "
        "evaluated with each, so its 1 object counts twice"
    ]


def test_count_twice_is_said_after_the_skipped_lines_and_before_the_table(tmp_path):
    """In a terminal (stdout and stderr one stream) the warning comes just above the figures."""
    obj = _object_folder(tmp_path / "obj")
    _link_objects(obj, tmp_path / "other", "000001", OTHER_P2)
    _link_objects(obj, tmp_path / "inside", "000000", INSIDE_P2)
    run = subprocess.run(
        [sys.executable, "-m", "camrange", "eval", "kitti", "obj", "other", "inside"],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        check=False,
    )
    assert run.returncode == 1
    lines = run.stdout.splitlines()
    assert lines[0].startswith("camrange: skipped inside/000000: ")
    assert lines[1].startswith("camrange: warning: other/000001 has the same label file and image as obj/")
    assert lines[2].startswith("kitti: 3 objects in 3 frames, ")


# --- three copies with three P2: "counts 3 times" (sweep 15) ---------------------------
# Each later copy had its own line against the first, "evaluated with each, so its 1 object
# counts twice", while with three P2 the object counts three times in the summary's n. Now one
# line per frame names every copy and calib file and says how many times it counts.

THIRD_P2 = "P2: 718.9 0 607.2 45.4 0 718.9 185.2 -0.1 0 0 1 0.004\n"  # KITTI's 2011_10_03 drives, rounded


def test_a_frame_with_three_p2_counts_three_times_in_one_line(cli, tmp_path):
    obj = _object_folder(tmp_path / "obj", names=("000000",))
    _link_objects(obj, tmp_path / "b", "000000", OTHER_P2)
    _link_objects(obj, tmp_path / "c", "000000", THIRD_P2)
    code, out, err = cli("eval", "kitti", obj, tmp_path / "b", tmp_path / "c", "--json")
    assert code == 0, err
    assert (json.loads(out)["n"], json.loads(out)["n_frames"]) == (3, 3)  # one car, three times
    calib = "calib/000000.txt"
    assert err == (  # was two lines, b's and c's, each "so its 1 object counts twice"
        "camrange: warning: b/000000 and c/000000 have the same label file and image as obj/000000 but "
        f"other P2s ({tmp_path / 'b' / calib} and {tmp_path / 'c' / calib}, not {obj / calib}); "
        "evaluated with each, so its 1 object counts 3 times\n"
    )


def test_a_frame_with_three_p2_but_one_copy_skipped_counts_twice(cli, tmp_path):
    obj = _object_folder(tmp_path / "obj", names=("000000",))
    _link_objects(obj, tmp_path / "b", "000000", OTHER_P2)
    _link_objects(obj, tmp_path / "inside", "000000", INSIDE_P2)
    code, out, err = cli("eval", "kitti", obj, tmp_path / "inside", tmp_path / "b", "--json")
    assert code == 1
    assert json.loads(out)["n_frames"] == 2
    lines = err.splitlines()
    assert len(lines) == 2 and lines[0].startswith("camrange: skipped inside/000000: ")
    assert lines[1].endswith("; evaluated with each, so its 1 object counts twice")
    assert lines[1].startswith("camrange: warning: b/000000 has the same label file and image as obj/000000 ")


def test_a_tracking_sequence_with_three_p2_counts_three_times_in_one_line(cli, tmp_path):
    trk = _tracking_folder(tmp_path / "trk", frames=(0, 1))
    for name, p2 in (("trk2", OTHER_P2), ("trk3", THIRD_P2)):
        (tmp_path / name / "label_2").mkdir(parents=True)
        os.symlink(trk / "label_2" / "0001.txt", tmp_path / name / "label_2" / "0001.txt")
        (tmp_path / name / "calib").mkdir()
        (tmp_path / name / "calib" / "0001.txt").write_text(p2)
        (tmp_path / name / "image_2").mkdir()
        os.symlink(trk / "image_2" / "0001", tmp_path / name / "image_2" / "0001")
    code, out, err = cli("eval", "kitti", trk, tmp_path / "trk2", tmp_path / "trk3", "--json")
    assert code == 0, err
    assert (json.loads(out)["n"], json.loads(out)["n_frames"]) == (6, 6)
    calib = "calib/0001.txt"
    assert err == (  # was two lines, each "so their 2 objects count twice"
        "camrange: warning: 2 frames of trk2/0001 and trk3/0001 (000000 to 000001) have the same label "
        f"file and images as in trk/0001 but other P2s ({tmp_path / 'trk2' / calib} and "
        f"{tmp_path / 'trk3' / calib}, not {trk / calib}); evaluated with each, so their 2 objects count "
        "3 times\n"
    )


def test_a_frame_without_objects_with_three_p2_counts_three_times_among_the_frames(tmp_path):
    from camrange.evaluate.kitti import iter_kitti_results

    obj = _object_folder(tmp_path / "obj", names=("000000",))
    (obj / "label_2" / "000000.txt").write_text("")
    _link_objects(obj, tmp_path / "b", "000000", OTHER_P2)
    _link_objects(obj, tmp_path / "c", "000000", THIRD_P2)
    warnings: list[str] = []
    assert len(list(iter_kitti_results([obj, tmp_path / "b", tmp_path / "c"], warnings=warnings))) == 3
    assert len(warnings) == 1
    assert warnings[0].endswith("; evaluated with each, so the frame counts 3 times (it has no objects)")


# --- tracking frame numbers: ASCII digits only (sweep 12, finding 4) --------------------


@pytest.mark.parametrize(
    ("frame", "problem"),
    [
        ("1_0", "must be a whole number in digits, got '1_0'"),
        ("\u0661", "must be a whole number in digits, got '\u0661'"),
        ("-1", "must be 0 or more, got -1"),  # was said as not in digits
        ("+1", "must be a whole number in digits, got '+1'"),
        ("1.0", "must be a whole number in digits, got '1.0'"),
    ],
)
def test_a_tracking_frame_number_must_be_ascii_digits(cli, tmp_path, frame, problem):
    trk = _tracking_folder(tmp_path / "trk", first_field=frame)
    code, out, err = cli("eval", "kitti", trk, "--json")
    assert code == 1  # the sequence is skipped, said once
    (skipped,) = json.loads(out)["skipped"]
    label = trk / "label_2" / "0001.txt"
    assert skipped == {"frame": "0001/*", "reason": f"{label}:2: frame {problem}"}
    assert err == f"camrange: skipped 0001/*: {label}:2: frame {problem}\n"


def test_a_tracking_frame_number_of_5000_digits_is_one_line(cli, tmp_path):
    trk = _tracking_folder(tmp_path / "trk", first_field="9" * 5000)
    code, _, err = cli("eval", "kitti", trk)
    assert code == 1
    label = trk / "label_2" / "0001.txt"
    # the bound named, as for 4000 digits (was "frame is out of range, got ...")
    said = "frame must be at most 9223372036854775807, got '9999999999999999'... (5000 characters)"
    assert err == f"camrange: skipped 0001/*: {label}:2: {said}\n"


@pytest.mark.parametrize("stem", ["\u0661", "\u00b2"])  # Arabic-Indic 1, superscript 2 (int() fails)
def test_a_tracking_image_named_by_non_ascii_digits_is_no_frame(cli, tmp_path, stem):
    trk = _tracking_folder(tmp_path / "trk", frames=(0,))
    _image(trk / "image_2" / "0001" / f"{stem}.png")
    code, out, err = cli("eval", "kitti", trk, "--json")
    assert code == 0, err  # was frame 1's image, or a traceback
    assert json.loads(out)["n_frames"] == 1


# --- an absurd P2 translation (sweep 12, finding 13) -----------------------------------


def test_a_camera_centre_far_from_camera_0_is_refused(tmp_path):
    calib = tmp_path / "calib.txt"
    calib.write_text(P2.replace(" 44.9 ", " 1e40 "))  # centre x = -1e40 / 721.5 = -1.39e37 m
    with pytest.raises(CamrangeError, match=r"P2 puts the camera centre 1\.39e\+37 m from camera 0"):
        read_kitti_calib(calib, 1242, 375)
    calib.write_text(P2.replace(" 44.9 ", " -721000 "))  # 999.3 m: kept
    _, center = read_kitti_calib(calib, 1242, 375)
    assert 999 < np.linalg.norm(center) < 1000


def test_eval_kitti_refuses_an_absurd_calib_in_one_line(cli, tmp_path):
    obj = _object_folder(tmp_path / "obj", names=("000000",))
    calib = tmp_path / "calib.txt"
    calib.write_text(P2.replace(" 44.9 ", " 1e40 "))
    code, out, err = cli("eval", "kitti", obj, "--calib", calib)
    assert code == 2 and out == ""
    assert err == (
        f"camrange: error: --calib {calib}: P2 puts the camera centre 1.39e+37 m from camera 0 "
        "(at most 1000 m; KITTI's cameras are within 0.6 m): check its 4th column\n"
    )
