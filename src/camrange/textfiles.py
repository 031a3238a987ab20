"""Text files given by a user, read with one clear error naming the file.

Camera files, KITTI calibrations, label files, layout annotations and tables
are all small text files, UTF-8 as a rule. A missing or unreadable file, a
binary one (an image given for a camera file) or one in an encoding that
cannot be told from its bytes (Latin-1 or Windows-1252 from a spreadsheet)
each become one :class:`~camrange.errors.CamrangeError` naming the file, with
what to do (save it as UTF-8). A byte-order mark decides: a UTF-8 one (Windows
editors and spreadsheets write it) is dropped, and a file that starts with a
UTF-16 or UTF-32 one (what Windows PowerShell 5's ``>`` and ``Out-File``
write) is read in that encoding (:func:`decode_text`); one without its mark is
refused as such, and a stray NUL byte by its line. The file is read once,
to its end: a FIFO (``mkfifo``, bash's ``<(cat cam.json)``) is read as a
regular file is.

JSON documents (:func:`loads_json`): a key given twice in one object (json
keeps the last copy in silence) and an integer beyond a float's range (a field
of thousands of digits: Python's refusal of the whole document, ``ValueError``
advising ``sys.set_int_max_str_digits``, or an ``OverflowError`` where it is
used), a float beyond a float's range (``1e999``, which json reads as inf) and
one too small to be told from 0 (``1e-400``, which json reads as 0.0) are
refused naming the field, by its path in the document
(``annotations[3].bbox``), for every JSON input camrange reads. A number is
said as written up to 20 characters (``1e999``), else as tables say a cell
(:func:`shown_cell`: ``'1000000000000000'... (401 characters)``, with its
exponent kept in view: ``'1.00000000000000'...'e999' (26 characters)``, and a
fraction's last nonzero digit: ``'0.00000000000000'...'0000000000000001' (403
characters)``),
never as the ``inf`` or the ``0.0`` a float makes of it (:func:`written_number`).
"""

from __future__ import annotations

import codecs
import errno
import json
import math
import re
from pathlib import Path
from typing import Any, Literal

from camrange.errors import CamrangeError
from camrange.paths import is_folder

__all__ = [
    "MAX_WHOLE",
    "LongFloat",
    "LongInteger",
    "NotTextError",
    "TinyFloat",
    "decode_text",
    "field_name",
    "json_float",
    "json_integer",
    "loads_json",
    "os_reason",
    "read_text",
    "shown_cell",
    "shown_key",
    "underflows",
    "written_integer",
    "written_number",
]

#: The byte-order marks read as another encoding than UTF-8; UTF-32's first (its
#: little-endian mark begins with UTF-16's). The codecs named drop the mark.
_BYTE_ORDER_MARKS = (
    (codecs.BOM_UTF32_LE, "utf-32"),
    (codecs.BOM_UTF32_BE, "utf-32"),
    (codecs.BOM_UTF16_LE, "utf-16"),
    (codecs.BOM_UTF16_BE, "utf-16"),
)


class NotTextError(UnicodeDecodeError):
    """Bytes :func:`decode_text` refuses for what they look like; ``reason`` says it, for a message.

    ``UTF-16 without a byte-order mark? save it as UTF-8`` (ASCII between NULs),
    or ``a NUL byte at line 2: binary data?`` (UTF-8 but for a NUL); ``wide`` is
    ``"UTF-16"`` or ``"UTF-32"`` for the first (text without its mark), else None.
    """

    wide: str | None = None

    @classmethod
    def of(cls, codec: str, data: bytes, start: int, end: int, wide: str | None, reason: str) -> NotTextError:
        """The error at ``data[start:end]``; *reason* unless *wide* names the encoding it looks like."""
        said = f"{wide} without a byte-order mark? save it as UTF-8" if wide is not None else reason
        error = cls(codec, data, start, end, said)
        error.wide = wide
        return error


