import json

import cv2
import numpy as np
import pytest

from camrange.camera import Camera, Pinhole, Pose, save_camera
from camrange.detect.labels import (
    KITTI_CLASSES,
    read_class_names,
    read_coco_json,
    read_kitti_label,
    read_yolo_txt,
)
from camrange.errors import CamrangeError
from tests.conftest import data_path


def test_yolo_txt(tmp_path):
    p = tmp_path / "img.txt"
    p.write_text("1 0.5 0.5 0.25 0.5\n\n0 0.1 0.2 0.2 0.2 0.7\n")
    d = read_yolo_txt(p, (400, 200), ("person", "car"))
    # box 1: centre (200, 100), size (100, 100)
    assert d.xyxy.tolist() == [[150, 50, 250, 150], [0, 20, 80, 60]]
    assert d.confidence.tolist() == [1.0, 0.7]
    assert d.class_name == ("car", "person")


def test_yolo_default_names_and_empty(tmp_path):
    p = tmp_path / "a.txt"
    p.write_text("2 0.5 0.5 0.1 0.1\n")
    assert read_yolo_txt(p, (10, 10)).class_names == ("0", "1", "2")
    p.write_text("")
    assert len(read_yolo_txt(p, (10, 10))) == 0


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("0 0.5 0.5 0.1\n", r"a\.txt:1: expected"),
        ("0 0.5 0.5 0.1 0.1\n1 x 0.5 0.1 0.1\n", r"a\.txt:2: cx 'x' is not a number"),
        ("0 abc 0.5 0.2 0.3\n", r"a\.txt:1: cx 'abc' is not a number"),
        ("0 0.5 0.5 -0.2 0.3\n", r"a\.txt:1: w and h must be >= 0"),
        ("0.5 0.5 0.5 0.1 0.1\n", r"a\.txt:1: class id"),
        ("\n5 0.5 0.5 0.1 0.1\n", r"a\.txt:2: class id 5 outside"),
        ("0 nan 0.5 0.1 0.1\n", r"a\.txt:1: cx 'nan' is not a finite number"),
    ],
)
def test_yolo_malformed(tmp_path, text, match):
    p = tmp_path / "a.txt"
    p.write_text(text)
    with pytest.raises(CamrangeError, match=match):
        read_yolo_txt(p, (10, 10), ("a", "b"))


def test_class_names(tmp_path):
    p = tmp_path / "coco.names"
    p.write_text("person\n\ncar\n")
    assert read_class_names(p) == ("person", "car")
    with pytest.raises(CamrangeError):
        read_class_names(tmp_path / "missing.names")


KITTI_LINES = (
    "Truck 0.00 0 -1.57 599.41 156.40 629.75 189.25 2.85 2.63 12.34 0.47 1.49 69.44 -1.56\n"
    "DontCare -1 -1 -10 503.89 169.71 590.61 190.13 -1 -1 -1 -1000 -1000 -1000 -10\n"
    "Car 0.50 2 1.85 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.53 2.39 58.49 1.57 0.8\n"
)


def test_kitti(tmp_path):
    p = tmp_path / "000001.txt"
    p.write_text(KITTI_LINES)
    labels = read_kitti_label(p)
    assert len(labels) == 2
    assert labels.detections.class_name == ("Truck", "Car")
    assert labels.detections.xyxy[1].tolist() == [387.63, 181.54, 423.81, 203.12]
    assert labels.detections.confidence.tolist() == [1.0, 0.8]
    assert labels.truncation.tolist() == [0.0, 0.5]
    assert labels.occlusion.tolist() == [0, 2]
    assert labels.dimensions_hwl_m[0].tolist() == [2.85, 2.63, 12.34]
    assert labels.location_xyz_m[1].tolist() == [-16.53, 2.39, 58.49]
    assert labels.rotation_y_rad.tolist() == [-1.56, 1.57]
    assert labels.distance_m.tolist() == [69.44, 58.49]
    cars = labels[labels.detections.class_id == KITTI_CLASSES.index("Car")]
    assert cars.location_xyz_m.tolist() == [[-16.53, 2.39, 58.49]]
    assert len(read_kitti_label(p, include_dontcare=True)) == 3


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("Car 0 0 0 1 2 3\n", r"000001\.txt:1: expected 15 fields"),
        (KITTI_LINES + "Bus" + KITTI_LINES.splitlines()[0][5:] + "\n", r":4: unknown KITTI class"),
        ("Car 0 0 0 1 2 3 x 1 1 1 1 1 1 1\n", r":1: y2 'x' is not a number"),
    ],
)
def test_kitti_malformed(tmp_path, text, match):
    p = tmp_path / "000001.txt"
    p.write_text(text)
    with pytest.raises(CamrangeError, match=match):
        read_kitti_label(p)


