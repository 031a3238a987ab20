"""Detections refuse a class name given twice, naming it and both ids.

Reference: with ``("car", "car")`` the name ``car`` mapped to id 1 only, so
``filter_classes(["car"])`` dropped the boxes of id 0 (0 of 1 kept).
"""

from __future__ import annotations

import pytest

from camrange.detect.detections import Detections, class_ids_for
from camrange.errors import CamrangeError


@pytest.mark.parametrize(
    ("names", "match"),
    [
        (("car", "car"), r"class_names: 'car' is given twice \(ids 0 and 1\)"),
        (("person", "car", "bus", "car"), r"'car' is given twice \(ids 1 and 3\)"),
        (["a", "b", "a", "b"], r"'a' is given twice \(ids 0 and 2\)"),
    ],
)
def test_a_name_given_twice_is_refused(names, match):
    with pytest.raises(CamrangeError, match=match):
        Detections([[0, 0, 1, 1]], [0.5], [0], names)
    with pytest.raises(CamrangeError, match=match):
        Detections.empty(names)


def test_names_differing_by_case_are_distinct_classes():
    d = Detections([[0, 0, 1, 1], [0, 0, 2, 2]], [0.5, 0.6], [0, 1], ("car", "Car"))
    assert d.filter_classes(["Car"]).class_id.tolist() == [1]
    assert class_ids_for(["car"], d.class_names).tolist() == [0]


def test_indexing_and_concat_keep_working_with_distinct_names():
    a = Detections([[0, 0, 1, 1]], [0.5], [0], ("car",))
    b = Detections([[0, 0, 2, 2]], [0.7], [0], ("car",))
    c = Detections.concat([a, b])  # the union of names has 'car' once
    assert c.class_names == ("car",) and c.class_id.tolist() == [0, 0]
    assert len(c[c.confidence > 0.6]) == 1
