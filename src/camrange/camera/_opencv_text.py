"""How an OpenCV calibration file writes the numbers camrange reads from it.

``cv2.FileStorage`` reads a file's numbers as it likes: a leading 0 is octal
(``0640`` is 416), ``0x`` hexadecimal, an integer past 64 bits saturates, and a
matrix is cast into its ``dt`` without a word. To say such a number as the
file writes it, camrange finds the nodes it reads (:data:`READ_SCALARS`,
:data:`READ_MATRICES`, at the top level) in the text itself: one pass over
YAML, XML or OpenCV's JSON, linear in its size (:func:`written_nodes`). The
checks that use them, and their messages, are in :mod:`camrange.camera.io`.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Iterator
from typing import NamedTuple

from camrange.tables import is_plain_number
from camrange.textfiles import written_number

__all__ = [
    "READ_MATRICES",
    "READ_SCALARS",
    "KeyCensus",
    "key_census",
    "non_decimal",
    "with_long_integers_as_floats",
    "written_nodes",
    "written_value",
]


#: An integer literal of 19 digits or more. OpenCV's YAML and XML parsers read an integer with
#: ``strtoll``, which saturates past 64 bits (40 digits were read as 9223372036854775807).
_LONG_INTEGER = re.compile(r"(?<![\w.+-])([+-]?)([1-9]\d{18,})(?![\w.])")


def with_long_integers_as_floats(text: str) -> str:
    """*text* with each integer beyond 64 bits written as a float (``99...9.``), read with ``strtod``."""

    def as_float(found: re.Match[str]) -> str:
        sign, digits = found.groups()
        limit = str(2**63 if sign == "-" else 2**63 - 1)
        fits = len(digits) == len(limit) and digits <= limit
        return found.group(0) if fits else found.group(0) + "."

    return _LONG_INTEGER.sub(as_float, text)


#: An integer as OpenCV's YAML and XML parsers read it (``strtol`` of base 0): a leading 0 makes
#: it octal ('0640' is 416, '0980' no number: the file is refused), ``0x`` hexadecimal.
_OCTAL = re.compile(r"([+-]?)0([0-9]+)")
_HEXADECIMAL = re.compile(r"([+-]?)0[xX]([0-9a-fA-F]+)")


def non_decimal(token: str) -> str | None:
    """How OpenCV reads integer *token* other than its decimal digits say; None when it reads them so.

    Examples
    --------
    >>> non_decimal("0640")
    'which OpenCV reads as octal (416); write 640'
    >>> non_decimal("-0x1E0")
    'which OpenCV reads as hexadecimal (-480); write -480'
    >>> non_decimal("0980")
    'which OpenCV cannot read (a leading 0 makes it octal); write 980'
    >>> non_decimal("07"), non_decimal("640"), non_decimal("010.5"), non_decimal("0")
    (None, None, None, None)
    """
    if found := _HEXADECIMAL.fullmatch(token):
        sign, digits = found.groups()
        value = int(sign + digits, 16)  # a power-of-two base: no limit of digits
        if abs(value) >= 2**63:  # past strtol's 64 bits
            return "which OpenCV reads as hexadecimal; write it in decimal"
        return f"which OpenCV reads as hexadecimal ({value}); write {value}"
    found = _OCTAL.fullmatch(token)
    if found is None:
        return None  # decimal, a float (strtod reads '010.5' as 10.5), or no number
    sign, digits = found.groups()
    meant = written_number(sign.replace("+", "") + (digits.lstrip("0") or "0"))
    if "8" in digits or "9" in digits:
        return f"which OpenCV cannot read (a leading 0 makes it octal); write {meant}"
    if len(digits.lstrip("0")) <= 1:
        return None  # '07', '00': octal and decimal agree
    value = int(sign + digits, 8)  # a power-of-two base: no limit of digits
    shown = f" ({value})" if abs(value) < 2**63 else ""
    return f"which OpenCV reads as octal{shown}; write {meant}"


#: The top-level nodes camrange reads from an OpenCV calibration: two numbers, two matrices.
READ_SCALARS = ("image_width", "image_height")
READ_MATRICES = ("camera_matrix", "distortion_coefficients")

# Each token below matches to its end or, unclosed, as far as it goes (a string to the end, a tag to
# the next '<'): no position is scanned twice, however broken the text (a pattern that failed on an
# unclosed string tried again from each of its escaped quotes: quadratic).
#: OpenCV's JSON: a string (a key when a ':' follows), a comment, a bracket.
_JSON_TOKENS = re.compile(r'"((?:[^"\\]|\\.)*)"?(\s*:)?|//[^\n]*|/\*.*?(?:\*/|\Z)|[\[{]|[\]}]', re.DOTALL)
#: OpenCV's XML: a comment, a declaration, an end tag, a start tag (its name; '/' if it closes itself).
_XML_TOKENS = re.compile(
    r"<!--.*?(?:-->|\Z)|<[?!][^>]*>?|</[^>]*>?|<([\w.:-]+)(?:\s[^<>]*?)?(/?)>", re.DOTALL
)
#: A line of OpenCV's YAML outside brackets: its dashes (sequence items), its key, the key's tag. A
#: key is any text up to the line's first ':' (``left camera``, ``ключ``, ``$x``: OpenCV's parseKey),
#: not begun by '-', '#', a bracket or a tag; ``url: http://a:b`` is the key ``url``.
_YAML_LINE = re.compile(
    r"[ \t]*((?:-(?=[ \t\r\n]|\Z)[ \t]*)*)(?:([^\s#\[\]{}!:-][^:\t\r\n]*)(:))?"
    r"[ \t]*(?:!{1,2}[^\s\[{]*[ \t]*)?"
)
#: Lines of a YAML list of numbers or words at one indentation (``   - 0.25``): no key, no bracket.
_YAML_ITEMS = re.compile(
    r"([ \t]*)-[ \t]+(?!-\s)[^\s\[{!\"'#][^\n:]*(?:\n|\Z)(?:\1-[ \t]+(?!-\s)[^\s\[{!\"'#][^\n:]*(?:\n|\Z))*"
)
#: OpenCV's YAML between two tokens: spaces, line ends, comments (a '#' where a token would begin).
_YAML_GAP = re.compile(r"(?:\s|#[^\n]*)*")
#: OpenCV's YAML inside brackets, one token where a value begins: a bracket, a quoted string, a tag,
#: else a plain word (to a ',' or a closing bracket: ``x[y`` opens none, nor a '"' or '#' in it).
_YAML_FLOW_VALUE = re.compile(
    r"""([\[{])|"(?:[^"\\\n]|\\.)*"?|'(?:[^'\n]|'')*'?|(!)[^\s\[{]*|[^,\]}\x00-\x1f]+"""
)
#: A key inside braces: any text up to ':', as on a line.
_YAML_FLOW_KEY = re.compile(r"([^:\t\r\n]*):")
#: A number as written after its key (a list on one line, ``[640]``, as a whole).
_WRITTEN_SCALAR = re.compile(r"(\[[^\]\n]*\]|\{[^}\n]*\}|[^\s,\[\]{}#/<]+)")  # a list: no number
#: Between a key and its value (its number, its data's '['): spaces, comments, a YAML tag (``!!seq``).
_GAPS = {
    "<": re.compile(r"(?:\s|<!--.*?(?:-->|\Z))*", re.DOTALL),
    "{": re.compile(r"(?:\s|//[^\n]*|/\*.*?(?:\*/|\Z))*", re.DOTALL),
    "": re.compile(r"(?:\s|#[^\n]*|!{1,2}[^\s\[{]*)*"),
}
#: The numbers of a matrix's data, to its end (group 1): a comment is none.
_DATA_TOKENS = {
    "<": re.compile(r"(<(?!!--))|<!--.*?(?:-->|\Z)|([^\s,<]+)", re.DOTALL),
    "{": re.compile(r"(\])|//[^\n]*|/\*.*?(?:\*/|\Z)|([^\s,\]/]+)", re.DOTALL),
    "": re.compile(r"(\])|#[^\n]*|([^\s,\]#]+)"),
}
#: An item of a YAML block list of numbers (``- 500``), up to the gap before the next.
_YAML_BLOCK_ITEM = re.compile(r"-[ \t]+([^\s#\[\]{},]+)[ \t]*(?=[#\r\n]|\Z)")

