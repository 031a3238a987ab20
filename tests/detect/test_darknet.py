"""The Darknet converter checked against the independent numpy forward pass."""

import numpy as np
import pytest

from camrange.detect.darknet_cfg import (
    ConvLayer,
    WeightsHeader,
    load_darknet,
    parse_cfg,
    read_weights,
    write_weights,
)
from camrange.detect.darknet_reference import reference_boxes
from camrange.detect.letterbox import letterbox
from camrange.errors import CamrangeError
from tests.detect._darknet_cases import TINY_CFG, random_params

pytest.importorskip("onnx")
from camrange.detect.darknet import convert_darknet
from camrange.detect.onnx_yolo import OnnxYoloDetector


@pytest.fixture
def tiny(tmp_path):
    cfg = tmp_path / "tiny.cfg"
    cfg.write_text(TINY_CFG)
    weights = write_weights(tmp_path / "tiny.weights", random_params(np.random.default_rng(1)))
    return cfg, weights


def test_shapes_and_layers(tiny):
    model = load_darknet(*tiny)
    assert model.input_size_wh == (72, 72)
    assert model.shapes[1] == (8, 36, 36)  # maxpool 2/2
    assert model.shapes[3] == (8, 18, 18)  # route group 1 of 2
    assert model.shapes[7] == (24, 18, 18)  # maxpool size 2 stride 1 keeps the size
    assert model.shapes[8] == (24, 18, 18)  # SPP-style maxpool 5/1
    assert model.shapes[10] == (48, 9, 9)
    assert model.shapes[-1] == (21, 18, 18)
    assert model.yolo_indices == [13, 19]
    assert model.header == WeightsHeader(0, 2, 0, 0)
    conv = model.layers[0]
    assert isinstance(conv, ConvLayer) and conv.weight.shape == (8, 3, 3, 3)