#: Encodings of text that, without its byte-order mark, looks like UTF-8 with NULs (its ASCII).
_WIDE = (("utf-16-le", "UTF-16"), ("utf-16-be", "UTF-16"), ("utf-32-le", "UTF-32"), ("utf-32-be", "UTF-32"))


def _wide_without_mark(data: bytes) -> str | None:
    """``"UTF-16"`` or ``"UTF-32"`` if *data*, holding NULs, is text in it without a mark; else None.

    Such text decodes to printable characters, at least half of them ASCII
    (each of whose high bytes is a NUL). UTF-8 text with a stray NUL read as
    UTF-16 is mostly CJK characters (two ASCII bytes each), so is not taken for it.
    """
    for codec, name in _WIDE:
        try:
            text = data.decode(codec)
        except UnicodeDecodeError:
            continue
        printable = all(c.isprintable() or c in "\t\n\r" for c in text)
        if printable and 2 * sum(c.isascii() for c in text) >= len(text):
            return name
    return None


def decode_text(data: bytes) -> str:
    r"""The text of a file's bytes: UTF-16 or UTF-32 after their byte-order mark, UTF-8 otherwise.

    A byte-order mark is unambiguous, and dropped; without one the bytes must
    be UTF-8 (an encoding without a mark, Windows-1252 or UTF-16 without one,
    cannot be told from its bytes with certainty). A NUL character is no text:
    UTF-16 without its mark (its ASCII is valid UTF-8 between NULs) is refused
    as such, other NULs by the line of the first (a binary file, or a stray NUL).

    Raises
    ------
    NotTextError
        A :class:`UnicodeDecodeError`: a NUL (by its line), or what looks like
        UTF-16 or UTF-32 without its mark.
    UnicodeDecodeError
        Other bytes that are not text in the encoding (Windows-1252, binary).

    Examples
    --------
    >>> decode_text("u,v".encode("utf-16")), decode_text(codecs.BOM_UTF8 + b"u,v")
    ('u,v', 'u,v')
    >>> decode_text("u,v".encode("utf-16-le"))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    camrange.textfiles.NotTextError: ... position 1: UTF-16 without a byte-order mark? save it as UTF-8
    >>> decode_text(b"u,v\n1,2\x00\n")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    camrange.textfiles.NotTextError: ... position 7: a NUL byte at line 2: binary data?
    """
    encoding = next((name for mark, name in _BYTE_ORDER_MARKS if data.startswith(mark)), "utf-8-sig")
    codec = encoding.removesuffix("-sig")
    wide = _wide_without_mark(data) if encoding == "utf-8-sig" and b"\x00" in data else None
    try:
        text = data.decode(encoding)
    except UnicodeDecodeError as exc:
        if wide is None:
            raise
        raise NotTextError.of(codec, data, exc.start, exc.end, wide, "") from None
    if "\x00" in text:
        at = data.find(b"\x00")
        line = len((text[: text.index("\x00")] + "\x00").splitlines())  # as callers count (splitlines)
        raise NotTextError.of(codec, data, at, at + 1, wide, f"a NUL byte at line {line}: binary data?")
    return text


