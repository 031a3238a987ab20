"""Detector specs: default, .onnx, .cfg, labels:DIR, registered prefixes."""

import json

import cv2
import numpy as np
import pytest

from camrange.detect import Detections, Detector, detector_prefixes, make_detector, register_detector
from camrange.detect.labels_detector import LabelsDetector, sniff_label_format
from camrange.detect.onnx_yolo import OnnxYoloDetector
from camrange.errors import CamrangeError
from tests.conftest import data_path
from tests.detect.test_onnx_yolo import IMAGE, V5_ROWS


def test_onnx_specs(const_model):
    path = const_model([V5_ROWS[None]], metadata={"names": '["a", "b"]'})
    for spec in (str(path), f"onnx:{path}"):
        det = make_detector(spec, classes=["b"], confidence=0.5)
        assert isinstance(det, OnnxYoloDetector) and isinstance(det, Detector)
        assert det(IMAGE).class_name == ("b",)


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        ("model.pt", "unknown detector 'model.pt'.*'labels:...'"),
        ("nosuch:thing", "unknown detector"),
        ("missing.onnx", "not found"),
        ("missing.cfg", "not found"),
        ("labels:", "give the folder"),
        ("labels:/no/such/dir", "not found"),
    ],
)
def test_bad_specs(spec, match):
    with pytest.raises(CamrangeError, match=match):
        make_detector(spec)


def test_a_folder_named_like_a_model_is_said_to_be_no_file(tmp_path):
    """A folder named *.onnx was "model file not found" (sweep 3)."""
    (tmp_path / "d.onnx").mkdir()
    with pytest.raises(CamrangeError, match=r"d\.onnx: not a regular file \(a folder, a FIFO\?\)"):
        make_detector(str(tmp_path / "d.onnx"))


def test_folder_without_prefix_suggests_labels(tmp_path):
    with pytest.raises(CamrangeError, match=f"labels:{tmp_path}"):
        make_detector(str(tmp_path))


def test_register_detector_callable_and_lazy():
    calls = {}

    def factory(argument, **options):
        calls.update(options, argument=argument)
        return lambda image, source_path=None: Detections.empty(("thing",))

    register_detector("fake", factory)
    det = make_detector("fake:abc", classes=["thing"], confidence=0.7)
    assert len(det(IMAGE)) == 0
    assert calls["argument"] == "abc" and calls["confidence"] == 0.7 and calls["classes"] == ["thing"]
    assert {"iou", "input_size"} <= calls.keys()
    register_detector("lazy", "camrange.detect.labels_detector:LabelsDetector")
    assert "fake" in detector_prefixes() and "labels" in detector_prefixes()
    with pytest.raises(ValueError, match="prefix"):
        register_detector("c", factory)


def test_labels_yolo_and_kitti_autodetect(tmp_path):
    (tmp_path / "classes.txt").write_text("person\ncar\n")
    (tmp_path / "a.txt").write_text("1 0.5 0.5 0.5 0.5\n0 0.1 0.1 0.1 0.1 0.1\n")
    (tmp_path / "b.txt").write_text(
        "Car 0.00 0 1.85 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.53 2.39 58.49 1.57\n"
    )
    det = make_detector(f"labels:{tmp_path}")  # default confidence 0.25 drops the 0.1 box
    image = np.zeros((100, 200, 3), np.uint8)
    a = det(image, tmp_path / "images" / "a.png")
    assert a.class_name == ("car",) and a.xyxy.tolist() == [[50, 25, 150, 75]]
    b = det(image, "b.jpg")
    assert b.class_name == ("Car",) and b.class_names[0] == "Car"
    assert len(det(image, "missing.png")) == 0  # no label file: no objects
    with pytest.raises(CamrangeError, match="needs each image's path"):
        det(image)
    assert len(make_detector(f"labels:{tmp_path}", classes=["person"], confidence=0)(image, "a.png")) == 1
    with pytest.raises(CamrangeError, match="'bus'"):
        make_detector(f"labels:{tmp_path}", classes=["bus"])(image, "a.png")


def test_sniff_label_format(tmp_path):
    p = tmp_path / "x.txt"
    p.write_text("\n0 0.5 0.5 0.1 0.1\n")
    assert sniff_label_format(p) == "yolo"
    p.write_text("")
    assert sniff_label_format(p) is None
    p.write_text("1 2 3\n")
    with pytest.raises(CamrangeError, match=r"x\.txt:1: neither YOLO"):
        sniff_label_format(p)
    # a YOLO line with a bad value is YOLO: its reader names the value, not the field count
    p.write_text("0 abc 0.5 0.2 0.3\n")
    assert sniff_label_format(p) == "yolo"


