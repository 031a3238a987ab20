import cv2
import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from camrange.detect.letterbox import Letterbox, aspect_input_size, letterbox
from camrange.detect.nms import box_iou, nms, nms_numpy


@pytest.mark.parametrize(
    ("a", "b", "iou"),
    [
        ([0, 0, 2, 2], [1, 0, 3, 2], 1 / 3),  # 2 / (4 + 4 - 2)
        ([0, 0, 2, 2], [0, 0, 2, 2], 1.0),
        ([0, 0, 2, 2], [2, 2, 4, 4], 0.0),  # touching corners
        ([0, 0, 4, 4], [1, 1, 2, 2], 1 / 16),  # contained
        ([0, 0, 0, 0], [0, 0, 0, 0], 0.0),  # degenerate: no NaN
    ],
)
def test_box_iou(a, b, iou):
    assert box_iou(np.array([a]), np.array([b]))[0, 0] == pytest.approx(iou)


BOXES = np.array(
    [
        [0, 0, 10, 10],  # 0: score 0.5, IoU with 1 = 81/100 -> suppressed
        [1, 1, 10, 10],  # 1: best
        [0, 0, 10, 10],  # 2: other class, kept
        [50, 50, 55, 55],  # 3: far away, kept
        [0, 0, 10, 5],  # 4: IoU with 1 = 36/(81+50-36) = 0.379 -> kept at 0.45
    ],
    float,
)
SCORES = np.array([0.5, 0.9, 0.8, 0.3, 0.4])
CLASSES = np.array([0, 0, 1, 0, 0])


@pytest.mark.parametrize("backend", ["numpy", "opencv", "auto"])
def test_nms_hand_computed(backend):
    keep = nms(BOXES, SCORES, CLASSES, 0.45, backend=backend)
    assert keep.tolist() == [1, 2, 4, 3]
    assert nms(BOXES, SCORES, CLASSES, 0.3, backend=backend).tolist() == [1, 2, 3]
    assert nms(BOXES, SCORES, CLASSES, 0.45, max_detections=2, backend=backend).tolist() == [1, 2]
    assert nms(BOXES[:0], SCORES[:0], CLASSES[:0], backend=backend).shape == (0,)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.integers(1, 40))
def test_opencv_and_numpy_agree(seed, n):
    rng = np.random.default_rng(seed)
    xy = rng.uniform(0, 100, (n, 2))
    boxes = np.concatenate([xy, xy + rng.uniform(5, 40, (n, 2))], 1)
    scores = rng.permutation(n) / n + 0.01  # distinct scores: a unique greedy order
    cls = rng.integers(0, 3, n)
    a = nms(boxes, scores, cls, 0.5, backend="opencv")
    b = nms_numpy(boxes, scores, cls, 0.5)
    assert a.tolist() == b.tolist()


def test_letterbox_640x480_into_416():
    image = np.zeros((480, 640, 3), np.uint8)
    image[:, :, 2] = 255  # red in BGR
    blob, lb = letterbox(image, (416, 416))
    # scale 416 / 640 = 0.65; 480 * 0.65 = 312 rows; (416 - 312) / 2 = 52 rows of border
    assert lb.scale_xy == (0.65, 0.65) and lb.pad_xy_px == (0, 52)
    assert blob.shape == (1, 3, 416, 416) and blob.dtype == np.float32
    assert blob[0, 0, 200, 200] == pytest.approx(1.0)  # R channel first
    assert blob[0, 2, 200, 200] == pytest.approx(0.0)
    assert blob[0, 0, 10, 10] == pytest.approx(114 / 255)  # border
    assert image[0, 0, 2] == 255 and image[0, 0, 0] == 0  # caller's image untouched
    box = lb.to_image(np.array([[65.0, 52.0 + 65.0, 130.0, 52.0 + 130.0]]))
    assert box == pytest.approx(np.array([[100, 100, 200, 200]]))
    assert lb.to_image(np.array([[-10.0, 0, 500, 500]])).tolist() == [[0, 0, 640, 480]]


