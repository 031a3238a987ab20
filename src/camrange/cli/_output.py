"""Shared output helpers for the CLI: JSON documents and rich tables (paths: :mod:`camrange.outputs`)."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import typer

__all__ = ["dump_json", "echo_json", "to_jsonable"]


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
