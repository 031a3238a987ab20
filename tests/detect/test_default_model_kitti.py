"""The installed default detector (YOLOv3-tiny COCO) on real KITTI frames."""

import cv2
import numpy as np
import pytest

from camrange.detect import make_detector
from camrange.detect.darknet import convert_darknet
from camrange.detect.darknet_cfg import load_darknet
from camrange.detect.darknet_reference import reference_boxes
from camrange.detect.labels import read_kitti_label
from camrange.detect.letterbox import letterbox
from camrange.detect.nms import box_iou
from tests.conftest import data_path

pytestmark = [pytest.mark.slow, pytest.mark.data]

FRAMES = ["000001", "000002", "000003", "000004", "000005"]


def car_ious(detector):
    """Best IoU of each detected car with a labelled KITTI Car, over frames 1-5."""
    best = []
    for frame in FRAMES:
        image = cv2.imread(str(data_path("kitti", "object", "image_2", f"{frame}.png")))
        labels = read_kitti_label(data_path("kitti", "object", "label_2", f"{frame}.txt"))
        cars = labels.detections.filter_classes(["Car"])
        found = detector(image)
        assert set(found.class_name) <= {"car"}
        if len(found) and len(cars):
            best += box_iou(found.xyxy, cars.xyxy).max(axis=1).tolist()
    return np.array(best)


@pytest.mark.parametrize(
    ("input_size", "confidence", "matches"),
    [
        # KITTI frames are 1242x375: at 416x416 a car shrinks to a third; measured
        # here: frame 000003's car at confidence 0.20, IoU 0.66
        (None, 0.1, 1),
        # at 1248x384 (scale ~1) measured: IoUs 0.87, 0.77, 0.86, 0.75, 0.88 over frames 1-4
        ((1248, 384), 0.25, 3),
    ],
)
def test_default_model_finds_kitti_cars(default_model, input_size, confidence, matches):
    detector = make_detector(None, classes=["car"], confidence=confidence, input_size=input_size)
    ious = car_ious(detector)
    assert (ious > 0.5).sum() >= matches, ious


def test_default_model_matches_reference_on_kitti(default_model):
    """The installed ONNX model against the numpy Darknet forward pass on a real frame."""
    detector = make_detector(None)
    files = default_model.parent / "yolov3-tiny"
    model = load_darknet(files / "yolov3-tiny.cfg", files / "yolov3-tiny.weights")
    image = cv2.imread(str(data_path("kitti", "object", "image_2", "000003.png")))
    blob, transform = detector.preprocess(image)
    (out,) = detector.infer(blob)
    # Darknet's forward pass takes RGB in [0, 1], whatever the ONNX model's input_format
    unit_blob, _ = letterbox(image, detector.input_size_wh, detector.pad_value, input_format="rgb01")
    ref = reference_boxes(model, unit_blob)
    assert np.abs(out[0, :, :4] - ref[:, :4]).max() < 1e-3
    got, want = detector.postprocess([out], transform), detector.postprocess([ref[None]], transform)
    assert len(got) > 0 and got.class_name == want.class_name
    assert np.abs(got.xyxy - want.xyxy).max() < 1e-3


def test_both_input_formats_give_the_same_boxes_on_kitti(default_model, tmp_path):
    """bgr255 folds the BGR swap and the 1/255 into the first layer: the same boxes as rgb01.

    Measured on the 7 object frames (12 boxes at 416, 2026-12-14): at most 4.8e-5 px apart,
    float32 rounding; 1e-3 px is the issue's tolerance for the converter.
    """
    files = default_model.parent / "yolov3-tiny"
    names = (files / "coco.names").read_text().split("\n")
    detectors = [
        make_detector(
            str(
                convert_darknet(
                    files / "yolov3-tiny.cfg",
                    files / "yolov3-tiny.weights",
                    tmp_path / f"{fmt}.onnx",
                    [n for n in names if n],
                    input_format=fmt,
                )
            )
        )
        for fmt in ("bgr255", "rgb01")
    ]
    assert [d.input_format for d in detectors] == ["bgr255", "rgb01"]
    boxes = 0
    for image_path in sorted(data_path("kitti", "object", "image_2").glob("*.png")):
        image = cv2.imread(str(image_path))
        bgr, rgb = (d(image) for d in detectors)
        assert list(bgr.class_name) == list(rgb.class_name), image_path.name
        if len(bgr):
            assert np.abs(bgr.xyxy - rgb.xyxy).max() < 1e-3, image_path.name
        boxes += len(bgr)
    assert boxes >= 10  # the frames' cars, people and others: the comparison is not vacuous
