"""Decoders and NMS checked on ONNX models built here whose outputs are hand-written."""

import threading

import numpy as np
import pytest

from camrange.detect.decoders import decode_darknet
from camrange.detect.onnx_yolo import OnnxYoloDetector, detect_layout
from camrange.errors import CamrangeError

# A 128x64 image letterboxed into 64x64: scale 0.5, 16 px border above and below.
IMAGE = np.zeros((64, 128, 3), np.uint8)


def to_image(xyxy_input):
    x0, y0, x1, y1 = xyxy_input
    return [x0 / 0.5, (y0 - 16) / 0.5, x1 / 0.5, (y1 - 16) / 0.5]


# cx, cy, w, h (input px), objectness, p(a), p(b)
V5_ROWS = np.array(
    [
        [32, 32, 20, 10, 0.9, 0.8, 0.1],  # A: conf 0.72, class a
        [33, 32, 20, 10, 0.8, 0.8, 0.1],  # B: conf 0.64, IoU(A) = 19/21 -> suppressed
        [32, 32, 20, 10, 0.9, 0.1, 0.7],  # C: conf 0.63, class b -> kept (class-aware)
        [10, 40, 8, 8, 0.1, 0.9, 0.9],  # D: conf 0.09 < 0.25 -> dropped
        [50, 30, 8, 4, 0.5, 0.6, 0.2],  # E: conf 0.30 -> kept
    ]
)


def test_yolov5_layout(const_model):
    path = const_model([V5_ROWS[None]], metadata={"names": '["a", "b"]'})
    det = OnnxYoloDetector(path)
    assert det.layout == "yolov5" and det.class_names == ("a", "b")
    d = det(IMAGE)
    assert d.confidence == pytest.approx([0.72, 0.63, 0.30], abs=1e-6)
    assert d.class_name == ("a", "b", "a")
    assert d.xyxy[0] == pytest.approx(to_image([22, 27, 42, 37]))
    assert d.xyxy[2] == pytest.approx(to_image([46, 28, 54, 32]))


def test_class_filter_and_thresholds(const_model):
    path = const_model([V5_ROWS[None]], metadata={"names": '["a", "b"]'})
    assert OnnxYoloDetector(path, classes=["b"])(IMAGE).class_name == ("b",)
    only_a = OnnxYoloDetector(path, classes=["a"])(IMAGE)
    assert only_a.confidence == pytest.approx([0.72, 0.30], abs=1e-6)
    rows = V5_ROWS.copy()
    rows[0, 5:] = [0.8, 0.7]  # A: best "a" 0.72, but "b" 0.63 would pass the threshold too
    relabel = OnnxYoloDetector(const_model([rows[None]], metadata={"names": '["a", "b"]'}), classes=["b"])
    assert relabel(IMAGE).confidence == pytest.approx([0.63], abs=1e-6)  # C only, A not relabelled
    assert len(OnnxYoloDetector(path, confidence=0.7)(IMAGE)) == 1
    # IoU(A, B) = 19 * 10 / (2 * 200 - 190) = 0.905: a threshold above keeps B too
    assert len(OnnxYoloDetector(path, iou=0.95)(IMAGE)) == 4
    with pytest.raises(CamrangeError, match="'c'"):
        OnnxYoloDetector(path, classes=["c"])


def test_yolov8_layout_with_ultralytics_names(const_model):
    rows = np.delete(V5_ROWS, 4, axis=1)  # no objectness: p(a), p(b) are the confidences
    path = const_model([rows.T[None]], metadata={"names": "{0: 'a', 1: 'b'}"})
    det = OnnxYoloDetector(path)
    assert det.layout == "yolov8"
    d = det(IMAGE)
    # A 0.8 a; B 0.8 a (suppressed by A, tie broken by order); C 0.7 b; D 0.9 (a) kept; E 0.6 a
    assert d.confidence == pytest.approx([0.9, 0.8, 0.7, 0.6], abs=1e-6)
    assert d.class_name == ("a", "a", "b", "a")
    assert d.xyxy[0] == pytest.approx(to_image([6, 36, 14, 44]))


def logit(p):
    return float(np.log(p / (1 - p)))