def test_labels_coco_json(tmp_path):
    doc = {
        "images": [{"id": 1, "file_name": "dir/a.png"}],
        "categories": [{"id": 3, "name": "car"}],
        "annotations": [{"image_id": 1, "category_id": 3, "bbox": [1, 2, 3, 4], "score": 0.9}],
    }
    path = tmp_path / "ann.json"
    path.write_text(json.dumps(doc))
    det = make_detector(f"labels:{path}")
    assert isinstance(det, LabelsDetector) and det.label_format == "coco"
    assert det(IMAGE, "a.png").xyxy.tolist() == [[1, 2, 4, 6]]  # matched by stem
    assert len(det(IMAGE, "other.png")) == 0


@pytest.mark.data
def test_labels_detector_on_kitti():
    folder = data_path("kitti", "object", "label_2")
    image_path = data_path("kitti", "object", "image_2", "000001.png")
    det = make_detector(f"labels:{folder}", classes=["Car"])
    d = det(np.zeros((375, 1242, 3), np.uint8), image_path)
    assert d.class_name == ("Car",) and d.xyxy[0].tolist() == [387.63, 181.54, 423.81, 203.12]


def test_synth_prefix_is_registered():
    det = make_detector("synth:")
    assert len(det(np.zeros((32, 32, 3), np.uint8))) == 0


def test_input_size_auto_takes_the_frames_aspect_at_the_models_pixel_count(const_model, cli, tmp_path):
    from camrange.camera import Camera, Pinhole, Pose, save_camera

    image = tmp_path / "wide.png"
    cv2.imwrite(str(image), np.zeros((64, 128, 3), np.uint8))  # 2:1 frames, a 64x64 model
    cam = save_camera(Camera(Pinhole(100.0, 100.0, 63.5, 31.5, 128, 64), Pose(1.5)), tmp_path / "cam.json")
    meta = {"names": '["a", "b"]', "input_size": "64,64"}
    free = const_model([V5_ROWS[None]], input_shape=(1, 3, "height", "width"), metadata=meta)
    args = ("measure", image, "--camera", cam, "--json", "--detector")
    code, out, err = cli(*args, free)
    assert code == 0, err
    assert json.loads(out)["summary"]["input_size_wh"] == [64, 64]  # the model's own
    code, out, err = cli(*args, free, "--input-size", "auto")
    assert code == 0, err
    assert json.loads(out)["summary"]["input_size_wh"] == [64, 32]  # aspect_input_size((128, 64), (64, 64))
    fixed = const_model([V5_ROWS[None]], metadata=meta)
    code, _, err = cli(*args, fixed, "--input-size", "auto")
    assert code == 2 and "fixed at 64x64" in err and err.count("\n") == 1
    code, _, err = cli(*args, f"labels:{tmp_path}", "--input-size", "auto")  # no network: nothing to size
    assert code == 0, err


def test_kitti_label_folder_knows_its_classes_up_front(cli, tmp_path):
    from camrange.camera import Camera, Pinhole, Pose, save_camera
    from camrange.detect.labels.kitti import KITTI_CLASSES

    labels, images = tmp_path / "label_2", tmp_path / "image_2"
    labels.mkdir()
    images.mkdir()
    (labels / "000000.txt").write_text(
        "Car 0.00 0 -1.57 100.0 60.0 160.0 110.0 1.5 1.6 3.9 0.0 1.65 10.0 0.0\n"
    )
    cv2.imwrite(str(images / "000000.png"), np.zeros((120, 320, 3), np.uint8))
    assert LabelsDetector(labels).class_names == KITTI_CLASSES  # no names file needed
    cam = save_camera(Camera(Pinhole(300.0, 300.0, 159.5, 59.5, 320, 120), Pose(1.65)), tmp_path / "cam.json")
    args = ("measure", images, "--camera", cam, "--detector", f"labels:{labels}", "--json")
    code, out, err = cli(*args, "--classes", "Car,Unicorn")
    assert code == 2 and out == "" and "'Unicorn'" in err and err.count("\n") == 1  # before the first frame
    code, out, err = cli(*args, "--classes", "Car")
    assert code == 0 and json.loads(out.splitlines()[0])["class_name"] == "Car", err