@given(st.integers(8, 900), st.integers(8, 900))
@settings(max_examples=30, deadline=None)
def test_letterbox_round_trip(w, h):
    _, lb = letterbox(np.zeros((h, w, 3), np.uint8), (320, 256))
    xyxy = np.array([[0.0, 0.0, w, h], [w / 4, h / 3, w / 2, h / 2]])
    sx, sy = lb.scale_xy
    px, py = lb.pad_xy_px
    to_input = xyxy * [sx, sy, sx, sy] + [px, py, px, py]
    assert np.all(to_input[0] >= -1e-9) and to_input[0, 2] <= 320 + 1e-9
    assert lb.to_image(to_input) == pytest.approx(xyxy)


coord = st.one_of(
    st.floats(-500.0, 1500.0, allow_nan=False),
    st.sampled_from([0.0, -0.0, 52.0, 640.0, np.nan, np.inf, -np.inf]),
)


@given(
    st.lists(st.tuples(coord, coord, coord, coord), min_size=0, max_size=9),
    st.floats(0.05, 4.0),
    st.floats(0.05, 4.0),
    st.integers(0, 80),
    st.integers(0, 80),
)
@settings(max_examples=300, deadline=None)
def test_to_image_float_path_is_bit_identical_to_numpy(boxes, sx, sy, px, py):
    """Up to 8 finite boxes map on Python floats: the same values and signs as the numpy form."""
    lb = Letterbox((sx, sy), (px, py), (640, 480), (416, 416))
    xyxy = np.array(boxes, np.float64).reshape(-1, 4)
    with np.errstate(invalid="ignore"):
        ref = np.clip(
            (xyxy - np.array([px, py, px, py], np.float64)) / np.array([sx, sy, sx, sy]),
            0.0,
            np.array([640.0, 480.0, 640.0, 480.0]),
        )
        got = lb.to_image(xyxy)
    assert got.dtype == np.float64 and got.shape == ref.shape
    np.testing.assert_array_equal(got, ref)  # NaN where NaN
    assert np.array_equal(np.signbit(got), np.signbit(ref))


def test_letterbox_grey_and_bgra_and_bad_input():
    assert letterbox(np.zeros((20, 30), np.uint8), (32, 32))[0].shape == (1, 3, 32, 32)
    assert letterbox(np.zeros((20, 30, 4), np.uint8), (32, 32))[0].shape == (1, 3, 32, 32)
    with pytest.raises(ValueError, match="uint8"):
        letterbox(np.zeros((20, 30, 3)), (32, 32))
    with pytest.raises(ValueError, match="image_bgr"):
        letterbox(np.zeros((0, 30, 3), np.uint8), (32, 32))
    assert isinstance(Letterbox((1.0, 1.0), (0, 0), (1, 1), (1, 1)), Letterbox)


def _blob_reference(
    image: np.ndarray, size_wh: tuple[int, int], pad: int, input_format: str = "rgb01"
) -> np.ndarray:
    """The usual recipe: resize, paste on a grey canvas, ``cv2.dnn.blobFromImage``."""
    h, w = image.shape[:2]
    scale = min(size_wh[0] / w, size_wh[1] / h)
    nw, nh = max(1, round(w * scale)), max(1, round(h * scale))
    left, top = (size_wh[0] - nw) // 2, (size_wh[1] - nh) // 2
    canvas = np.full((size_wh[1], size_wh[0], 3), pad, np.uint8)
    canvas[top : top + nh, left : left + nw] = cv2.resize(image, (nw, nh), interpolation=cv2.INTER_LINEAR)
    if input_format == "bgr255":
        return cv2.dnn.blobFromImage(canvas, 1.0, swapRB=False)
    return cv2.dnn.blobFromImage(canvas, 1.0 / 255.0, swapRB=True)


@given(st.integers(1, 700), st.integers(1, 700), st.sampled_from([(416, 416), (320, 256), (64, 96)]))
@settings(max_examples=25, deadline=None)
def test_letterbox_matches_blob_from_image(w, h, size_wh):
    image = np.random.default_rng(w * 1000 + h).integers(0, 256, (h, w, 3), dtype=np.uint8)
    blob, _ = letterbox(image, size_wh, 114)
    np.testing.assert_allclose(blob, _blob_reference(image, size_wh, 114), rtol=0, atol=1e-7)


