"""Shared output helpers for the CLI: JSON documents, a batch's end line (paths: :mod:`camrange.outputs`)."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import typer

__all__ = ["batch_end", "dump_json", "echo_json", "print_tables", "to_jsonable"]


def print_tables(*tables: Any, console: Any = None) -> Any:
    """Print rich tables on stdout, each whole in a pipe or a file; return the console used.

    In a terminal they fit it, as rich does. With no terminal to fit (and no
    ``COLUMNS``) they keep their own width: at rich's default 80 columns
    ``measure``'s ``distance_m`` read ``distance…`` and the demo's headers
    wrapped (``positi… m``). A ``COLUMNS`` that rich ignores (empty, not
    digits) is no width asked for. *console*, if given, is the one printed on
    (``rich.console.Console``; stdout otherwise).
    """
    import os

    from rich.console import Console

    console = Console() if console is None else console
    columns = os.environ.get("COLUMNS")  # a width asked for, as rich reads it: digits only
    if not console.is_terminal and not (columns is not None and columns.isdigit()):
        widest = max(t.__rich_measure__(console, console.options).maximum for t in tables)
        console = Console(width=max(80, widest), file=console.file)
    for table in tables:
        console.print(table)
    return console


def to_jsonable(obj: Any) -> Any:
    """Convert numpy scalars/arrays, paths and non-finite floats to JSON values.

    Non-finite floats become ``null`` so that every document is strict JSON.
    """
    cls = obj.__class__  # the plain types first: rows of measure runs are mostly floats
    if cls is float:
        return obj if math.isfinite(obj) else None
    if cls in _PLAIN:
        return obj
    if cls is dict or isinstance(obj, Mapping):  # dict first: the ABC check is slow
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return to_jsonable(obj.item())
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, Path):
        return str(obj)
    return obj


_PLAIN = frozenset({str, int, bool, type(None)})


def dump_json(obj: Any, indent: int | None = 2) -> str:
    """Serialise *obj* as strict JSON (see :func:`to_jsonable`)."""
    return json.dumps(to_jsonable(obj), indent=indent, allow_nan=False)


def echo_json(obj: Any) -> None:
    """Print *obj* as one JSON document on stdout."""
    typer.echo(dump_json(obj))


def batch_end(done: int, failed: int, noun: str, verb: str) -> int:
    """End a batch: its one summary line on stderr when items failed, and its exit code.

    The one form of every command's batch (``measure`` of a folder, a video or
    a camera, ``svf`` of a folder, ``calibrate chessboard`` of its photos),
    after the ``camrange: skipped ITEM: REASON`` line of each failed item:
    ``camrange: 3 image(s) measured, 1 failed``. The failed count is of those
    lines, which are not always one item each (``v.avi#4: frames 4 to 6 could
    not be decoded``, ``camera:0#6: the camera stopped sending frames``): no
    total is claimed. A batch where nothing failed says nothing more (its
    results are its output).

    Parameters
    ----------
    done : int
        Items of the batch that went through.
    failed : int
        Failures reported (each on its ``skipped`` line).
    noun, verb : str
        What an item is and what was done to it (``"image"``, ``"measured"``).

    Returns
    -------
    int
        1 when something failed, else 0: the batch's exit code.

    Examples
    --------
    >>> batch_end(3, 1, "image", "measured")  # stderr: camrange: 3 image(s) measured, 1 failed
    1
    >>> batch_end(4, 0, "frame", "measured")  # stderr: nothing
    0
    """
    if failed:
        typer.echo(f"camrange: {done} {noun}(s) {verb}, {failed} failed", err=True)
    return 1 if failed else 0
