import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from camrange.detect.detections import Detections
from camrange.errors import CamrangeError

NAMES = ("person", "car", "truck")


def make(n=3):
    xyxy = np.arange(n * 4, dtype=float).reshape(n, 4)
    return Detections(xyxy, np.linspace(0.1, 0.9, n), np.arange(n) % 3, NAMES)


def test_fields_are_typed_and_read_only():
    d = make()
    assert d.xyxy.dtype == np.float64 and d.class_id.dtype == np.int64
    assert d.confidence.dtype == np.float64
    with pytest.raises(ValueError):
        d.xyxy[0, 0] = 1.0
    assert len(d) == 3 and d.class_name == ("person", "car", "truck")


def test_input_array_is_not_aliased():
    xyxy = np.zeros((1, 4))
    d = Detections(xyxy, [0.5], [0], NAMES)
    xyxy[0, 0] = 7
    assert d.xyxy[0, 0] == 0


def test_empty_is_valid():
    d = Detections.empty(NAMES)
    assert d.xyxy.shape == (0, 4) and len(d) == 0
    assert d[np.zeros(0, bool)].xyxy.shape == (0, 4)
    assert len(d.filter_classes(["car"])) == 0
    assert Detections([], [], [], ()).xyxy.shape == (0, 4)


@pytest.mark.parametrize(
    ("xyxy", "conf", "cls", "match"),
    [
        ([[0, 0, 1]], [0.5], [0], "xyxy"),
        ([0, 0, 1, 1], [0.5], [0], "xyxy"),
        ([[0, 0, 1, 1]], [0.5, 0.2], [0], "confidence"),
        ([[0, 0, 1, 1]], [0.5], [0, 1], "class_id"),
        ([[0, 0, 1, 1]], [np.nan], [0], "confidence"),
        ([[0, 0, 1, 1]], [np.inf], [0], "confidence"),
        ([[0, 0, np.inf, 1]], [0.5], [0], "xyxy"),
        ([[0, 0, 1, 1]], [0.5], [3], "class_id"),
        ([[0, 0, 1, 1]], [0.5], [-1], "class_id"),
        ([[0, 0, 1, 1]], [0.5], [0.5], "class_id"),
    ],
)
def test_validation(xyxy, conf, cls, match):
    with pytest.raises(ValueError, match=match):
        Detections(xyxy, conf, cls, NAMES)


def test_nan_boxes_allowed():
    d = Detections([[np.nan] * 4], [0.5], [1], NAMES)
    assert np.isnan(d.xyxy).all()


def test_indexing_mask_array_int_slice():
    d = make(5)
    m = d[d.confidence > 0.5]
    assert len(m) == 2 and np.all(m.confidence > 0.5)
    assert d[np.array([4, 0])].class_id.tolist() == [1, 0]
    assert len(d[2]) == 1 and d[2].xyxy.shape == (1, 4)
    assert len(d[1:3]) == 2
    assert len(d[[]]) == 0
    with pytest.raises(IndexError):
        d[np.array([True, False])]


def test_filter_classes():
    d = make(6)
    assert d.filter_classes(["car", "truck"]).class_name == ("car", "truck", "car", "truck")
    with pytest.raises(CamrangeError, match="'bus'"):
        d.filter_classes(["bus"])


def test_concat_remaps_class_names():
    a = Detections([[0, 0, 1, 1]], [0.5], [1], ("person", "car"))
    b = Detections([[0, 0, 2, 2], [1, 1, 2, 2]], [0.7, 0.2], [0, 1], ("car", "bus"))
    c = Detections.concat([a, b, Detections.empty(("x",))])
    assert c.class_names == ("person", "car", "bus", "x")
    assert c.class_name == ("car", "car", "bus")
    assert len(Detections.concat([])) == 0


def test_size_wh_and_repr():
    d = Detections([[10, 20, 40, 60]], [0.5], [1], NAMES)
    assert d.size_wh.tolist() == [[30, 40]]
    assert "car" in repr(d)


@given(st.lists(st.booleans(), min_size=0, max_size=12))
def test_mask_keeps_rows_parallel(mask):
    d = make(len(mask))
    m = np.array(mask, dtype=bool)
    sub = d[m]
    assert np.array_equal(sub.xyxy, d.xyxy[m])
    assert np.array_equal(sub.confidence, d.confidence[m])
    assert np.array_equal(sub.class_id, d.class_id[m])


@pytest.mark.parametrize(
    ("names", "match"),
    [
        ("person", "class_names: expected a sequence of class names, got a single str 'person'"),
        (None, "NoneType"),
    ],
)
def test_class_names_must_be_a_sequence(names, match):
    with pytest.raises(TypeError, match=match):
        Detections([[10, 20, 30, 60]], [0.9], [0], names)
    with pytest.raises(TypeError, match="class_names"):
        Detections.empty(names)


@pytest.mark.parametrize(
    ("cls", "error", "match"),
    [
        (
            [1e20],
            ValueError,
            r"class_id: expected values in \[0, 3\) for 3 class names, got range \[1e\+20, 1e\+20\]",
        ),
        (np.array([2**63 + 1], np.uint64), ValueError, r"got range \[9223372036854775809, "),
        ([np.nan], ValueError, "class_id: expected integers, got nan"),
        (["1"], TypeError, "class_id: expected integers, got an array of <U1"),
    ],
)
def test_class_ids_are_checked_before_the_cast(cls, error, match):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning of a float -> int64 overflow
        with pytest.raises(error, match=match):
            Detections([[10, 20, 30, 60]], [0.9], cls, NAMES)


def test_out_of_range_scores_are_kept_as_written():
    """Confidence is documented as a finite score: other tools' files are not rewritten."""
    assert Detections([[0, 0, 1, 1]], [1.5], [0], NAMES).confidence.tolist() == [1.5]


def test_concat_takes_any_iterable():
    parts = (make(2)[i] for i in range(2))
    assert len(Detections.concat(parts)) == 2
    assert len(Detections.concat(iter([]))) == 0


def test_a_bool_is_not_an_index():
    with pytest.raises(TypeError, match=r"index: expected a row number.*got the bool True"):
        make()[True]


def test_filter_classes_refuses_a_single_str():
    with pytest.raises(TypeError, match="names: expected a sequence of class names, got a single str 'car'"):
        make().filter_classes("car")


def test_classes_are_matched_regardless_of_case_where_that_is_one_class():
    from camrange.detect.detections import class_ids_for
    from camrange.errors import CamrangeError

    kitti = ("Car", "Van", "Truck", "Pedestrian")
    assert class_ids_for(["car", "PEDESTRIAN"], kitti).tolist() == [0, 3]  # was "unknown class 'car'"
    assert class_ids_for(["car"], ("car", "Car")).tolist() == [0]  # as written first
    with pytest.raises(CamrangeError) as refused:
        class_ids_for(["CAR"], ("car", "Car"))  # two classes regardless of case: which is meant?
    # it said "unknown class 'CAR'" (sweep S5)
    assert (
        str(refused.value)
        == "class 'CAR' matches 'car' and 'Car', which differ only by case: write one as it is"
    )