def darknet_heads(num_classes=2):
    """Coarse 2x2 and fine 4x4 heads of a 64x64 input, all boxes improbable but two."""
    k = 5 + num_classes
    coarse = np.full((1, 3 * k, 2, 2), -20.0)
    fine = np.full((1, 3 * k, 4, 4), -20.0)
    # coarse head (stride 32), anchor 0, row 1, col 0: tx = ty = tw = th = 0
    coarse[0, 0:4, 1, 0] = 0.0
    coarse[0, 4, 1, 0] = logit(0.9)
    coarse[0, 5, 1, 0] = logit(0.5)  # class a: 0.9 * 0.5 = 0.45
    # fine head (stride 16), anchor 2, row 0, col 3: sigmoid(tx) = 0.75, tw = log 2
    base = 2 * k
    fine[0, base + 0, 0, 3] = logit(0.75)
    fine[0, base + 1, 0, 3] = logit(0.25)
    fine[0, base + 2, 0, 3] = np.log(2.0)
    fine[0, base + 3, 0, 3] = 0.0
    fine[0, base + 4, 0, 3] = logit(0.8)
    fine[0, base + 6, 0, 3] = logit(0.5)  # class b: 0.4
    return coarse, fine


def test_darknet_layout_default_tiny_anchors(const_model):
    path = const_model(list(darknet_heads()), metadata={"names": '["a", "b"]'})
    det = OnnxYoloDetector(path)
    assert det.layout == "darknet"
    d = det(np.zeros((64, 64, 3), np.uint8))  # no letterbox border
    assert d.confidence == pytest.approx([0.45, 0.4], abs=1e-6)
    assert d.class_name == ("a", "b")
    # coarse: centre ((0 + 0.5) * 32, (1 + 0.5) * 32) = (16, 48), anchor (81, 82), clipped
    assert d.xyxy[0] == pytest.approx(np.clip([16 - 40.5, 48 - 41, 16 + 40.5, 48 + 41], 0, 64))
    # fine: centre ((3 + 0.75) * 16, (0 + 0.25) * 16) = (60, 4), size (2 * 37, 58)
    xywh, obj, _ = decode_darknet(list(darknet_heads()), (64, 64))
    fine_index = 3 * 2 * 2 + 2 * 16 + 0 * 4 + 3
    assert xywh[fine_index] == pytest.approx([60, 4, 74, 58])
    assert obj[fine_index] == pytest.approx(0.8)


def test_darknet_scale_x_y_and_anchors_from_metadata(const_model):
    coarse, fine = darknet_heads()
    coarse[0, 0, 1, 0] = 30.0  # sigmoid(tx) = 1
    meta = {
        "names": '["a", "b"]',
        "anchors": "[[[10, 10], [20, 20], [30, 30]], [[1, 2], [3, 4], [5, 6]]]",
        "scale_x_y": "[1.2, 1.1]",
    }
    det = OnnxYoloDetector(const_model([coarse, fine], metadata=meta))
    xywh, _, _ = det.decode(det.infer(det.preprocess(np.zeros((64, 64, 3), np.uint8))[0]))
    # x = (1.2 * 1 - 0.1 + 0) * 32 = 35.2; y = (1.2 * 0.5 - 0.1 + 1) * 32 = 48; anchor (10, 10)
    assert xywh[1 * 2 + 0] == pytest.approx([35.2, 48, 10, 10])
    # fine head anchor 2 is (5, 6), w = 2 * 5: x = (1.1 * 0.75 - 0.05 + 3) * 16
    assert xywh[12 + 32 + 3] == pytest.approx([(1.1 * 0.75 - 0.05 + 3) * 16, (1.1 * 0.25 - 0.05) * 16, 10, 6])


def conv_head_detector(tmp_path, rng):
    """A detector on one real (random-weight) 32x32 stride-32 convolution: a 2x2 darknet head."""
    onnx = pytest.importorskip("onnx")
    from onnx import TensorProto, helper, numpy_helper

    weight = rng.normal(0, 0.05, (3 * 6, 3, 32, 32)).astype(np.float32)
    graph = helper.make_graph(
        [helper.make_node("Conv", ["images", "w"], ["head"], strides=[32, 32])],
        "head",
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, 64, 64])],
        [helper.make_tensor_value_info("head", TensorProto.FLOAT, [1, 18, 2, 2])],
        [numpy_helper.from_array(weight, "w")],
    )
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 13)])
    model.ir_version = 8
    onnx.save(model, str(tmp_path / "head.onnx"))
    return OnnxYoloDetector(tmp_path / "head.onnx", anchors_wh=[[(8, 8), (16, 16), (32, 32)]])