def test_labels_folder_reads_files_with_a_byte_order_mark(tmp_path):
    """A BOM before the first line (Windows editors) was 'neither YOLO txt nor KITTI label_2'."""
    (tmp_path / "a.txt").write_text("\ufeff1 0.5 0.5 0.5 0.5\n", encoding="utf-8")
    (tmp_path / "b.txt").write_text(
        "\ufeffCar 0.00 0 1.85 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.53 2.39 58.49 1.57\n",
        encoding="utf-8",
    )
    (tmp_path / "classes.txt").write_text("\ufeffperson\ncar\n", encoding="utf-8")
    det = make_detector(f"labels:{tmp_path}", confidence=0)
    image = np.zeros((100, 200, 3), np.uint8)
    assert det(image, "a.png").class_name == ("car",)
    assert det(image, "b.png").class_name == ("Car",)
    assert sniff_label_format(tmp_path / "b.txt") == "kitti"


KITTI_LINE = "Car 0.00 0 -1.57 100.0 60.0 160.0 110.0 1.5 1.6 3.9 0.0 1.65 10.0 0.0\n"


@pytest.fixture
def measure_labels(cli, tmp_path):
    """``camrange measure`` of three images with ``--detector labels:LABELS``: (code, stderr, summary)."""
    from camrange.camera import Camera, Pinhole, Pose, save_camera

    images = tmp_path / "images"
    images.mkdir()
    for name in ("000000", "000001", "000002"):
        cv2.imwrite(str(images / f"{name}.png"), np.zeros((120, 320, 3), np.uint8))
    cam = save_camera(Camera(Pinhole(300.0, 300.0, 159.5, 59.5, 320, 120), Pose(1.65)), tmp_path / "cam.json")

    def run(labels):
        out = tmp_path / "out"
        code, _, err = cli("measure", images, "--camera", cam, "--detector", f"labels:{labels}", "--out", out)
        return code, err, json.loads((out / "summary.json").read_text())

    return run


def test_labels_folder_matching_no_image_is_said_once(measure_labels, tmp_path):
    """A label folder whose files name no image (wrong folder, other names) gave 0 objects in silence."""
    labels = tmp_path / "labels"
    labels.mkdir()
    (labels / "img_a.txt").write_text("0 0.5 0.5 0.1 0.1\n")  # names that match no image
    code, err, summary = measure_labels(labels)
    expected = (
        f"labels:{labels}: no label file for 3 of 3 images (looked for {labels / '000000.txt'}); "
        "counted as images without objects"
    )
    assert code == 0 and err == f"camrange: warning: {expected}\n"  # once, not per image
    assert summary["warnings"] == [expected] and summary["n_frames"] == 3


def test_some_images_without_a_label_file(measure_labels, tmp_path):
    """YOLO: no file is an image without objects (no warning); KITTI has a file for every frame (warned)."""
    yolo = tmp_path / "yolo"
    yolo.mkdir()
    (yolo / "000001.txt").write_text("0 0.5 0.5 0.1 0.1\n")
    code, err, summary = measure_labels(yolo)
    assert code == 0 and err == "" and summary["warnings"] == [] and summary["n_objects"] == 1
    kitti = tmp_path / "label_2"
    kitti.mkdir()
    (kitti / "000000.txt").write_text(KITTI_LINE)
    (kitti / "000002.txt").write_text(KITTI_LINE)
    code, err, summary = measure_labels(kitti)
    assert code == 0 and err.count("\n") == 1
    assert f"labels:{kitti}: no label file for 1 of 3 images (looked for {kitti / '000001.txt'})" in err
    assert summary["n_objects"] == 2


def test_coco_file_without_an_entry_for_an_image_is_said(tmp_path):
    """COCO lists every image, with or without objects: an image absent from it is reported."""
    path = tmp_path / "ann.json"
    doc = {"images": [{"id": 1, "file_name": "a.png"}], "categories": [{"id": 3, "name": "car"}]}
    path.write_text(json.dumps({**doc, "annotations": []}))
    det = LabelsDetector(path)
    det(IMAGE, "a.png")
    assert det.run_warnings() == []  # listed, no objects: nothing to say
    det(IMAGE, "dir/b.png")
    assert det.run_warnings() == [
        f"labels:{path}: no entry for 1 of 2 images in its 'images' (matched by file name or stem, "
        "e.g. b.png); counted as images without objects"
    ]
