"""The measure pipeline: frame sources, the per-frame core, incremental writers."""

from camrange.measure.latest import LatestFrame
from camrange.measure.run import (
    FrameResult,
    MeasureOptions,
    MeasureSummary,
    camera_for_frame,
    measure_frame,
    measure_source,
)
from camrange.measure.sources import Frame, FrameSource, open_source, read_image, redact_url
from camrange.measure.writers import OBJECT_KEYS, FanoutWriter, RowWriter, open_writer

__all__ = [
    "OBJECT_KEYS",
    "FanoutWriter",
    "Frame",
    "FrameResult",
    "FrameSource",
    "LatestFrame",
    "MeasureOptions",
    "MeasureSummary",
    "RowWriter",
    "camera_for_frame",
    "measure_frame",
    "measure_source",
    "open_source",
    "open_writer",
    "read_image",
    "redact_url",
]
