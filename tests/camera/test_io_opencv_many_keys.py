"""OpenCV calibrations with many keys or long lists of maps read in linear time; every repeat refused.

Before: the check for a key given twice walked every map through
``cv2.FileStorage``, whose ``getNode(key)`` and ``at(i)`` step over the keys
and items before the one they reach: 40,000 top-level keys took 3.7 s to read
(quadratic: 120,000, half a minute), a list of 20,000 maps 1.8 s; and a list of
more than 256 items was walked only if its first or last item held maps, so a
map given a key twice in its middle (``extra: [0, ..., {b: 2, b: 3}, ...]``)
was read in silence. The text now tells, in one pass, whether some map holds
a key twice (:func:`camrange.camera._opencv_text.key_census`); FileStorage,
walked only then (or for a file of at most 1,000 keys, as before), names it.

The calibration is the 640x480 pinhole of focal length 500 px of
tests/camera/test_io_opencv_and_fifo.py.
"""

from __future__ import annotations

import time

import pytest

from camrange.camera import read_opencv_yaml
from camrange.errors import CamrangeError
from tests.camera.test_io_opencv_and_fifo import _xml, _yaml

CAMERA_MATRIX_JSON = (
    '"image_width": 640, "image_height": 480, "camera_matrix": {"type_id": "opencv-matrix", "rows": 3, '
    '"cols": 3, "dt": "d", "data": [500.0, 0.0, 319.5, 0.0, 500.0, 239.5, 0.0, 0.0, 1.0]}'
)


def _many_keys(syntax: str, n: int) -> str:
    if syntax == "yml":
        return _yaml() + "".join(f"k{i}: {i}\n" for i in range(n))
    if syntax == "json":
        return "{" + "".join(f'"k{i}": {i}, ' for i in range(n)) + CAMERA_MATRIX_JSON + "}"
    keys = "".join(f"<k{i}>{i}</k{i}>" for i in range(n))
    return _xml().replace("</opencv_storage>", f"{keys}</opencv_storage>")


def _many_maps(syntax: str, n: int) -> str:
    if syntax == "yml":
        return _yaml() + "views:\n" + "".join(f"   - {{ n: {i}, m: 2 }}\n" for i in range(n))
    if syntax == "yml-block":
        return _yaml() + "views:\n" + "".join(f"   -\n      n: {i}\n      m: 2\n" for i in range(n))
    if syntax == "json":
        views = ", ".join(f'{{"n": {i}, "m": 2}}' for i in range(n))
        return f'{{"views": [{views}], {CAMERA_MATRIX_JSON}}}'
    views = "".join(f"<_><n>{i}</n><m>2</m></_>" for i in range(n))
    return _xml().replace("</opencv_storage>", f"<views>{views}</views></opencv_storage>")


def _read_in(path, seconds: float = 10.0):
    # linear: 0.3-1 s here; the quadratic walk took 30 s and more for these, so a bound of 10 s
    # tells them apart without flaking on a loaded machine (as the linear-time text tests bound it)
    start = time.perf_counter()
    model = read_opencv_yaml(path)
    elapsed = time.perf_counter() - start
    assert elapsed < seconds, f"{path.name}: {elapsed:.2f} s"
    return model


@pytest.mark.parametrize("syntax", ["yml", "json", "xml"])
def test_a_calibration_of_120000_top_level_keys_reads_in_linear_time(tmp_path, syntax):
    path = tmp_path / f"cv.{syntax}"
    path.write_text(_many_keys(syntax, 120_000))
    assert _read_in(path).fx == 500.0


@pytest.mark.parametrize("syntax", ["yml", "yml-block", "json", "xml"])
def test_a_calibration_with_a_list_of_150000_maps_reads_in_linear_time(tmp_path, syntax):
    path = tmp_path / f"cv.{syntax.removesuffix('-block')}"
    path.write_text(_many_maps(syntax, 150_000))
    assert _read_in(path).fx == 500.0


NUMBERS = ", ".join(map(str, range(500)))
KEYS_2000 = "".join(f"k{i}: {i}\n" for i in range(2000))
MAPS_2000 = "views:\n" + "".join(f"   - {{ n: {i} }}\n" for i in range(2000))


@pytest.mark.parametrize(
    ("more", "field"),
    [
        # maps only in the middle of a list of more than 256 items: read in silence before
        (f"extra: [ {NUMBERS}, {{b: 2, b: 3}}, {NUMBERS} ]\n", "extra[500].b"),
        (f"extra: [ {NUMBERS}, [ {{b: 2}}, {{b: 2, b: 3}} ], {NUMBERS} ]\n", "extra[500][1].b"),
        # in a file of more than 1,000 keys: told by its text, named by FileStorage
        (KEYS_2000 + "views: [ { n: 1 }, { n: 1, n: 2 } ]\n", "views[1].n"),
        (MAPS_2000 + "   - { n: 1, n: 2 }\n", "views[2000].n"),
        ("k1: 1\n" + "".join(f"k{i}: {i}\n" for i in range(2, 2000)) + "k1: 1\n", "k1"),
    ],
    ids=["middle", "middle-nested", "many-keys", "many-maps", "many-keys-top"],
)
def test_a_repeat_anywhere_is_refused(tmp_path, more, field):
    path = tmp_path / "cv.yml"
    path.write_text(_yaml() + more)
    with pytest.raises(CamrangeError) as info:
        read_opencv_yaml(path)
    assert str(info.value) == f"{path}: {field} is given more than once"


@pytest.mark.parametrize(
    ("text", "census"),
    [
        ("a: 1\nb: [ { n: 1 }, { n: 2 } ]\nc:\n   n: 1\n", (6, False, True)),  # maps apart
        ("l:\n   - n: 1\n     m: 2\n   - n: 1\n", (4, False, True)),  # block list items
        ("l:\n- n: 1\n- n: 1\n", (3, False, True)),  # dashes at the key's column
        ("l:\n   - n: 1\n     n: 2\n", (3, True, True)),
        ('a: 1\n"a": 2\n', (2, True, True)),  # told generously: FileStorage has the last word
        ("a: { b: [ { c: 1 }, { c: 1, c: 2 } ] }\n", (5, True, True)),
        ('{"a": [{"n": 1}, {"n": 2}], "b": {"n": 3}}', (5, False, True)),
        ('{"a": {"n": 1, "n": 2}}', (3, True, True)),
        (
            '<?xml version="1.0"?><opencv_storage><l><_><n>1</n></_><_><n>1</n></_></l></opencv_storage>',
            (6, False, True),
        ),  # "_": an item, no key
        ('<?xml version="1.0"?><opencv_storage><a>1</a><b/><a>2</a></opencv_storage>', (4, True, True)),
        ("a: [ 1, 2\nb: 3\n", (1, False, False)),  # brackets that never close: not every key
    ],
)
def test_the_census_tells_each_key_by_the_map_that_holds_it(text, census):
    from camrange.camera._opencv_text import KeyCensus, key_census

    assert key_census(text) == KeyCensus(*census)
