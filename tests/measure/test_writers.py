"""The row writers: strict JSON Lines and CSV, one row per object, key order fixed."""

from __future__ import annotations

import io
import json
import math

import numpy as np

from camrange.cli._output import to_jsonable
from camrange.measure.writers import FRAME_KEYS, OBJECT_KEYS, RowWriter

FRAME = {"frame": 3, "time_s": math.nan, "source": "NaN.png"}  # a file name that spells NaN
OBJECTS = [
    {
        "track_id": None,
        "class_name": "car",
        "confidence": np.float32(0.5),
        "xyxy": [1.0, 2.0, math.inf, 4.0],
        "distance_m": 7.25,
        "sigma_m": math.inf,
        "status": "ok",
        "in_range": True,
    },
    {
        "track_id": 2,
        "class_name": "person",
        "xyxy": (0.0, 1.0, 2.0, 3.0),
        "distance_m": np.float64(-math.inf),
    },
]


def test_to_jsonable_turns_non_finite_floats_and_numpy_into_json_values():
    value = {"a": math.nan, "b": [1.5, -math.inf, np.int64(3)], "c": (np.float32(0.25),), 4: np.array([1, 2])}
    assert to_jsonable(value) == {"a": None, "b": [1.5, None, 3], "c": [0.25], "4": [1, 2]}
    assert [to_jsonable(v) for v in (True, 0, "x", None, np.bool_(False))] == [True, 0, "x", None, False]


def test_jsonl_rows_are_strict_json_in_key_order():
    stream = io.StringIO()
    writer = RowWriter(stream, "jsonl")
    writer.write_frame(FRAME, OBJECTS)
    writer.write_frame({"frame": 4, "time_s": 0.1, "source": "b.png"}, [])  # no objects: nothing written
    lines = stream.getvalue().splitlines()
    assert writer.rows_written == 2 and len(lines) == 2
    first, second = (json.loads(line) for line in lines)
    assert list(first) == [*FRAME_KEYS, *OBJECT_KEYS]
    assert first["time_s"] is None and first["source"] == "NaN.png"
    assert first["xyxy"] == [1.0, 2.0, None, 4.0] and first["sigma_m"] is None
    assert first["confidence"] == 0.5 and first["distance_size_m"] is None and first["in_range"] is True
    assert second["track_id"] == 2 and second["xyxy"] == [0.0, 1.0, 2.0, 3.0]
    assert second["distance_m"] is None
    assert "NaN," not in stream.getvalue() and "Infinity" not in stream.getvalue()


def test_csv_rows_flatten_the_box_and_leave_missing_values_empty():
    stream = io.StringIO()
    writer = RowWriter(stream, "csv")
    writer.write_frame(FRAME, OBJECTS)
    header, first, second = stream.getvalue().splitlines()
    names = header.split(",")
    assert names[: len(FRAME_KEYS)] == list(FRAME_KEYS)
    assert names[names.index("confidence") + 1 : names.index("confidence") + 5] == ["x1", "y1", "x2", "y2"]
    row = dict(zip(names, first.split(","), strict=True))
    assert row["time_s"] == "" and row["x2"] == "" and row["distance_m"] == "7.25"
    assert dict(zip(names, second.split(","), strict=True))["track_id"] == "2"