@pytest.mark.parametrize("input_format", ["bgr255", "rgb01"])
@pytest.mark.parametrize(
    ("convert_size", "run_size", "dynamic"),
    [(None, None, False), ((64, 96), None, False), (None, None, True), (None, (96, 64), True)],
)
def test_converter_matches_reference(tiny, tmp_path, convert_size, run_size, dynamic, input_format):
    cfg, weights = tiny
    out = convert_darknet(
        cfg,
        weights,
        tmp_path / "m" / "tiny.onnx",
        ["a", "b"],
        convert_size,
        dynamic=dynamic,
        input_format=input_format,
    )
    det = OnnxYoloDetector(out, confidence=0.3, input_size=run_size)
    input_size = run_size or convert_size
    assert det.layout == "yolov5" and det.class_names == ("a", "b")
    assert det.input_format == input_format  # read from the metadata
    model = load_darknet(cfg, weights, input_size)
    assert det.input_size_wh == model.input_size_wh
    rng = np.random.default_rng(2)
    image = rng.integers(0, 256, (50, 80, 3), dtype=np.uint8)
    blob, lb = det.preprocess(image)
    (onnx_out,) = det.infer(blob)
    # the reference is Darknet's own forward pass, on Darknet's input: RGB in [0, 1]
    ref = reference_boxes(model, letterbox(image, det.input_size_wh, det.pad_value, input_format="rgb01")[0])
    w, h = model.input_size_wh
    assert onnx_out.shape == (1, 3 * (h // 8 * w // 8 + h // 4 * w // 4), 7)
    assert np.abs(onnx_out[0, :, :4] - ref[:, :4]).max() < 1e-3  # pixels
    assert np.abs(onnx_out[0, :, 4:] - ref[:, 4:]).max() < 1e-5
    # the same detections after threshold + NMS
    got, want = det.postprocess([onnx_out], lb), det.postprocess([ref[None]], lb)
    assert len(got) > 0 and got.class_id.tolist() == want.class_id.tolist()
    assert np.abs(got.xyxy - want.xyxy).max() < 1e-3


def test_metadata_is_self_describing(tiny, tmp_path):
    import onnx

    out = convert_darknet(*tiny, tmp_path / "tiny.onnx", ["a", "b"])
    meta = {p.key: p.value for p in onnx.load(str(out)).metadata_props}
    assert meta["names"] == '["a", "b"]' and meta["layout"] == "yolov5"
    assert meta["source"] == "darknet:tiny.cfg" and meta["darknet_version"] == "0.2.0"
    assert meta["input_format"] == "bgr255"
    assert not (tmp_path / "tiny.onnx.part").exists()


def test_bgr255_needs_a_first_convolution_over_three_channels(tiny, tmp_path):
    cfg, weights = tiny
    # a 1x1 maxpool first: same shapes and weights, but no convolution to fold the scaling into
    first_pool = TINY_CFG.replace("[convolutional]", "[maxpool]\nsize=1\nstride=1\n\n[convolutional]", 1)
    cfg.write_text(first_pool.replace("layers = -1, 5", "layers = -1, 6"))  # absolute index shifts
    with pytest.raises(CamrangeError, match=r"bgr255.*rgb01"):
        convert_darknet(cfg, weights, tmp_path / "t.onnx")
    det = OnnxYoloDetector(convert_darknet(cfg, weights, tmp_path / "t.onnx", input_format="rgb01"))
    assert det.input_format == "rgb01"
    with pytest.raises(CamrangeError, match="input_format"):
        convert_darknet(cfg, weights, tmp_path / "t.onnx", input_format="bgr")  # type: ignore[arg-type]


@pytest.mark.parametrize(("version", "header_bytes"), [((0, 1, 0), 16), ((0, 2, 0), 20), ((1, 0, 0), 20)])
def test_weights_header_versions(tmp_path, version, header_bytes):
    path = write_weights(tmp_path / "w.weights", [np.arange(3.0)], version, seen=123456)
    assert path.stat().st_size == header_bytes + 12
    header, values = read_weights(path)
    assert (header.major, header.minor, header.revision, header.seen) == (*version, 123456)
    assert values.tolist() == [0.0, 1.0, 2.0]


def test_weights_mismatch(tiny, tmp_path):
    cfg, _ = tiny
    params = random_params(np.random.default_rng(0))
    short = write_weights(tmp_path / "short.weights", params[:-1])
    with pytest.raises(CamrangeError, match="ends early"):
        load_darknet(cfg, short)
    long = write_weights(tmp_path / "long.weights", [*params, np.zeros(5)])
    with pytest.raises(CamrangeError, match="do not belong"):
        load_darknet(cfg, long)
    tiny_file = tmp_path / "t.weights"
    tiny_file.write_bytes(b"abc")
    with pytest.raises(CamrangeError, match="too short"):
        load_darknet(cfg, tiny_file)


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (lambda s: s.replace("activation=mish", "activation=elu"), "activation 'elu'"),
        (
            lambda s: s.replace("[upsample]", "[reorg]"),
            r"tiny\.cfg:\d+: \[reorg\] \(layer 16\).*not",
        ),
        (lambda s: s.replace("layers = -3", "layers = 40"), "out of range"),
        (lambda s: s.replace("group_id=1", "group_id=2"), "group_id=2"),
        (lambda s: s.replace("classes=2\nnum=6\nscale_x_y = 1.2", "classes=3\nnum=6"), "channels"),
        (lambda s: s.replace("[net]", "[nett]"), "starts with a \\[net\\]"),
        (lambda s: s.replace("width=72", "width 72"), r"tiny\.cfg:4: expected"),
        (lambda s: s.replace("from=-2", "from=-3"), "differ"),
    ],
)
def test_bad_cfg(tiny, edit, match):
    cfg, weights = tiny
    cfg.write_text(edit(TINY_CFG))
    with pytest.raises(CamrangeError, match=match):
        load_darknet(cfg, weights)


def test_parse_cfg_sections(tiny):
    sections = parse_cfg(tiny[0])
    assert sections[0].kind == "net" and sections[0].options["width"] == "72"
    assert [s.kind for s in sections].count("yolo") == 2