#: A key of an OpenCV file: its name, its depth (1: the top level), where its value begins, and
#: which map holds it (a number each map, sequence and bracket gets as it opens, in text order).
_Key = tuple[str, int, int, int]
#: The last "key" of YAML whose brackets do not close as OpenCV reads them: the keys stop there.
_STOPPED: _Key = ("", -1, -1, -1)


def _skip(gap: re.Pattern[str], text: str, at: int) -> int:
    """Where the *gap* (spaces, comments: it may be empty) from *at* ends."""
    found = gap.match(text, at)
    return found.end() if found else at


def _json_keys(text: str) -> Iterator[_Key]:
    """The keys of OpenCV JSON *text*, in order, each at its depth (the brackets around it)."""
    owners = [0]  # the open brackets' numbers (0: none open)
    opened = 0
    for token in _JSON_TOKENS.finditer(text):
        first = token.group(0)[0]
        if token.group(2):
            yield token.group(1), len(owners) - 1, token.end(), owners[-1]
        elif first in "[{":
            opened += 1
            owners.append(opened)
        elif first in "]}" and len(owners) > 1:
            owners.pop()


def _xml_keys(text: str) -> Iterator[_Key]:
    """The elements of OpenCV XML *text*, in order, each at its depth (``opencv_storage`` at 0)."""
    owners = [0]  # the open elements' numbers (0: none open)
    opened = 0
    for token in _XML_TOKENS.finditer(text):
        name, closed = token.groups()
        if name is not None:
            yield name, len(owners) - 1, token.end(), owners[-1]
            if not closed:
                opened += 1
                owners.append(opened)
        elif token.group(0).startswith("</") and len(owners) > 1:
            owners.pop()