def test_random_conv_head_matches_numpy(tmp_path):
    """A real (random-weight) convolution as the head: decoder vs a direct numpy decode."""
    rng = np.random.default_rng(0)
    det = conv_head_detector(tmp_path, rng)
    assert det.layout == "darknet" and det.class_names == ("0",)
    image = rng.integers(0, 255, (64, 64, 3), dtype=np.uint8)
    blob, _ = det.preprocess(image)
    (head,) = det.infer(blob)
    xywh, obj, cls = det.decode([head])
    t = head.reshape(3, 6, 2, 2).astype(np.float64)
    sig = 1 / (1 + np.exp(-t))
    a, r, c = 1, 1, 0  # anchor 1, row 1, column 0
    i = a * 4 + r * 2 + c
    expected = [(c + sig[a, 0, r, c]) * 32, (r + sig[a, 1, r, c]) * 32]
    expected += [16 * np.exp(t[a, 2, r, c]), 16 * np.exp(t[a, 3, r, c])]
    assert xywh[i] == pytest.approx(expected, rel=1e-6)
    assert obj[i] == pytest.approx(sig[a, 4, r, c])
    assert cls[i, 0] == pytest.approx(sig[a, 5, r, c])


def test_dynamic_input_size(const_model):
    path = const_model([V5_ROWS[None]], input_shape=("batch", 3, "height", "width"))
    assert OnnxYoloDetector(path).input_size_wh == (640, 640)
    det = OnnxYoloDetector(path, input_size=320, class_names=["a", "b"])
    assert det.input_size_wh == (320, 320)
    assert len(det(IMAGE)) == 3
    with pytest.raises(CamrangeError, match="multiple of 32"):
        OnnxYoloDetector(path, input_size=100)


def test_fixed_input_size_mismatch(const_model):
    with pytest.raises(CamrangeError, match="fixed at 64x64"):
        OnnxYoloDetector(const_model([V5_ROWS[None]]), input_size=320)


@pytest.mark.parametrize(
    ("shapes", "expected"),
    [
        ([(1, 84, 8400)], ("yolov8", [0], 80)),
        ([(1, "n", 85)], ("yolov5", [0], 80)),
        ([(1, 84, "n")], ("yolov8", [0], 80)),
        ([(1, 25200, 85), (1, 3, 80, 80, 85)], ("yolov5", [0], 80)),
        ([(1, 255, 13, 13), (1, 255, 26, 26), (1, 255, 52, 52)], ("darknet", [0, 1, 2], 80)),
        ([(1, 18, "h", "w")], ("darknet", [0], 1)),
    ],
)
def test_detect_layout(shapes, expected):
    assert detect_layout(shapes) == expected


def test_detect_layout_uses_names_to_break_ties():
    # 7 x 7: yolov5 with 2 classes, or yolov8 with 3; the names decide
    assert detect_layout([(1, 7, 7)], num_classes=2)[0] == "yolov5"
    assert detect_layout([(1, 7, 7)], num_classes=3)[0] == "yolov8"


@pytest.mark.parametrize(
    "shapes",
    [[(1, 10)], [(1, 255, 13, 13), (1, 100, 26, 26)], [(1, 2, 3, 4, 5)], [(1, 3, 4)]],
)
def test_unknown_layout_names_the_shapes(shapes):
    with pytest.raises(CamrangeError, match="unknown YOLO output layout") as info:
        detect_layout(shapes)
    assert str(tuple(shapes[0])) in str(info.value)


def test_unknown_layout_model(const_model):
    path = const_model([np.zeros((1, 10))])
    with pytest.raises(CamrangeError, match=r"const0\.onnx: unknown YOLO output layout.*\(1, 10\)"):
        OnnxYoloDetector(path)


