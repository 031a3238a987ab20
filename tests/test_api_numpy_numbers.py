"""Numbers as numpy gives them keep working across the API's argument checks (sweep S2).

The session's checks refused 0-d arrays (``np.array(0.3)``, what ``np.asarray`` makes of
a number) that were taken before, and the fisheye helpers returned 0-d arrays for plain
numbers; a few messages and one OpenCV convention (``thickness=-1``, a filled box) were off.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from camrange.camera import Pinhole, angle_of_radius, radius_of_angle
from camrange.detect.labels import read_coco_json
from camrange.errors import CamrangeError
from camrange.omni.cube import cube_face_camera
from camrange.omni.layout import Boundaries
from camrange.omni.lens import ImageCircle, Lens, parse_lens
from camrange.omni.project import _check_fill
from camrange.track.tracker import BoxTracker
from camrange.viz.annotate import annotate


def test_zero_d_arrays_are_numbers_again() -> None:
    assert BoxTracker(iou_threshold=np.array(0.3), max_age=np.array(3)).max_age == 3
    assert Lens("equidistant", np.array(90.0)).radius(np.radians(45.0)) == pytest.approx(0.5)
    assert parse_lens("FC-E8", np.array(90.0)).name == "fc-e8"
    assert float(ImageCircle(np.array(100.0), np.array(100.0), np.array(50.0)).radius_px) == 50.0
    assert cube_face_camera(512, np.array(90.0)).fx == pytest.approx(255.5, abs=0.5)
    empty = np.zeros((0, 2))
    assert Boundaries(empty, empty, np.array(2048), np.array(1024)).width == 2048
    with pytest.raises(TypeError):  # still no bool, no 1-element array
        BoxTracker(iou_threshold=np.array(True))
    with pytest.raises(TypeError):
        BoxTracker(iou_threshold=np.array([0.3]))


def test_zero_d_arrays_are_stored_as_numbers_and_the_camera_still_refuses_them() -> None:
    """Sweep S3: stored as arrays they broke saving and hashing, and could change after the check."""
    lens = Lens("equidistant", np.array(90.0))
    circle = ImageCircle(np.array(100.0), np.array(100.0), np.array(50.0))
    assert type(lens.max_zenith_deg) is float and type(circle.radius_px) is float
    hash(lens), hash(circle)
    with pytest.raises(TypeError, match="fx must be a number"):  # as at the session's start
        Pinhole(np.array(500.0), 500.0, 319.5, 239.5, 640, 480)  # type: ignore[arg-type]


def test_the_fisheye_helpers_give_a_number_for_a_number() -> None:
    for value in (radius_of_angle("equisolid", 0.5), angle_of_radius("equisolid", 0.5)):
        assert isinstance(value, float) and not isinstance(value, np.ndarray)  # np.float64 is a float
    assert isinstance(Lens("equidistant", 90.0).radius(0.5), float)
    json.dumps({"r": radius_of_angle("equidistant", 0.25)})  # a 0-d array is not JSON


def test_a_scalar_style_fill_is_taken_on_bgr_only_and_its_count_said() -> None:
    assert _check_fill((1, 2, 3, 0), np.zeros((2, 2, 3), np.uint8)).tolist() == [1, 2, 3]
    assert _check_fill((7, 0, 0, 0), np.zeros((2, 2), np.uint8)).tolist() == [7]  # cv2.Scalar(7) on grey
    with pytest.raises(CamrangeError, match="got 4 values"):  # said 'got 3 values' for 4 given
        _check_fill((1, 2, 3, 0), np.zeros((2, 2, 2), np.uint8))


def test_annotate_draws_filled_boxes_and_says_the_box_shape() -> None:
    image = np.zeros((40, 40, 3), np.uint8)
    for thickness in (-1, -1.0, np.array(-1)):  # -1.0: a raw cv2.error (sweep S3)
        filled = annotate(image, [[5.0, 5.0, 30.0, 30.0]], ["car"], [3.0], thickness=thickness)
        assert (filled[15, 15] != 0).any()  # cv2.FILLED: inside the box too (it was refused)
    with pytest.raises(ValueError, match="from 1 to 1000, got 0"):
        annotate(image, [[5.0, 5.0, 30.0, 30.0]], ["car"], [3.0], thickness=0)
    with pytest.raises(ValueError, match=r"expected shape \(N, 4\), got \(1, 8\)"):
        annotate(image, [[10, 10, 50, 50, 60, 60, 70, 70]], ["car"], [3.0])


def test_a_coco_category_given_twice_is_said_once(tmp_path) -> None:
    doc = {
        "images": [{"id": 1, "file_name": "a.png", "width": 64, "height": 48}],
        "annotations": [],
        "categories": [{"id": 1, "name": "car"}, {"id": 1, "name": "car"}],
    }
    path = tmp_path / "r.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(CamrangeError, match=r"r\.json: category 1 is given twice named 'car'"):
        read_coco_json(path)  # was 'categories 1 and 1 are both named'
