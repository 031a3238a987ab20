"""Evaluation report: per-object CSV, a Markdown table and two figures.

* ``objects.csv`` - one row per object (frame, class, truncation, occlusion,
  true distance, each method's estimate and status), written frame by frame
  (:class:`ObjectsCsv`: a frame's rows in one write, whole lines even when the
  disk fills);
* ``report.md`` - the metrics of each method overall, per range bin, on the
  clearly visible subset and per class;
* ``error_vs_distance.png`` - signed relative error against the true
  distance per method (the view of the nfd paper's Figure 7, which plots the
  error of a one-pixel shift against distance);
* ``estimate_vs_truth.png`` - estimate against truth per method, with the
  identity line.

The figures need matplotlib (extra ``plot``), imported only here, with the
Agg backend. ``report.md`` and the figures are each written whole or not at
all (:func:`camrange.outputs.write_file`); a file the system refuses (a full
disk) is named: ``rep/objects.csv: No space left on device``.
"""

from __future__ import annotations

import contextlib
import csv
import io
import math
from collections.abc import Mapping
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np

from camrange.errors import require
from camrange.evaluate.frames import EVAL_METHODS, FrameResult, ObjectSet
from camrange.outputs import write_file, writing

__all__ = ["OBJECT_COLUMNS", "ObjectsCsv", "markdown_report", "object_rows", "plot_report", "write_report"]

#: Relative errors beyond this (%) are drawn at the edge of the error plot.
ERROR_CLIP_PCT = 150.0

#: Header of ``objects.csv``.
OBJECT_COLUMNS: tuple[str, ...] = (
    "frame",
    "class_name",
    "truncation",
    "occlusion",
    "visible",
    "box_height_px",
    "pitch_deg",
    "truth_m",
    *(f"distance_{m}_m" for m in EVAL_METHODS),
    *(f"status_{m}" for m in EVAL_METHODS),
)


def _cell(value: float) -> str:
    return "" if not math.isfinite(value) else f"{value:.4f}"


def object_rows(result: FrameResult) -> list[list[str]]:
    """Rows of ``objects.csv`` for one frame (columns :data:`OBJECT_COLUMNS`; empty = no estimate)."""
    rows = []
    for i in range(len(result)):
        rows.append(
            [
                result.frame,
                str(result.class_name[i]),
                f"{result.truncation[i]:g}",
                str(int(result.occlusion[i])),
                str(int(bool(result.visible[i]))),
                _cell(float(result.box_height_px[i])),
                _cell(result.pitch_deg),
                _cell(float(result.truth_m[i])),
                *(_cell(float(result.estimate_m[m][i])) for m in EVAL_METHODS),
                *(str(result.status[m][i]) for m in EVAL_METHODS),
            ]
        )
    return rows