def _yaml_keys(text: str) -> Iterator[_Key]:
    """The keys of OpenCV YAML *text*, in order, each at its depth (its block indentation and brackets).

    A line outside brackets opens a level at each column deeper than the open
    ones (a dash, a key); a key inside ``{}`` or ``[]`` is that many levels
    deeper. OpenCV's YAML has no multi-line string or map to get wrong.
    """
    columns: list[int] = []  # of the open block maps and sequences
    owners: list[int] = []  # their numbers
    opened = itertools.count(1)

    def level(column: int) -> int:
        while columns and columns[-1] > column:
            columns.pop()
            owners.pop()
        if not columns or columns[-1] < column:
            columns.append(column)
            owners.append(next(opened))
        return len(columns)

    start, size = 0, len(text)
    while start < size:
        items = _YAML_ITEMS.match(text, start)
        if items:  # a list of numbers, one a line: only its column counts (line by line: 0.5 s for 200,000)
            level(len(items.group(1)))
            start = items.end()
            continue
        end = text.find("\n", start)
        end = size if end < 0 else end
        head = text[start:end].lstrip(" \t")[:3]
        if not head or head[0] in "#%\r" or head in ("---", "..."):
            start = end + 1
            continue
        line = _YAML_LINE.match(text, start, end)  # every part of it is optional: it matches
        if line is None:
            break
        for i, dash in enumerate(line.group(1)):
            if dash == "-":
                level(line.start(1) - start + i)
        if line.group(2):
            depth = level(line.start(2) - start)
            yield line.group(2).rstrip(" "), depth, line.end(3), owners[-1]
        if text.startswith(("[", "{"), line.end()):  # brackets, over lines maybe
            keys: list[_Key] = []
            end = _yaml_flow_end(text, line.end(), len(columns), keys, opened)
            yield from keys
            if end < 0:
                yield _STOPPED
                return
            end = text.find("\n", end)
            end = size if end < 0 else end
        start = end + 1


