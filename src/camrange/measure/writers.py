"""Incremental result writers: JSON Lines and CSV, one row per object, flushed per frame.

A crash or Ctrl-C loses at most the frame in flight: every frame's rows are
written and flushed before the next frame is processed. The keys are the
same in both formats and in the Python API (see :data:`OBJECT_KEYS`).
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import IO, Any

from camrange.cli._output import to_jsonable

__all__ = ["FRAME_KEYS", "OBJECT_KEYS", "FanoutWriter", "RowWriter", "open_writer"]

#: Per-frame keys repeated on every object row: the frame, and the camera pose its
#: distances used (the camera file's, or fitted with ``--selfcal``).
FRAME_KEYS: tuple[str, ...] = ("frame", "time_s", "source", "pitch_deg", "roll_deg", "camera_height_m")

#: Per-object keys, in output order (``xyxy`` is a list in JSON, four columns x1..y2 in CSV).
OBJECT_KEYS: tuple[str, ...] = (
    "track_id",
    "class_name",
    "confidence",
    "xyxy",
    "distance_m",
    "distance_position_m",
    "distance_size_m",
    "sigma_m",
    "sigma_position_m",
    "sigma_size_m",
    "bearing_deg",
    "forward_m",
    "lateral_m",
    "status",
    "in_range",
    "distance_smoothed_m",
    "closing_speed_m_s",
    "time_to_contact_s",
)


class RowWriter:
    """Write object rows to a JSON Lines or CSV stream, flushing per frame."""

    def __init__(self, stream: IO[str], fmt: str, *, close: bool = False) -> None:
        if fmt not in ("jsonl", "csv"):
            raise ValueError(f"fmt must be 'jsonl' or 'csv', got {fmt!r}")
        self.stream = stream
        self.fmt = fmt
        self._close = close
        self._csv: Any = None
        self.rows_written = 0

    def write_frame(self, frame: Mapping[str, Any], objects: Sequence[Mapping[str, Any]]) -> None:
        """Write one frame's object rows (a frame with no objects writes nothing) and flush."""
        head = {k: frame.get(k) for k in FRAME_KEYS}
        if self.fmt == "jsonl":
            head = to_jsonable(head)
            lines = [
                json.dumps(head | to_jsonable({k: obj.get(k) for k in OBJECT_KEYS}), allow_nan=False)
                for obj in objects
            ]
            if lines:
                self.stream.write("\n".join(lines) + "\n")
        else:
            for obj in objects:
                self._write_csv(head | {k: obj.get(k) for k in OBJECT_KEYS})
        self.rows_written += len(objects)
        self.stream.flush()

    def _write_csv(self, row: dict[str, Any]) -> None:
        xyxy = row.pop("xyxy") or [math.nan] * 4
        flat = {**row, "x1": xyxy[0], "y1": xyxy[1], "x2": xyxy[2], "y2": xyxy[3]}
        if self._csv is None:
            names = [*FRAME_KEYS, *(k for k in OBJECT_KEYS if k != "xyxy")]
            names[names.index("confidence") + 1 : names.index("confidence") + 1] = ["x1", "y1", "x2", "y2"]
            self._csv = csv.DictWriter(self.stream, fieldnames=names, lineterminator="\n")
            self._csv.writeheader()
        values = to_jsonable(flat)
        self._csv.writerow({k: ("" if v is None else v) for k, v in values.items()})

    def close(self) -> None:
        """Flush, and close the stream if this writer opened it."""
        self.stream.flush()
        if self._close:
            self.stream.close()


def open_writer(path: str | Path, fmt: str | None = None) -> RowWriter:
    """Open *path* for writing rows; the format follows the suffix (``.csv`` or JSON Lines)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fmt = fmt or ("csv" if path.suffix.lower() == ".csv" else "jsonl")
    return RowWriter(path.open("w", encoding="utf-8", newline=""), fmt, close=True)


class FanoutWriter:
    """Send each frame's rows to several writers, optionally keeping them in memory too.

    Parameters
    ----------
    writers : sequence of RowWriter
    collect : bool
        Keep ``{frame keys, object keys}`` dicts in :attr:`rows` (single-image runs).
    """

    def __init__(self, writers: Sequence[RowWriter], collect: bool = False) -> None:
        self.writers = list(writers)
        self.collect = collect
        self.rows: list[dict[str, Any]] = []

    def write_frame(self, frame: Mapping[str, Any], objects: Sequence[Mapping[str, Any]]) -> None:
        """Write one frame's rows everywhere."""
        for writer in self.writers:
            writer.write_frame(frame, objects)
        if self.collect:
            self.rows.extend({**frame, **obj} for obj in objects)

    def close(self) -> None:
        """Close every writer."""
        for writer in self.writers:
            writer.close()