class ObjectsCsv:
    """``objects.csv`` written frame by frame: each frame's rows in one write, on disk before the next.

    The header is written on opening. A frame's rows go to the file in one
    unbuffered write, so a process killed between frames leaves whole lines;
    a write the system refuses part way (a full disk) is cut back to the end
    of the frame before, and raised naming the file.

    Parameters
    ----------
    path : Path
        The file to write (replaced if it exists).

    Raises
    ------
    OSError
        Naming *path*: ``rep/objects.csv: No space left on device``.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d, ObjectsCsv(Path(d) / "objects.csv") as table:
    ...     table.path.read_text().startswith("frame,class_name,")
    True
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        self._file = path.open("wb", buffering=0)  # no buffer: what write returns is in the file
        self._end = 0  # the end of the last whole frame
        try:
            self._write([list(OBJECT_COLUMNS)])
        except BaseException:
            self._file.close()
            raise

    def write_frame(self, result: FrameResult) -> None:
        """Append the rows of one frame (:func:`object_rows`)."""
        self._write(object_rows(result))

    def _write(self, rows: list[list[str]]) -> None:
        text = io.StringIO(newline="")
        csv.writer(text).writerows(rows)
        data = memoryview(text.getvalue().encode("utf-8"))
        try:
            with writing(self.path):
                done = 0
                while done < len(data):  # one write but where the system takes part of it
                    done += self._file.write(data[done:]) or 0
        except BaseException:  # a full disk, or Ctrl-C between two parts: whole lines only
            with contextlib.suppress(OSError):
                self._file.truncate(self._end)
            raise
        self._end += len(data)

    def close(self) -> None:
        """Close the file."""
        self._file.close()

    def __enter__(self) -> ObjectsCsv:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, value: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()


def _f(value: Any, digits: int = 3) -> str:
    return "-" if value is None or not math.isfinite(float(value)) else f"{float(value):.{digits}f}"


def _metric_row(label: str, m: Mapping[str, Any]) -> str:
    return (
        f"| {label} | {m['n_detected']}/{m['n_objects']} | {_f(m['abs_rel'])} | {_f(m['sq_rel_m'])} | "
        f"{_f(m['rmse_m'])} | {_f(m['rmse_log'])} | "
        f"{_f(m['delta1'])} | {_f(m['delta2'])} | {_f(m['delta3'])} |"
    )


_HEADER = (
    "| | detected/objects | AbsRel | SqRel (m) | RMSE (m) | RMSE log | δ<1.25 | δ<1.25² | δ<1.25³ |\n"
    "|---|---|---|---|---|---|---|---|---|"
)


def markdown_report(doc: Mapping[str, Any]) -> str:
    """The Markdown text of ``report.md`` from an ``eval kitti|synth`` JSON document."""
    if doc.get("dataset") == "synth":
        setup = (
            f"{doc['n']} objects in {doc['n_frames']} synthetic frames of "
            f"{', '.join(str(d) for d in doc['dirs'])}; boxes of the visible pixels as detections; "
            f"true distance to the {doc['target']} point of the footprint; each frame's own camera "
            f"(self-calibration: {doc['selfcal']})"
        )
    else:
        setup = (
            f"{doc['n']} objects in {doc['n_frames']} frames of {', '.join(str(d) for d in doc['dirs'])}; "
            f"labelled 2D boxes as detections; true distance to the {doc['target']} point of the "
            f"footprint from camera 2; camera height {doc['camera_height_m']:g} m, pitch "
            f"{doc['pitch_deg']:g} deg (self-calibration: {doc['selfcal']}); uncertainty {doc['uncertainty']}"
        )
    lines = [
        f"# camrange distance evaluation ({doc.get('dataset', 'kitti')})",
        "",
        f"{setup}; position model `{doc['position_model']}`, point of interest `{doc['poi']}`.",
        "",
    ]
    subset = str(doc["visible"].get("subset", "clearly visible"))
    for title, part in (("All objects", doc), (subset[:1].upper() + subset[1:], doc["visible"])):
        lines += [f"## {title}", "", _HEADER]
        for name, m in part["methods"].items():
            lines.append(_metric_row(f"**{name}**", m))
            for label, b in m["bins"].items():
                if b["n_objects"]:
                    lines.append(_metric_row(f"{name} {label} m", b))
        lines.append("")
    lines += [f"## Per class ({doc['method']})", "", _HEADER]
    for name, m in doc["classes"].items():
        lines.append(_metric_row(name, m))
    if doc.get("skipped"):
        lines += ["", "## Skipped frames", ""]
        lines += [f"- `{s['frame']}`: {s['reason']}" for s in doc["skipped"]]
    return "\n".join(lines) + "\n"


def plot_report(directory: Path, objects: ObjectSet) -> dict[str, Path]:
    """Write the two figures into *directory*; returns their paths by name.

    Raises
    ------
    OptionalDependencyError
        matplotlib is not installed (``pip install 'camrange[plot]'``).
    """
    matplotlib = require("matplotlib", "plot", "evaluation report")
    matplotlib.use("Agg")
    plt = require("matplotlib.pyplot", "plot", "evaluation report")
    colours = {"position": "tab:blue", "size": "tab:orange", "fused": "tab:green"}
    t = objects.truth_m
    out: dict[str, Path] = {}

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for m in EVAL_METHODS:
        e = objects.estimate_m[m]
        ok = np.isfinite(e)
        rel = 100 * (e[ok] - t[ok]) / t[ok]
        inside = np.abs(rel) <= ERROR_CLIP_PCT
        ax.scatter(t[ok][inside], rel[inside], s=12, alpha=0.6, color=colours[m], label=m)
        ax.scatter(
            t[ok][~inside],
            np.clip(rel[~inside], -ERROR_CLIP_PCT, ERROR_CLIP_PCT),
            s=24,
            marker="^",
            color=colours[m],
        )
    ax.axhline(0.0, color="0.3", lw=0.8)
    ax.set_ylim(-ERROR_CLIP_PCT * 1.05, ERROR_CLIP_PCT * 1.05)
    ax.set_xlabel("true distance (m)")
    ax.set_ylabel("relative error (estimate - truth) / truth (%)")
    ax.set_title(f"Distance error vs true distance (triangles: beyond +-{ERROR_CLIP_PCT:g} %)")
    ax.legend()
    ax.grid(alpha=0.3)
    out["error_vs_distance"] = directory / "error_vs_distance.png"
    _save_figure(fig, out["error_vs_distance"])
    plt.close(fig)

    fig, axes = plt.subplots(1, len(EVAL_METHODS), figsize=(12, 4.2), sharex=True, sharey=True)
    top = 1.3 * float(np.nanmax(t, initial=1.0))
    for ax, m in zip(np.atleast_1d(axes), EVAL_METHODS, strict=True):
        e = objects.estimate_m[m]
        ok = np.isfinite(e)
        inside = ok & (e <= top)
        ax.scatter(t[inside], e[inside], s=12, alpha=0.6, color=colours[m])
        beyond = ok & ~inside
        ax.scatter(t[beyond], np.full(int(beyond.sum()), top), s=24, marker="^", color=colours[m])
        ax.plot([0, top], [0, top], color="0.3", lw=0.8)
        ax.set_title(f"{m} (triangles: > {top:.0f} m)")
        ax.set_xlabel("true distance (m)")
        ax.set_xlim(0, top)
        ax.set_ylim(0, top * 1.03)
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].set_ylabel("estimated distance (m)")
    out["estimate_vs_truth"] = directory / "estimate_vs_truth.png"
    _save_figure(fig, out["estimate_vs_truth"])
    plt.close(fig)
    return out


def _save_figure(fig: Any, path: Path) -> None:
    """Save a matplotlib figure as the PNG *path*, whole or not at all, an ``OSError`` naming it."""
    data = io.BytesIO()
    fig.savefig(data, format="png", dpi=120, bbox_inches="tight")
    write_file(path, data.getvalue())


def write_report(directory: str | Path, objects: ObjectSet, doc: Mapping[str, Any]) -> dict[str, Path]:
    """Write ``report.md`` and the figures (``objects.csv`` is written by the caller as it goes).

    Returns
    -------
    dict of str to Path
        ``markdown``, ``objects``, ``error_vs_distance``, ``estimate_vs_truth``.
    """
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    md = directory / "report.md"
    write_file(md, markdown_report(doc).encode("utf-8"))
    return {"markdown": md, "objects": directory / "objects.csv", **plot_report(directory, objects)}