def _yaml_flow_end(text: str, at: int, base: int, keys: list[_Key], opened: Iterator[int]) -> int:
    """Where the YAML brackets opened at *at* close (-1: never, or not as OpenCV reads them).

    Their keys go to *keys*, each *base* plus its brackets deep, each bracket
    numbered by *opened* as it opens. A token is
    told by its first character, as OpenCV's parser tells it: a bracket or a
    quote begins a value, not a word (``[ x[y, 2 ]`` is two items); a key of
    a ``{}`` is its text up to ':'; a '#' where a token begins, a comment.
    """
    brackets: list[str] = []
    owners: list[int] = []  # the brackets' numbers
    expect = "value"  # a value, a key (in braces), or what ends one: ',' or a closing bracket
    while True:
        at = _skip(_YAML_GAP, text, at)
        if at >= len(text):
            return -1
        c = text[at]
        if c in "]}":
            if not brackets or "[{"["]}".index(c)] != brackets.pop():
                return -1
            owners.pop()
            at += 1
            if not brackets:
                return at
            expect = "end"
        elif c == ",":
            if not brackets or expect not in ("end", "value"):
                return -1
            at += 1
            expect = "key" if brackets[-1] == "{" else "value"
        elif expect == "key":
            key = _YAML_FLOW_KEY.match(text, at)
            if key is None:
                return -1
            keys.append((key.group(1).rstrip(" "), base + len(brackets), key.end(), owners[-1]))
            at, expect = key.end(), "value"
        elif expect == "value":
            token = _YAML_FLOW_VALUE.match(text, at)
            if token is None:
                return -1
            at = token.end()
            if token.group(1):
                brackets.append(token.group(1))
                owners.append(next(opened))
                expect = "key" if token.group(1) == "{" else "value"
            elif not token.group(2):  # a tag is followed by its value
                expect = "end"
        else:
            return -1


def _syntax(text: str) -> str:
    """``"<"`` (XML), ``"{"`` (JSON) or ``""`` (YAML), as OpenCV tells them: by the first character."""
    first = re.match(r"\s*(.?)", text)
    syntax = first.group(1) if first else ""
    return syntax if syntax in ("<", "{") else ""


def _keys(text: str, syntax: str) -> Iterator[_Key]:
    """The keys of OpenCV *text* of *syntax* (:func:`_syntax`), in order."""
    return _xml_keys(text) if syntax == "<" else _json_keys(text) if syntax == "{" else _yaml_keys(text)


class KeyCensus(NamedTuple):
    """What the text of an OpenCV file says of its keys (:func:`key_census`)."""

    #: How many keys it writes, at any depth.
    keys: int
    #: Whether one map may hold a key twice (its name the same, bar quotes and spaces around it).
    repeated: bool
    #: Whether every key was found: False for YAML whose brackets do not close as OpenCV reads them.
    complete: bool


def key_census(text: str) -> KeyCensus:
    r"""How many keys OpenCV *text* writes, and whether one of its maps may hold a key twice.

    One pass over the text, linear in its size, where ``cv2.FileStorage``
    reaches the n-th key of a map and the n-th item of a sequence by
    stepping over those before it (a check of every node through it is
    quadratic: 40,000 top-level keys took 3.7 s). Each key is told by the
    map that holds it (each map, sequence and bracket is one as it opens;
    XML's ``_``, an item of a sequence, is no key), and compared generously
    (``"b"`` and ``b`` are one): a repeat said here may not be one to
    OpenCV, which has the last word; none said here is none, if the census
    is *complete*.

    Examples
    --------
    >>> key_census("a: 1\nb: [ { n: 1 }, { n: 2 } ]\nc: { n: 1, n: 2 }\n")
    KeyCensus(keys=7, repeated=True, complete=True)
    >>> key_census('{"a": [{"n": 1}, {"n": 2}], "b": {"n": 3}}')
    KeyCensus(keys=5, repeated=False, complete=True)
    """
    seen: set[tuple[int, str]] = set()
    keys, repeated, complete = 0, False, True
    for key in _keys(text, _syntax(text)):
        if key is _STOPPED:
            complete = False
            break
        keys += 1
        told = (key[3], key[0].strip().strip("\"'"))
        if told[1] != "_":  # an item of an XML sequence, not a key
            repeated = repeated or told in seen
            seen.add(told)
    return KeyCensus(keys, repeated, complete)