@given(st.integers(1, 700), st.integers(1, 700), st.sampled_from([(416, 416), (64, 96)]))
@settings(max_examples=15, deadline=None)
def test_letterbox_bgr255_is_the_same_canvas_unswapped_and_unscaled(w, h, size_wh):
    # closed form: the bgr255 blob is the rgb01 blob with its planes reversed, times 255
    image = np.random.default_rng(w * 7 + h).integers(0, 256, (h, w, 3), dtype=np.uint8)
    blob, lb = letterbox(image, size_wh, 114, input_format="bgr255")
    np.testing.assert_array_equal(blob, _blob_reference(image, size_wh, 114, "bgr255"))
    unit, lb_unit = letterbox(image, size_wh, 114)
    np.testing.assert_allclose(blob[:, ::-1] / 255.0, unit, rtol=0, atol=1e-7)
    assert lb == lb_unit


def test_letterbox_rejects_an_unknown_input_format():
    with pytest.raises(ValueError, match="input_format"):
        letterbox(np.zeros((8, 8, 3), np.uint8), (32, 32), input_format="rgb255")  # type: ignore[arg-type]


def test_letterbox_writes_into_a_given_buffer_and_refills_its_border():
    image = np.random.default_rng(1).integers(0, 256, (480, 640, 3), dtype=np.uint8)
    out = np.full((1, 3, 416, 416), 7.0, np.float32)  # stale content everywhere
    blob, _ = letterbox(image, (416, 416), out=out)
    assert blob is out
    np.testing.assert_allclose(out, _blob_reference(image, (416, 416), 114), rtol=0, atol=1e-7)
    same = np.zeros((416, 416, 3), np.uint8)  # already the input size: no resize, no border
    assert letterbox(same, (416, 416), out=out)[0].max() == 0.0
    with pytest.raises(ValueError, match="out: expected"):
        letterbox(image, (416, 416), out=np.zeros((1, 3, 320, 320), np.float32))


def test_letterbox_can_leave_a_filled_border_alone():
    """``fill_border=False`` writes the inside only: same blob when the border is already there."""
    rng = np.random.default_rng(2)
    first, second = (rng.integers(0, 256, (480, 640, 3), dtype=np.uint8) for _ in range(2))
    out = np.empty((1, 3, 416, 416), np.float32)
    letterbox(first, (416, 416), out=out, input_format="bgr255")
    letterbox(second, (416, 416), out=out, input_format="bgr255", fill_border=False)
    expected, _ = letterbox(second, (416, 416), input_format="bgr255")
    np.testing.assert_array_equal(out, expected)
    stale = np.full((1, 3, 416, 416), 7.0, np.float32)
    letterbox(second, (416, 416), out=stale, fill_border=False)
    assert (stale[0, :, :52] == 7.0).all() and (stale[0, :, 52:364] != 7.0).any()  # only the inside


@pytest.mark.parametrize("backend", ["auto", "opencv", "numpy"])
def test_nms_of_one_box_keeps_it(backend):
    one = nms(np.array([[0.0, 0.0, 10.0, 10.0]]), np.array([0.3]), np.array([2]), backend=backend)
    assert one.tolist() == [0] and one.dtype == np.int64


@given(
    st.integers(16, 8000),
    st.integers(16, 8000),
    st.sampled_from([(416, 416), (640, 640), (320, 256)]),
)
@example(16, 518, (640, 640))  # the case that showed the bound must be relative to the unrounded width
def test_aspect_input_size_keeps_the_budget_and_the_aspect(w, h, nominal):
    in_w, in_h = aspect_input_size((w, h), nominal)
    assert in_w % 32 == 0 and in_h % 32 == 0 and in_w >= 32 and in_h >= 32
    budget = nominal[0] * nominal[1]
    # the width is rounded to a stride at most half a stride above the budget's
    assert in_w * in_h <= budget + 16 * in_h or in_w == 32
    if min(in_w, in_h) > 32:  # no side clamped at one stride
        ratio = (in_w / in_h) / (w / h)  # the height's rounding costs aspect only via the budget cap
        # the width is within half a stride of its unrounded value, so relative to that value
        # (at least in_w - 16), not to in_w: w=16, h=518 at 640x640 gives 128 for 112.6
        assert abs(ratio - 1) <= (1 + 16 / in_h) ** 2 - 1 + 16 / (in_w - 16) + 1e-12
    assert aspect_input_size(nominal, nominal) == nominal  # the model's own aspect: its own size