def read_text(path: Path, what: str | None = None) -> str:
    """The text of *path* (:func:`decode_text`), or a :class:`CamrangeError` naming it.

    Parameters
    ----------
    path : Path
        The file; read once, to its end (a FIFO too).
    what : str, optional
        What the file should be (``"camera file"``), for the message; without it
        the message names the encoding problem only.

    Raises
    ------
    CamrangeError
        ``cannot read camera file F: no such file``, ``... F: a folder, not a
        file`` (the reasons :func:`camrange.imagefiles.why_unreadable` gives an
        image), ``... F: Permission denied`` (the system's reason otherwise), or
        ``F: not a camera file (not UTF-8 text; an image or a binary file? if
        text, save it as UTF-8)``; for a :class:`NotTextError` its reason in
        the parentheses instead (``... (not UTF-8 text; a NUL byte at line 2:
        binary data?)``, ``UTF-16 without a byte-order mark? save it as UTF-8``).

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = Path(d) / "t.csv"; _ = p.write_bytes(codecs.BOM_UTF8 + b"a,b")
    ...     read_text(p)
    'a,b'
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = Path(d) / "t.csv"; _ = p.write_bytes(b"caf" + bytes([0xE9]))  # Windows-1252
    ...     read_text(p)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    camrange.errors.CamrangeError: .../t.csv: not a UTF-8 text file (binary, or another encoding: save it ...)
    """
    try:
        return decode_text(path.read_bytes())
    except UnicodeDecodeError as exc:
        known = exc.reason if isinstance(exc, NotTextError) else None  # UTF-16 without its mark, a NUL
        if what is None:
            hint = known or "binary, or another encoding: save it as UTF-8"
            message = f"{path}: not a UTF-8 text file ({hint})"
        else:
            hint = known or "an image or a binary file? if text, save it as UTF-8"
            message = f"{path}: not a {what} (not UTF-8 text; {hint})"
        raise CamrangeError(message) from None
    except OSError as exc:
        where = f"{what} {path}" if what is not None else f"{path}"
        reason = os_reason(exc)
        if isinstance(exc, PermissionError) and is_folder(path):  # opening it is refused first
            reason = os_reason(IsADirectoryError(errno.EISDIR, "", str(path)))
        raise CamrangeError(f"cannot read {where}: {reason}") from exc


def os_reason(exc: OSError) -> str:
    """Why a text file could not be read, in camrange's words: ``no such file``, ``a folder, not a file``.

    Other errors keep the system's reason (``Permission denied``).
    """
    if isinstance(exc, FileNotFoundError):
        return "no such file"
    if isinstance(exc, IsADirectoryError):
        return "a folder, not a file"
    return exc.strerror or str(exc)


#: The largest whole number camrange reads where one is counted or numbered (a flag, a KITTI
#: tracking label's frame): a signed 64-bit integer's, 2^63 - 1, what numpy's integer arrays
#: and the JSON readers of typed languages hold.
MAX_WHOLE = 2**63 - 1

#: A number written with an exponent (``1.000e999``): group 1 is the exponent.
_WITH_EXPONENT = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)([eE][+-]?[0-9]+)", re.ASCII)

#: A number with a fraction and no exponent (``0.000...0001``): group 1 ends at its last nonzero digit.
_FRACTION = re.compile(r"[+-]?[0-9]*\.([0-9]*[1-9])?0*", re.ASCII)

#: Characters of a long cell shown at its start (and, for a number's exponent, at most at its end).
_SHOWN = 16


def shown_cell(cell: str) -> str:
    """*cell* quoted for a message, shortened past 20 characters (``'1.0xx...' (3000 characters)``).

    A number whose exponent begins after the first 16 characters keeps it in
    view after them (``'1.00000000000000'...'e999' (26 characters)``): what
    makes it too large or too small is there; an exponent of more than 16
    characters is said by its last 16. A fraction without an exponent whose
    first 16 characters are zeros (and a sign, a point) keeps its last
    nonzero digit in view too, with the 15 characters before it
    (``'0.00000000000000'...'0000000000000001' (403 characters)``:
    0.000...1, not a 0), and ``...`` after it if zeros follow; up to 32
    characters these are said in one piece. Other cells (text, an integer,
    a number with its ``e`` among the first 16 characters or a nonzero digit
    there) are said by their first 16 characters and their length.

    Examples
    --------
    >>> shown_cell("abc"), shown_cell("9" * 400)
    ("'abc'", "'9999999999999999'... (400 characters)")
    >>> shown_cell("1." + "0" * 22 + "e999"), shown_cell("-1" + "0" * 30 + "E-400")
    ("'1.00000000000000'...'e999' (28 characters)", "'-100000000000000'...'E-400' (37 characters)")
    >>> shown_cell("0." + "0" * 400 + "1")
    "'0.00000000000000'...'0000000000000001' (403 characters)"
    >>> shown_cell("0." + "0" * 400 + "25" + "0" * 30)
    "'0.00000000000000'...'0000000000000025'... (434 characters)"
    """
    if len(cell) <= 20:
        return repr(cell)
    number = _WITH_EXPONENT.fullmatch(cell)
    if number is not None and number.start(1) >= _SHOWN:  # its e past the first characters
        return _shortened(cell[:_SHOWN], len(cell), number.group(1)[-_SHOWN:])
    fraction = _FRACTION.fullmatch(cell)
    last = fraction.end(1) if fraction is not None else -1  # past the last nonzero digit (-1: none)
    if any(c in "123456789" for c in cell[:_SHOWN]):  # its head says it is no 0 (-9999...9.5)
        last = -1
    if last == len(cell) and last <= 2 * _SHOWN:
        return repr(cell)
    if last > 2 * _SHOWN:
        return _shortened(cell[:_SHOWN], len(cell), cell[last - _SHOWN : last], last < len(cell))
    return _shortened(cell[: max(_SHOWN, last)], len(cell))


