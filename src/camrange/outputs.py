"""Output paths checked before any work: a folder that is a file, a file that is a folder, an input.

Every command that writes checks its outputs first, so that a mistyped path
is one line before the computation rather than a traceback, or a destroyed
input, after it. The CLI and the library (the Darknet converter) share these.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

from camrange.errors import CamrangeError

__all__ = ["check_out_file", "check_out_folder", "check_outputs_spare_inputs", "same_file"]


def check_out_file(option: str, path: Path, what: str, example: str) -> None:
    """Refuse an output file that is an existing folder, or lies under an existing file.

    Parameters
    ----------
    option : str
        The option (or argument name) that gave *path*, for the message.
    path : Path
        The file to write; it need not exist yet.
    what : str
        What is written (``"camera file"``), for the message.
    example : str
        A file name to suggest inside a folder given by mistake (``"camera.json"``).

    Raises
    ------
    CamrangeError
        ``--out DIR: is a folder; give the camera file to write (e.g. DIR/camera.json)``,
        or ``--out F/x.json: F exists and is not a folder``.
    """
    if path.is_dir():
        raise CamrangeError(f"{option} {path}: is a folder; give the {what} to write (e.g. {path / example})")
    folder = next((p for p in path.parents if p.exists()), None)
    if folder is not None and not folder.is_dir():
        raise CamrangeError(f"{option} {path}: {folder} exists and is not a folder")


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
            if same_file(path, source):
                raise CamrangeError(f"{option} {path}: is the input {source}; writing there would destroy it")
        key = path.resolve()
        if key in seen:
            raise CamrangeError(f"{option} {path}: is also {seen[key]}; give each output its own file")
        seen[key] = option


def same_file(a: Path, b: Path) -> bool:
    """Whether *a* and *b* name one file (the same path, or links to one that exists)."""
    if a.resolve() == b.resolve():
        return True
    try:
        return a.exists() and b.exists() and a.samefile(b)
    except OSError:
        return False
