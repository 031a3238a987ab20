"""Shared output helpers for the CLI: JSON documents, rich tables, output folders."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import typer

from camrange.errors import CamrangeError

__all__ = ["check_out_folder", "check_outputs_spare_inputs", "dump_json", "echo_json", "to_jsonable"]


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


def check_out_folder(flag: str, path: Path) -> None:
    """Refuse an output folder that is an existing file (or lies under one), before any work.

    Parameters
    ----------
    flag : str
        The option that named it (``--out``, ``--report``), for the message.
    path : Path
        The folder; it need not exist yet.

    Raises
    ------
    CamrangeError
        ``--out x: exists and is not a folder``, or ``--out a/b: a exists and is not a folder``.
    """
    for p in (path, *path.parents):
        if p.exists():
            if not p.is_dir():
                what = "" if p == path else f" {p}"
                raise CamrangeError(f"{flag} {path}:{what} exists and is not a folder")
            return


def check_outputs_spare_inputs(outputs: Mapping[str, Path | None], inputs: Sequence[Path | None]) -> None:
    """Refuse an output that would overwrite an input, or two outputs that are one file.

    Parameters
    ----------
    outputs : mapping of str to Path or None
        Each output's option (``-o``, ``--picture``) and its path; None when not asked.
    inputs : sequence of Path or None
        The files the command reads.

    Raises
    ------
    CamrangeError
        ``--picture p.png: is the input p.png; writing there would destroy it``, or
        ``--valid-out o.png: is also -o``.
    """
    seen: dict[Path, str] = {}
    sources = [p for p in inputs if p is not None]
    for option, path in outputs.items():
        if path is None:
            continue
        for source in sources:
            if _same_file(path, source):
                raise CamrangeError(f"{option} {path}: is the input {source}; writing there would destroy it")
        key = path.resolve()
        if key in seen:
            raise CamrangeError(f"{option} {path}: is also {seen[key]}; give each output its own file")
        seen[key] = option


def _same_file(a: Path, b: Path) -> bool:
    if a.resolve() == b.resolve():
        return True
    try:
        return a.exists() and b.exists() and a.samefile(b)
    except OSError:
        return False