def _shortened(head: str, n_characters: int, tail: str = "", more: bool = False) -> str:
    """The shortened form of a long cell or number: its first characters (and last), and how many it has.

    With *more*, characters follow the *tail* (``...`` after it).
    """
    shown_tail = repr(tail) + ("..." if more else "") if tail else ""
    return f"{head!r}...{shown_tail} ({n_characters} characters)"


def written_number(text: str) -> str:
    """A number as the user wrote it, for a message: up to 20 characters as is, else as :func:`shown_cell`.

    One wording for a number too large or too small, in every file and flag
    (``got 1e999``, ``got 1e-400``, ``got '9999999999999999'... (400
    characters)``, ``got '1.00000000000000'...'e999' (26 characters)``): never
    the ``inf`` or the ``0.0`` a float makes of it, never thousands of digits.

    Examples
    --------
    >>> written_number("1e999"), written_number(" 9223372036854775808 "), written_number("9" * 400 + ".0")
    ('1e999', '9223372036854775808', "'9999999999999999'... (402 characters)")
    >>> written_number("1." + "0" * 20 + "e999")
    "'1.00000000000000'...'e999' (26 characters)"
    """
    text = text.strip()
    return text if len(text) <= 20 else shown_cell(text)


def written_integer(value: int) -> str:
    """A Python integer as :func:`written_number` says its digits, without writing them all.

    ``str()`` of an integer of more than 4300 digits raises ``ValueError``
    (Python's limit): past it, the integer is said by its leading digits and
    its length, which ``bit_length`` gives.

    Examples
    --------
    >>> written_integer(10**400), written_integer(-(10**5000)), written_integer(-7)
    ("'1000000000000000'... (401 characters)", "'-100000000000000'... (5002 characters)", '-7')
    """
    if value.bit_length() <= _STR_SAFE_BITS:
        return written_number(str(value))
    magnitude = abs(value)
    size = math.floor((value.bit_length() - 1) * math.log10(2)) + 1  # its digits, or one fewer
    if magnitude >= 10**size:
        size += 1
    sign = "-" if value < 0 else ""
    return _shortened((sign + str(magnitude // 10 ** (size - 16)))[:16], size + len(sign))


#: Bits of an integer that ``str()`` always converts (Python's limit is 4300 digits).
_STR_SAFE_BITS = 14_000


class LongInteger(float):
    """A JSON integer of more digits than a float holds: +-inf that keeps its ``text`` and its ``digits``."""

    text: str
    digits: int


class LongFloat(float):
    """A JSON number with a fraction or exponent beyond a float's range (``1e999``): +-inf, its text kept."""

    text: str


class TinyFloat(float):
    """A JSON number not 0 as written but too small to be told from 0 (``1e-400``): 0.0, its text kept."""

    text: str


def underflows(text: str) -> bool:
    """Whether the number *text* is not 0 as written but is 0 as a float (too small to be told from 0).

    The smallest float other than 0 is +-5e-324 (a subnormal one): ``1e-400``,
    ``2e-324`` and a fraction of 400 zeros before its 1 are 0.0 to Python,
    ``3e-324`` is 5e-324. *text* is a number Python's ``float`` reads.

    Examples
    --------
    >>> [underflows(t) for t in ("1e-400", "-2E-324", "0." + "0" * 400 + "1", "5e-324", "0e-400", "0.0", "1")]
    [True, True, True, False, False, False, False]
    """
    mantissa = text.lower().partition("e")[0]
    return float(text) == 0 and any(c in "123456789" for c in mantissa)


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
        long.text = text
        long.digits = len(text.lstrip("-"))
        return long
    return value


def json_float(text: str) -> float:
    """``parse_float`` of :func:`loads_json`: ``1e999`` a :class:`LongFloat`, ``1e-400`` a :class:`TinyFloat`.

    Not the inf and the 0.0 Python makes of them: each keeps its text, to be
    said as written (``got 1e-400``, not ``got 0.0``).

    Examples
    --------
    >>> json_float("2.5"), json_float("-1e999").text, json_float("1e-400").text, json_float("5e-324")
    (2.5, '-1e999', '1e-400', 5e-324)
    """
    value = float(text)
    kept: LongFloat | TinyFloat
    if not math.isfinite(value):  # JSON has no inf: only a number beyond a float's range is read as one
        kept = LongFloat(value)
    elif value == 0 and underflows(text):
        kept = TinyFloat(value)
    else:
        return value
    kept.text = text
    return kept


#: A document's bytes with each digit read as 0 and an exponent's E as e (its sign is dropped).
_DIGITS_AS_ZEROS = bytes.maketrans(b"123456789E", b"000000000e")


def _may_hold_beyond_float(text: str) -> bool:
    """Whether JSON *text* may hold a float beyond a float's range or too small for one (1e999, 1e-400).

    Such a float has an exponent of three digits or more, or a run of 200
    digits: floats reach 1.8e308 and 5e-324, and an exponent of two digits
    leaves more than 200 digits to write. Without either, json reads the
    floats itself: Python's ``parse_float`` for each made a COCO file of a
    million floats twice as slow to read, a regex took a third of json's time,
    this a twentieth. A string's digits count too (a COCO RLE ``counts``
    string holds ``e000``): such a document is read the slow way, right and
    somewhat slower (a scan that tells a string's shapes from a number's took
    a hundred lines to gain 6 % on 100,000 RLE annotations: not kept).
    """
    shape = text.encode("utf-8", "surrogatepass").translate(_DIGITS_AS_ZEROS, b"+-")
    return b"e000" in shape or b"0" * 200 in shape


class _Repeated(dict[str, Any]):
    """A JSON object in which ``key`` (the first such) is given more than once: json kept its last copy."""

    key: str


def _object(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    """``object_pairs_hook`` of :func:`loads_json`: the object; a :class:`_Repeated` if a key is repeated."""
    obj = dict(pairs)
    if len(obj) == len(pairs):
        return obj
    repeated = _Repeated(obj)
    keys: set[str] = set()
    for key, _ in pairs:
        if key in keys:
            repeated.key = key
            break
        keys.add(key)
    return repeated


def shown_key(key: str) -> str:
    """A JSON key quoted for a message, shortened past 40 characters."""
    return repr(key) if len(key) <= 40 else f"{key[:32]!r}... ({len(key)} characters)"


def field_name(parent: str, key: str | int) -> str:
    """The path of member *key* of the object (a str) or list (an int) at path *parent*, for a message.

    ``""`` is the document itself. A key past 40 characters is shortened
    (:func:`shown_key`).

    Examples
    --------
    >>> field_name("annotations[3]", "bbox"), field_name("annotations", 3), field_name("", "images")
    ('annotations[3].bbox', 'annotations[3]', 'images')
    """
    if isinstance(key, int):
        return f"{parent}[{key}]"
    shown = key if len(key) <= 40 else shown_key(key)
    return f"{parent}.{shown}" if parent else shown


def _first_problem(doc: Any, long_numbers: bool) -> str | None:
    """What is wrong first in *doc*: a key given twice, or (with *long_numbers*) a number a float cannot hold.

    A :class:`LongInteger` or :class:`LongFloat` is out of range, a
    :class:`TinyFloat` too small to be told from 0.
    """
    stack: list[tuple[Any, str]] = [(doc, "")]
    while stack:  # no recursion: a document may nest nearly as deep as the parser goes
        value, field = stack.pop()
        if isinstance(value, _Repeated):
            return f"{field_name(field, value.key)} is given more than once"
        if long_numbers and isinstance(value, (LongInteger, LongFloat, TinyFloat)):
            said = "too small to be told from 0" if isinstance(value, TinyFloat) else "out of range"
            return f"{field or 'the document'} is {said}, got {written_number(value.text)}"
        if isinstance(value, dict):
            stack.extend((v, field_name(field, k)) for k, v in reversed(value.items()))
        elif isinstance(value, list):
            stack.extend((v, field_name(field, i)) for i, v in reversed(list(enumerate(value))))
    return None


def loads_json(text: str, where: str, *, long_numbers: Literal["refuse", "keep"] = "refuse") -> Any:
    """Parse the JSON document *text*; a key given twice or a number beyond a float is refused by its field.

    Parameters
    ----------
    text : str
        The document (:func:`read_text`).
    where : str
        The file, for the message.
    long_numbers : {"refuse", "keep"}
        ``"refuse"`` (the default): a number a float cannot hold is refused,
        named by its field: an integer or a float beyond a float's range
        (``9999...`` of 5000 digits, ``1e999``: Python reads the float as
        inf), or a float not 0 as written that is 0 as one (``1e-400``,
        :func:`underflows`). ``"keep"``: each is left in the document, a
        :class:`LongInteger`, a :class:`LongFloat` or a :class:`TinyFloat`,
        for a caller that checks every number against its field's own bounds
        and says the number as written (:func:`written_number`; camera files:
        ``intrinsics.width must be from 1 to 65536 px, got 1e999``).

    Returns
    -------
    object
        As :func:`json.loads`; every number in it is a finite float (or an int
        that fits one) that is 0 only where written so, unless kept. JSON's
        ``NaN`` and ``Infinity``, which Python's json reads, are left to the caller.

    Raises
    ------
    CamrangeError
        ``F: annotations[3].bbox is given more than once`` for a key given twice
        in one object (json keeps the last copy: which is meant?), ``F:
        annotations[0].bbox[2] is out of range, got '9999999999999999'... (5000
        characters)`` or ``got 1e999``, or ``F: a[1] is too small to be told from
        0, got 1e-400`` (:func:`written_number`), for the first of them in document order.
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
    camrange.errors.CamrangeError: f.json: a[1] is out of range, got '9999999999999999'... (5000 characters)
    >>> loads_json('{"a": [1, 1e999]}', "f.json")
    Traceback (most recent call last):
    ...
    camrange.errors.CamrangeError: f.json: a[1] is out of range, got 1e999
    >>> loads_json('{"a": [{"b": 1, "b": 2}]}', "f.json")
    Traceback (most recent call last):
    ...
    camrange.errors.CamrangeError: f.json: a[0].b is given more than once
    """
    refuse = long_numbers == "refuse"
    found = False  # a key given twice or a number refused: the document is walked to say where

    def parse_int(digits: str) -> int | float:
        nonlocal found
        value = json_integer(digits)
        found = found or (refuse and isinstance(value, LongInteger))
        return value

    def parse_float(number: str) -> float:
        nonlocal found
        value = json_float(number)  # 1e999 and 1e-400 said as written, not as inf and 0.0
        found = found or (refuse and isinstance(value, (LongFloat, TinyFloat)))
        return value

    def parse_object(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
        nonlocal found
        obj = _object(pairs)
        found = found or isinstance(obj, _Repeated)
        return obj

    floats = parse_float if _may_hold_beyond_float(text) else None
    doc = json.loads(text, parse_int=parse_int, parse_float=floats, object_pairs_hook=parse_object)
    problem = _first_problem(doc, refuse) if found else None
    if problem is not None:
        raise CamrangeError(f"{where}: {problem}")
    return doc