def test_not_onnx_and_missing(tmp_path):
    bad = tmp_path / "model.onnx"
    bad.write_bytes(b"this is not a protobuf" * 10)
    with pytest.raises(CamrangeError, match="not a loadable ONNX model"):
        OnnxYoloDetector(bad)
    with pytest.raises(CamrangeError, match="not found"):
        OnnxYoloDetector(tmp_path / "missing.onnx")


def test_names_count_mismatch(const_model):
    path = const_model([V5_ROWS[None]], metadata={"names": '["a", "b", "c", "d"]'})
    # 7 columns: yolov5 with 2 classes; names say 4 -> neither fits
    with pytest.raises(CamrangeError, match="class names"):
        OnnxYoloDetector(path)


def test_no_detections_is_valid(const_model):
    rows = V5_ROWS.copy()
    rows[:, 4] = 0.01
    d = OnnxYoloDetector(const_model([rows[None]]), layout="yolov5", class_names="ab")(IMAGE)
    assert len(d) == 0 and d.xyxy.shape == (0, 4)


def test_input_format_from_metadata_or_argument(const_model):
    image = np.full((32, 32, 3), (10, 20, 30), np.uint8)  # B, G, R
    unit = OnnxYoloDetector(const_model([V5_ROWS[None]], metadata={"names": '["a", "b"]'}))
    assert unit.input_format == "rgb01"  # no metadata: what YOLO exports take
    assert unit.preprocess(image)[0][0, :, 30, 30].tolist() == pytest.approx([30 / 255, 20 / 255, 10 / 255])
    meta = {"names": '["a", "b"]', "input_format": "bgr255"}
    raw = OnnxYoloDetector(const_model([V5_ROWS[None]], metadata=meta))
    assert raw.input_format == "bgr255"
    assert raw.preprocess(image)[0][0, :, 30, 30].tolist() == [10.0, 20.0, 30.0]
    assert OnnxYoloDetector(raw.model_path, input_format="rgb01").input_format == "rgb01"
    bad = const_model([V5_ROWS[None]], metadata={"names": '["a", "b"]', "input_format": "yuv"})
    with pytest.raises(CamrangeError, match=r"const2\.onnx: unknown input_format 'yuv'"):
        OnnxYoloDetector(bad)


def test_detect_blob_borders_follow_the_image_size_and_pad(tmp_path):
    """The kept input buffer's borders are reused for frames of one size, rewritten otherwise."""
    det = conv_head_detector(tmp_path, np.random.default_rng(0))
    seen = []
    infer = det.infer

    def spy(blob):
        seen.append(blob.copy())
        return infer(blob)

    det.infer = spy  # type: ignore[method-assign]
    rng = np.random.default_rng(1)
    sizes = [(40, 64), (40, 64), (64, 40), (40, 64), (64, 64), (40, 64)]
    for k, (h, w) in enumerate(sizes):
        if k == 3:
            det.pad_value = 0  # a changed border value is a changed border
        image = rng.integers(0, 256, (h, w, 3), dtype=np.uint8)
        det.detect(image)
        np.testing.assert_array_equal(seen[-1], det.preprocess(image)[0], err_msg=f"frame {k} {w}x{h}")
    with pytest.raises(ValueError):
        det.detect(np.zeros((0, 5, 3), np.uint8))
    image = rng.integers(0, 256, (40, 64, 3), dtype=np.uint8)
    det.detect(image)  # after a refused frame
    np.testing.assert_array_equal(seen[-1], det.preprocess(image)[0])


def test_yolov5_candidates_are_the_rows_the_objectness_keeps():
    from camrange.detect.decoders import decode_yolov5, yolov5_candidates

    out = np.random.default_rng(4).random((1, 500, 7)).astype(np.float32)
    out[0, 10, 4] = 0.25  # on the threshold: kept
    xywh, obj, cls = decode_yolov5(out)
    keep = obj >= 0.25
    got = yolov5_candidates(out, 0.25)
    for a, b in zip(got, (xywh[keep], obj[keep], cls[keep]), strict=True):
        np.testing.assert_array_equal(a, b)
    none = yolov5_candidates(out, 2.0)
    assert [a.shape for a in none] == [(0, 4), (0,), (0, 2)]
    with pytest.raises(CamrangeError, match="yolov5 layout"):
        yolov5_candidates(np.zeros((1, 5, 3)), 0.5)


