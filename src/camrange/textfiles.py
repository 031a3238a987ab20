"""Text files given by a user, read with one clear error naming the file.

Camera files, KITTI calibrations, label files, layout annotations and tables
are all small UTF-8 text files. A missing or unreadable file, a binary one (an
image given for a camera file) or one in another encoding (UTF-16 from a
spreadsheet) each become one :class:`~camrange.errors.CamrangeError` naming
the file. A UTF-8 byte-order mark, which Windows editors and spreadsheets
write, is accepted everywhere.

JSON documents (:func:`loads_json`): an integer beyond a float's range (a
field of thousands of digits) is refused naming its field, instead of
Python's refusal of the whole document (``ValueError``, advising
``sys.set_int_max_str_digits``) or an ``OverflowError`` where it is used.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from camrange.errors import CamrangeError

__all__ = ["LongInteger", "json_integer", "loads_json", "os_reason", "read_text", "shown_key"]


def read_text(path: Path, what: str | None = None) -> str:
    """The UTF-8 text of *path* (a byte-order mark dropped), or a :class:`CamrangeError` naming it.

    Parameters
    ----------
    path : Path
        The file.
    what : str, optional
        What the file should be (``"camera file"``), for the message; without it
        the message names the encoding problem only.

    Raises
    ------
    CamrangeError
        ``cannot read camera file F: no such file``, ``... F: a folder, not a
        file`` (the reasons :func:`camrange.imagefiles.why_unreadable` gives an
        image), ``... F: Permission denied`` (the system's reason otherwise), or
        ``F: not a camera file (not UTF-8 text; an image or a binary file?)``.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = Path(d) / "t.csv"; _ = p.write_bytes(bytes([0xEF, 0xBB, 0xBF]) + b"a,b")
    ...     read_text(p)
    'a,b'
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = Path(d) / "t.csv"; _ = p.write_bytes(bytes([0xFF, 0xFE, 0]))
    ...     read_text(p)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    camrange.errors.CamrangeError: .../t.csv: not a UTF-8 text file (binary, or another encoding ...)
    """
    try:
        return path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        if what is None:
            message = f"{path}: not a UTF-8 text file (binary, or another encoding such as UTF-16)"
        else:
            message = f"{path}: not a {what} (not UTF-8 text; an image or a binary file?)"
        raise CamrangeError(message) from None
    except OSError as exc:
        where = f"{what} {path}" if what is not None else f"{path}"
        raise CamrangeError(f"cannot read {where}: {os_reason(exc)}") from exc


def os_reason(exc: OSError) -> str:
    """Why a text file could not be read, in camrange's words: ``no such file``, ``a folder, not a file``.

    Other errors keep the system's reason (``Permission denied``).
    """
    if isinstance(exc, FileNotFoundError):
        return "no such file"
    if isinstance(exc, IsADirectoryError):
        return "a folder, not a file"
    return exc.strerror or str(exc)


class LongInteger(float):
    """A JSON integer of more digits than a float holds: +-inf that keeps its number of ``digits``."""

    digits: int


def json_integer(text: str) -> int | float:
    """``parse_int`` of camrange's JSON readers: an integer beyond a float's range is a :class:`LongInteger`.

    Python refuses to convert more than ``sys.get_int_max_str_digits()`` digits
    (a ``ValueError`` for the whole document, naming no field), and a float
    holds none beyond ~1.8e308 (an ``OverflowError`` later): either way the
    field holding it can then be named, as out of range.

    Examples
    --------
    >>> json_integer("12"), json_integer("-" + "9" * 400).digits
    (12, 400)
    """
    try:
        value = int(text)
        float(value)
    except (ValueError, OverflowError):
        long = LongInteger("-inf" if text.startswith("-") else "inf")
        long.digits = len(text.lstrip("-"))
        return long
    return value


def _long_integer_field(doc: Any) -> tuple[str, LongInteger] | None:
    """The first :class:`LongInteger` of *doc* in document order, and where (``a.b[2]``); None if none."""
    stack: list[tuple[Any, str]] = [(doc, "")]
    while stack:  # no recursion: a document may nest nearly as deep as the parser goes
        value, field = stack.pop()
        if isinstance(value, LongInteger):
            return field, value
        if isinstance(value, dict):
            stack.extend((v, f"{field}.{k}" if field else str(k)) for k, v in reversed(value.items()))
        elif isinstance(value, list):
            stack.extend((v, f"{field}[{i}]") for i, v in reversed(list(enumerate(value))))
    return None


def shown_key(key: str) -> str:
    """A JSON key quoted for a message, shortened past 40 characters."""
    return repr(key) if len(key) <= 40 else f"{key[:32]!r}... ({len(key)} characters)"


def loads_json(text: str, where: str) -> Any:
    """Parse the JSON document *text*, refusing an integer beyond a float's range with its field named.

    Parameters
    ----------
    text : str
        The document (:func:`read_text`).
    where : str
        The file, for the message.

    Returns
    -------
    object
        As :func:`json.loads`; every integer in it fits a float.

    Raises
    ------
    CamrangeError
        ``F: annotations[0].bbox[2] is out of range, got a number of 5000 digits``
        (as the camera-file reader words it), for the first such integer; or
        ``F: 'bbox' is given more than once in one object`` for a repeated key
        (the camera-file reader refuses them too, naming the field).
    json.JSONDecodeError, RecursionError
        Not JSON, or nested deeper than Python's parser goes: left to the
        caller, which knows what the file should be.

    Examples
    --------
    >>> loads_json('{"a": [1, 2.5]}', "f.json")
    {'a': [1, 2.5]}
    >>> loads_json('{"a": [1, ' + "9" * 5000 + "]}", "f.json")
    Traceback (most recent call last):
    ...
    camrange.errors.CamrangeError: f.json: a[1] is out of range, got a number of 5000 digits
    """
    seen = False

    def parse_int(digits: str) -> int | float:
        nonlocal seen
        value = json_integer(digits)
        seen = seen or isinstance(value, LongInteger)
        return value

    def unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
        obj: dict[str, Any] = {}
        for key, value in pairs:
            if key in obj:  # json keeps the last in silence: which one is meant?
                raise CamrangeError(f"{where}: {shown_key(key)} is given more than once in one object")
            obj[key] = value
        return obj

    doc = json.loads(text, parse_int=parse_int, object_pairs_hook=unique_keys)
    found = _long_integer_field(doc) if seen else None  # None too when a repeated key dropped it
    if found is not None:
        field, value = found
        raise CamrangeError(
            f"{where}: {field or 'the document'} is out of range, got a number of {value.digits} digits"
        )
    return doc
