"""loads_json's fast path (json reads the floats) never hides a float beyond a float's range.

A document that may hold one (an ``e000`` or 200 digits in its shape, strings
included: a COCO RLE ``counts`` string such as ``"n[e123Ob"`` holds one) is read
the slow way, where each float is checked: these are refused wherever they are,
after such strings too.
"""

from __future__ import annotations

import json

import pytest

from camrange.errors import CamrangeError
from camrange.textfiles import _may_hold_beyond_float, loads_json


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('{"c": "n[e123Ob", "a": 1e-400}', "f.json: a is too small to be told from 0, got 1e-400"),
        ('{"c": "a\\" 1e999 ]\\"", "a": [1e999]}', "f.json: a[0] is out of range, got 1e999"),
        ('{"c": "x\\\\", "a": -1E+999}', "f.json: a is out of range, got -1E+999"),  # \\" ends the string
        (
            '{"c": "e000 ", "a":\n  0.' + "0" * 400 + "1}",
            "f.json: a is too small to be told from 0, got "
            "'0.00000000000000'...'0000000000000001' (403 characters)",
        ),
        ("[1e400]", "f.json: [0] is out of range, got 1e400"),
    ],
)
def test_a_long_number_after_such_strings_is_still_refused(text, message):
    assert _may_hold_beyond_float(text)
    with pytest.raises(CamrangeError) as info:
        loads_json(text, "f.json")
    assert str(info.value) == message


def test_many_strings_holding_the_shape_fall_back_to_the_slow_path_which_is_right():
    """Strings holding the shape take the slow path, which reads every float right."""
    text = json.dumps({"c": ["[e000]"] * 30_000, "a": 2.5})
    assert _may_hold_beyond_float(text)
    assert loads_json(text, "f.json")["a"] == 2.5
