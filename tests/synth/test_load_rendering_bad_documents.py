"""``load_rendering`` on frame documents of the right format but a missing key or a number of 5000 digits.

Each was a ``KeyError``, ``TypeError`` or Python's ``ValueError`` advising
``sys.set_int_max_str_digits``; now one :class:`CamrangeError` naming the
document and the key (``no 'files'``, ``no 'objects[0].size_m'``).
"""

from __future__ import annotations

import json

import pytest

from camrange.errors import CamrangeError
from camrange.synth import render
from camrange.synth.generate import SYNTH_CAMERAS, random_street
from camrange.synth.io import load_rendering, save_rendering

BAD = "malformed camrange-synth/1 document"


@pytest.fixture
def frame(tmp_path):
    """A saved 128x128 street frame of two objects, and its document."""
    cam = SYNTH_CAMERAS["paper"].scaled(128, 128)
    path = save_rendering(render(random_street(cam, seed=3, objects=2), cam, seed=3), tmp_path, "s")
    return path, json.loads(path.read_text())


def _drop(doc, *keys):
    """*doc* without the key at the path *keys* (``"files", "image"``)."""
    doc = json.loads(json.dumps(doc))
    inner = doc
    for key in keys[:-1]:
        inner = inner[key]
    del inner[keys[-1]]
    return doc


@pytest.mark.parametrize("key", ["files", "camera", "position_m", "seed", "scene", "objects"])
def test_a_missing_top_level_key_is_named(frame, key):
    path, doc = frame
    path.write_text(json.dumps(_drop(doc, key)))
    with pytest.raises(CamrangeError) as info:  # was KeyError: 'files'
        load_rendering(path)
    assert str(info.value) == f"{path}: {BAD}: no {key!r}"


@pytest.mark.parametrize(
    ("keys", "named"),
    [
        (("files", "image"), "no file name 'files.image'"),
        (("files", "range_m"), "no file name 'files.range_m'"),
        (("objects", 1, "size_m"), "no 'objects[1].size_m'"),
        (("objects", 0, "visible_px"), "no 'objects[0].visible_px'"),  # was ObjectTruth's TypeError
    ],
)
def test_a_missing_inner_key_is_named(frame, keys, named):
    path, doc = frame
    path.write_text(json.dumps(_drop(doc, *keys)))
    with pytest.raises(CamrangeError) as info:
        load_rendering(path)
    assert str(info.value) == f"{path}: {BAD}: {named}"


@pytest.mark.parametrize(
    ("edit", "words"),
    [
        (lambda d: d.update(files="s.png"), "'files' must be an object"),  # was TypeError
        (lambda d: d.update(objects={}), "'objects' must be a list"),
        (lambda d: d["objects"].__setitem__(0, 7), "'objects[0]' must be an object"),
        (lambda d: d["objects"][0].update(size_m=5), "objects[0]:"),
        (lambda d: d.update(position_m=[1.0]), "'position_m' must be [x, y] in metres"),  # was IndexError
        (lambda d: d.update(seed=None), "'seed' must be a whole number"),
        (lambda d: d.update(scene=[]), "'scene' must be an object"),  # was AttributeError
    ],
)
def test_a_malformed_value_is_one_error_naming_the_document(frame, edit, words):
    path, doc = frame
    edit(doc)
    path.write_text(json.dumps(doc))
    with pytest.raises(CamrangeError) as info:
        load_rendering(path)
    assert str(info.value).startswith(f"{path}: {BAD}: ") and words in str(info.value)


def test_a_scene_error_names_the_document(frame):
    path, doc = frame
    doc["scene"] = {"kind": "street"}
    path.write_text(json.dumps(doc))
    with pytest.raises(
        CamrangeError, match=r"s\.json: invalid synthetic scene description: 'ground_texture'"
    ):
        load_rendering(path)


def test_a_range_file_that_is_not_npy_is_one_error(frame):
    path, doc = frame
    doc["files"]["range_m"] = doc["files"]["image"]  # a PNG: numpy took it for a pickle
    path.write_text(json.dumps(doc))
    with pytest.raises(CamrangeError, match=r"cannot read .*s\.png: not a NumPy \.npy array of ranges$"):
        load_rendering(path)


def test_an_unknown_object_key_is_ignored(frame):
    path, doc = frame
    plain = load_rendering(path)
    doc["objects"][0]["note"] = "added by hand"
    path.write_text(json.dumps(doc))
    assert load_rendering(path).objects == plain.objects


# said as tables say a cell (shown_cell): it was 'a number of 5001 digits', '... 400 digits'
@pytest.mark.parametrize(
    ("digits", "shown"),
    [
        ("1" + "0" * 5000, "'1000000000000000'... (5001 characters)"),
        ("9" * 400, "'9999999999999999'... (400 characters)"),
    ],
)
def test_a_number_of_thousands_of_digits_names_its_field(frame, digits, shown):
    path, doc = frame
    text = json.dumps(doc).replace('"seed": 3', f'"seed": {digits}', 1)
    assert digits in text
    path.write_text(text)
    with pytest.raises(CamrangeError) as info:  # 5000 digits: Python's set_int_max_str_digits advice
        load_rendering(path)
    assert str(info.value) == f"{path}: seed is out of range, got {shown}"


def test_an_image_file_that_gives_none_says_why_as_svf_does(frame):
    """It was ``cannot read image F``, without the reason the other readers give."""
    path, doc = frame
    labels = path.parent / doc["files"]["labels"]
    labels.write_bytes(labels.read_bytes()[:40])  # a PNG cut short
    cut = r"cannot read image .*s\.labels\.png: not a decodable image \(a PNG"
    with pytest.raises(CamrangeError, match=cut):
        load_rendering(path)
    labels.unlink()
    with pytest.raises(CamrangeError, match=r"cannot read image .*s\.labels\.png: no such file$"):
        load_rendering(path)