def written_nodes(text: str) -> dict[str, list[str]]:
    r"""The numbers of the nodes camrange reads from OpenCV *text*, as written; a node not found left out.

    ``image_width`` and ``image_height`` (one number each) and the ``data`` of
    ``camera_matrix`` and ``distortion_coefficients``, at the top level: the
    nodes ``cv2.FileStorage`` gives camrange, not those of a map of the same
    name before them (``nested: {deep: {camera_matrix: ...}}``). The syntax is
    told as OpenCV tells it, by the first character (``<``, ``{``, else YAML).
    One pass over the text, stopped when all four are found: linear in its size.

    Examples
    --------
    >>> written_nodes("n:\n   image_width: 7\nimage_width: 0640\nimage_height: 480")
    {'image_width': ['0640'], 'image_height': ['480']}
    >>> written_nodes('{"n": {"image_width": 7}, "camera_matrix": {"data": [ 01, 2 ]}}')
    {'camera_matrix': ['01', '2']}
    """
    syntax = _syntax(text)
    keys = _keys(text, syntax)
    written: dict[str, list[str]] = {}
    seen: set[str] = set()
    matrix = None  # the top-level matrix being read, until the next top-level key
    for name, depth, at, _ in keys:
        if depth == 1:
            matrix = name if name in READ_MATRICES and name not in seen else None
            if name in READ_SCALARS and name not in seen:  # FileStorage reads the first of a repeat
                found = _WRITTEN_SCALAR.match(text, _skip(_GAPS[syntax], text, at))
                written[name] = [found.group(1)] if found else []
            seen.add(name)
        elif depth == 2 and matrix is not None and name == "data":
            written[matrix] = _written_data(text, at, syntax)
            matrix = None
        if len(written) == len(READ_SCALARS) + len(READ_MATRICES):
            break
    return {name: tokens for name, tokens in written.items() if tokens}


def _written_data(text: str, at: int, syntax: str) -> list[str]:
    """The numbers of a matrix's data whose value begins at *at*, as written; [] if not found.

    Comments between them are none (``[ 500, 0, 320, // row 0``), nor a tag
    before them (``data: !!seq [``); YAML's may be a block list, one a line.
    """
    at = _skip(_GAPS[syntax], text, at)
    if not syntax and text.startswith("-", at):
        return _yaml_block_items(text, at)
    if syntax != "<":
        if not text.startswith("[", at):
            return []
        at += 1
    tokens: list[str] = []
    for token in _DATA_TOKENS[syntax].finditer(text, at):
        if token.group(1):
            return tokens
        if token.group(2):
            tokens.append(token.group(2))
    return []  # never closed


def _yaml_block_items(text: str, at: int) -> list[str]:
    """The items of the YAML block list of numbers at *at* (``- 500``, one a line); [] if not one."""

    def column(at: int) -> int:
        return at - (text.rfind("\n", 0, at) + 1)

    first, tokens = column(at), list[str]()
    while True:
        item = _YAML_BLOCK_ITEM.match(text, at)
        if item is None:
            return []
        tokens.append(item.group(1))
        at = _skip(_YAML_GAP, text, item.end())
        if not text.startswith("-", at) or column(at) != first:
            return tokens


def written_value(token: str) -> float | None:
    """The number *token* writes in an OpenCV file (``.Nan``, ``-.Inf`` too); None if it is none."""
    low = token.lower().lstrip("+")
    if low in (".nan", "-.nan", ".inf", "-.inf"):
        return float(low.replace(".", ""))
    return float(token) if is_plain_number(token) else None