@pytest.mark.data
def test_kitti_real_file():
    labels = read_kitti_label(data_path("kitti", "object", "label_2", "000001.txt"))
    assert labels.detections.class_name == ("Truck", "Car", "Cyclist")
    assert labels.distance_m.tolist() == [69.44, 58.49, 45.84]


def coco_doc():
    return {
        "images": [{"id": 1, "file_name": "a.png"}, {"id": 2, "file_name": "b.png"}],
        "categories": [{"id": 3, "name": "car"}, {"id": 1, "name": "person"}],
        "annotations": [
            {"image_id": 1, "category_id": 3, "bbox": [10, 20, 30, 40]},
            {"image_id": 1, "category_id": 1, "bbox": [0, 0, 5, 5], "score": 0.4},
        ],
    }


def test_coco(tmp_path):
    p = tmp_path / "ann.json"
    p.write_text(json.dumps(coco_doc()))
    per_image = read_coco_json(p)
    a = per_image["a.png"]
    assert a.class_names == ("person", "car")
    assert a.class_name == ("car", "person")
    assert a.xyxy.tolist() == [[10, 20, 40, 60], [0, 0, 5, 5]]
    assert np.allclose(a.confidence, [1.0, 0.4])
    assert len(per_image["b.png"]) == 0


@pytest.mark.parametrize(
    ("mutate", "match"),
    [
        (lambda d: d["annotations"][1].pop("bbox"), "annotation 1: malformed"),
        (lambda d: d["annotations"][0].update(bbox=[0, 0, -1, 2]), "annotation 0: bbox"),
        (lambda d: d["annotations"][0].update(image_id=9), "unknown image_id 9"),
        (lambda d: d["annotations"][0].update(category_id=9), "unknown category_id 9"),
        (lambda d: d.pop("images"), "expected a COCO object"),
    ],
)
def test_coco_malformed(tmp_path, mutate, match):
    doc = coco_doc()
    mutate(doc)
    p = tmp_path / "ann.json"
    p.write_text(json.dumps(doc))
    with pytest.raises(CamrangeError, match=match):
        read_coco_json(p)


def test_coco_invalid_json_names_line(tmp_path):
    p = tmp_path / "ann.json"
    p.write_text('{\n"images": [\n,]}')
    with pytest.raises(CamrangeError, match=r"ann\.json:3: invalid JSON"):
        read_coco_json(p)


BOM = "\ufeff"  # what Notepad and Excel write before UTF-8 text


def test_a_utf8_byte_order_mark_is_accepted_by_every_reader(tmp_path):
    """A label file saved with a BOM reads as without (was 'class '\\ufeff0' is not a number')."""
    yolo = tmp_path / "a.txt"
    yolo.write_text(BOM + "1 0.5 0.5 0.25 0.5\n", encoding="utf-8")
    assert read_yolo_txt(yolo, (400, 200), ("person", "car")).xyxy.tolist() == [[150, 50, 250, 150]]
    kitti = tmp_path / "000001.txt"
    kitti.write_text(BOM + KITTI_LINES, encoding="utf-8")
    assert read_kitti_label(kitti).detections.class_name == ("Truck", "Car")
    coco = tmp_path / "ann.json"
    coco.write_text(BOM + json.dumps(coco_doc()), encoding="utf-8")
    assert read_coco_json(coco)["a.png"].class_name == ("car", "person")
    names = tmp_path / "obj.names"
    names.write_text(BOM + "person\ncar\n", encoding="utf-8")
    assert read_class_names(names) == ("person", "car")  # was '\ufeffperson': --classes person missed it