def test_detections_are_valid_read_only_and_non_finite_scores_dropped(const_model):
    """The detector builds its Detections unchecked: they must pass the checks anyway."""
    from camrange.detect import Detections

    rows = np.vstack([V5_ROWS, [[30, 30, 8, 8, 1.0, np.inf, 0.1]], [[20, 20, 8, 8, 1.0, np.nan, 0.1]]])
    det = OnnxYoloDetector(const_model([rows[None]], metadata={"names": '["a", "b"]'}))
    d = det(IMAGE)
    assert len(d) == 3  # the inf and NaN class scores are not detections (an inf used to raise)
    checked = Detections(d.xyxy, d.confidence, d.class_id, d.class_names)
    for key in ("xyxy", "confidence", "class_id"):
        got, want = getattr(d, key), getattr(checked, key)
        np.testing.assert_array_equal(got, want)
        assert got.dtype == want.dtype and got.flags.c_contiguous and not got.flags.writeable
    assert d.class_names == checked.class_names and len(det(np.zeros((8, 8, 3), np.uint8))) == 3


def test_one_detector_serves_two_threads(tmp_path):
    """Each thread letterboxes into its own buffer: a frame's input is not overwritten mid-run.

    Thread A's inference waits while thread B detects a whole other frame (onnxruntime
    releases the GIL during its run, so this interleaving happens on its own under load;
    here it is forced). A's blob must still be A's frame. With one shared buffer it was B's.
    """
    det = conv_head_detector(tmp_path, np.random.default_rng(0))
    rng = np.random.default_rng(2)
    frame_a = rng.integers(0, 256, (40, 64, 3), dtype=np.uint8)
    frame_b = rng.integers(0, 256, (64, 40, 3), dtype=np.uint8)
    want_a, want_b = det.preprocess(frame_a)[0], det.preprocess(frame_b)[0]
    infer = det.infer
    b_done = threading.Event()
    seen: dict[str, np.ndarray] = {}
    results: dict[str, object] = {}

    def spy(blob):
        if threading.current_thread().name == "A":
            b = threading.Thread(target=lambda: results.setdefault("b", det.detect(frame_b)), name="B")
            b.start()
            b.join()
            b_done.set()
            seen["A"] = blob.copy()  # what onnxruntime would read now
        else:
            seen["B"] = blob.copy()
        return infer(blob)

    det.infer = spy  # type: ignore[method-assign]
    a = threading.Thread(target=lambda: results.setdefault("a", det.detect(frame_a)), name="A")
    a.start()
    a.join()
    assert b_done.is_set()
    np.testing.assert_array_equal(seen["B"], want_b)
    np.testing.assert_array_equal(seen["A"], want_a)  # was frame B's letterbox


def test_threads_sharing_a_detector_get_the_serial_results(tmp_path):
    det = conv_head_detector(tmp_path, np.random.default_rng(0))
    rng = np.random.default_rng(3)
    frames = [rng.integers(0, 256, (40 + 8 * (k % 3), 64, 3), dtype=np.uint8) for k in range(24)]
    serial = [det(f) for f in frames]
    out: list[object] = [None] * len(frames)

    def work(start: int) -> None:
        for k in range(start, len(frames), 2):
            out[k] = det(frames[k])

    threads = [threading.Thread(target=work, args=(s,)) for s in (0, 1)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for k, (got, want) in enumerate(zip(out, serial, strict=True)):
        assert got is not None
        np.testing.assert_array_equal(got.xyxy, want.xyxy, err_msg=f"frame {k}")
        np.testing.assert_array_equal(got.confidence, want.confidence, err_msg=f"frame {k}")


def test_a_class_name_given_twice_is_refused_at_load(const_model):
    # car would map to one id only and Detections (sweep of the API) refuse the pair per frame
    path = const_model([V5_ROWS[None]], metadata={"names": '["car", "car"]'})
    with pytest.raises(
        CamrangeError, match=r"const\d\.onnx: metadata 'names': 'car' is given twice \(ids 0 and 1\)"
    ):
        OnnxYoloDetector(path)
    plain = const_model([V5_ROWS[None]])
    with pytest.raises(CamrangeError, match=r"class_names: 'b' is given twice"):
        OnnxYoloDetector(plain, layout="yolov5", class_names=["b", "b"])