@pytest.mark.parametrize(
    ("read", "what"),
    [
        (lambda p: read_yolo_txt(p, (10, 10)), "YOLO label file"),
        (read_kitti_label, "KITTI label file"),
        (read_coco_json, "COCO JSON file"),
        (read_class_names, "class names file"),
    ],
)
def test_missing_or_binary_label_files_are_one_line_naming_the_file(tmp_path, read, what):
    with pytest.raises(CamrangeError, match=rf"^cannot read {what} .*nope\.txt: no such file$"):
        read(tmp_path / "nope.txt")
    cp1252 = tmp_path / "cp1252.txt"  # UTF-16 with its byte-order mark is read (tests/test_text_encodings.py)
    cp1252.write_bytes("0 0.5 0.5 0.1 0.1 # caf\u00e9\n".encode("cp1252"))
    with pytest.raises(CamrangeError, match=rf"cp1252\.txt: not a {what} \(not UTF-8 text"):
        read(cp1252)


def test_yolo_class_names_must_be_a_sequence(tmp_path):
    p = tmp_path / "a.txt"
    p.write_text("0 0.5 0.5 0.1 0.1\n")
    with pytest.raises(
        TypeError, match="class_names: expected a sequence of class names, got a single str 'abc'"
    ):
        read_yolo_txt(p, (640, 480), "abc")


@pytest.mark.parametrize(
    ("size", "match"),
    [
        ((0, 480), "image_size_wh: expected two positive numbers"),
        ((-640, 480), "image_size_wh"),
        ((float("nan"), 480), "image_size_wh"),
        ((640, 480, 3), r"image_size_wh: expected \(width, height\), got \(640, 480, 3\)"),
        (640, r"image_size_wh: expected \(width, height\)"),
    ],
)
def test_yolo_image_size_is_checked(tmp_path, size, match):
    p = tmp_path / "a.txt"
    p.write_text("0 0.5 0.5 0.2 0.2 0.77\n")
    with pytest.raises(ValueError, match=match):
        read_yolo_txt(p, size)


@pytest.mark.parametrize("conf", ["1.5", "-3"])
def test_yolo_confidence_is_a_probability(tmp_path, conf):
    p = tmp_path / "a.txt"
    p.write_text(f"0 0.5 0.5 0.2 0.2 0.5\n0 0.5 0.5 0.2 0.2 {conf}\n")
    with pytest.raises(CamrangeError, match=rf"a\.txt:2: confidence must be in \[0, 1\], got {conf}"):
        read_yolo_txt(p, (640, 480))


def test_a_names_file_naming_a_class_twice_is_refused_before_any_frame(tmp_path, cli):
    """Every frame was skipped (`class_names: 'car' is given twice`), the file never named."""
    labels = tmp_path / "labels"
    labels.mkdir()
    (labels / "classes.txt").write_text("car\n\nperson\ncar\n")
    with pytest.raises(CamrangeError, match=r"classes\.txt:4: 'car' is given twice \(lines 1 and 4\)"):
        read_class_names(labels / "classes.txt")
    image = tmp_path / "a.png"
    cv2.imwrite(str(image), np.zeros((48, 64, 3), np.uint8))
    (labels / "a.txt").write_text("0 0.5 0.5 0.2 0.2\n")
    cam = tmp_path / "cam.json"
    save_camera(Camera(Pinhole(60.0, 60.0, 31.5, 23.5, 64, 48), Pose(1.5)), cam)
    code, _, err = cli("measure", tmp_path, "--camera", cam, "--detector", f"labels:{labels}")
    assert code == 2 and err.strip().endswith("classes.txt:4: 'car' is given twice (lines 1 and 4)"), err


def test_coco_categories_of_one_name_are_refused_naming_the_file(tmp_path):
    doc = {
        "images": [{"id": 1, "file_name": "a.png", "width": 64, "height": 48}],
        "annotations": [{"id": 1, "image_id": 1, "category_id": 1, "bbox": [1, 1, 5, 5]}],
        "categories": [{"id": 1, "name": "car"}, {"id": 7, "name": "car"}],
    }
    path = tmp_path / "r.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(CamrangeError, match=r"r\.json: categories 1 and 7 are both named 'car'"):
        read_coco_json(path)  # was `class_names: 'car' is given twice`, naming no file
