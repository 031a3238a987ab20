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

import re
from collections.abc import Iterator

from camrange.tables import is_plain_number
from camrange.textfiles import written_number

__all__ = [
    "READ_MATRICES",
    "READ_SCALARS",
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
#: A line of OpenCV's YAML outside brackets: its dashes (sequence items), its key, the key's tag.
_YAML_LINE = re.compile(
    r"[ \t]*((?:-(?=[ \t\r\n]|\Z)[ \t]*)*)(?:([A-Za-z_][\w.-]*)[ \t]*(:))?[ \t]*(?:!{1,2}[^\s\[{]*[ \t]*)?"
)
#: Lines of a YAML list of numbers or words at one indentation (``   - 0.25``): no key, no bracket.
_YAML_ITEMS = re.compile(
    r"([ \t]*)-[ \t]+(?!-\s)[^\s\[{!\"'#][^\n:]*(?:\n|\Z)(?:\1-[ \t]+(?!-\s)[^\s\[{!\"'#][^\n:]*(?:\n|\Z))*"
)
#: OpenCV's YAML inside brackets: a quoted string, a bracket, a key (after '{' or ',').
_YAML_FLOW = re.compile(
    r'"(?:[^"\\\n]|\\.)*"?|\'[^\'\n]*\'|([\[{])|([\]}])|(?<=[{,])\s*([A-Za-z_][\w.-]*)\s*:'
)
#: A number as written after its key, and a matrix's data: in brackets (YAML, JSON), up to a tag (XML).
_WRITTEN_SCALAR = re.compile(r"\s*([^\s,\]}#/<]+)")
_WRITTEN_DATA = re.compile(r"\s*\[([^\]]*)\]")
_WRITTEN_XML_DATA = re.compile(r"([^<]*)")

#: A key of an OpenCV file: its name, its depth (1: the top level) and where its value begins.
_Key = tuple[str, int, int]


def _json_keys(text: str) -> Iterator[_Key]:
    """The keys of OpenCV JSON *text*, in order, each at its depth (the brackets around it)."""
    depth = 0
    for token in _JSON_TOKENS.finditer(text):
        first = token.group(0)[0]
        if token.group(2):
            yield token.group(1), depth, token.end()
        elif first in "[{":
            depth += 1
        elif first in "]}":
            depth -= 1


def _xml_keys(text: str) -> Iterator[_Key]:
    """The elements of OpenCV XML *text*, in order, each at its depth (``opencv_storage`` at 0)."""
    depth = 0
    for token in _XML_TOKENS.finditer(text):
        name, closed = token.groups()
        if name is not None:
            yield name, depth, token.end()
            depth += not closed
        elif token.group(0).startswith("</"):
            depth -= 1


def _yaml_keys(text: str) -> Iterator[_Key]:
    """The keys of OpenCV YAML *text*, in order, each at its depth (its block indentation and brackets).

    A line outside brackets opens a level at each column deeper than the open
    ones (a dash, a key); a key inside ``{}`` or ``[]`` is that many levels
    deeper. OpenCV's YAML has no multi-line string or map to get wrong.
    """
    columns: list[int] = []  # of the open block maps and sequences

    def level(column: int) -> int:
        while columns and columns[-1] > column:
            columns.pop()
        if not columns or columns[-1] < column:
            columns.append(column)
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
            yield line.group(2), level(line.start(2) - start), line.end(3)
        if text.startswith(("[", "{"), line.end()):  # brackets, over lines maybe
            base, depth = len(columns), 0
            for token in _YAML_FLOW.finditer(text, line.end()):
                if token.group(1):
                    depth += 1
                elif token.group(2):
                    depth -= 1
                    if depth == 0:
                        end = text.find("\n", token.end())
                        end = size if end < 0 else end
                        break
                elif token.group(3) and depth > 0:
                    yield token.group(3), base + depth, token.end()
            else:
                return
        start = end + 1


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
    first = re.match(r"\s*(.?)", text)
    syntax = first.group(1) if first else ""
    keys = _xml_keys(text) if syntax == "<" else _json_keys(text) if syntax == "{" else _yaml_keys(text)
    data = _WRITTEN_XML_DATA if syntax == "<" else _WRITTEN_DATA
    written: dict[str, list[str]] = {}
    seen: set[str] = set()
    matrix = None  # the top-level matrix being read, until the next top-level key
    for name, depth, at in keys:
        if depth == 1:
            matrix = name if name in READ_MATRICES and name not in seen else None
            if name in READ_SCALARS and name not in seen:  # FileStorage reads the first of a repeat
                found = _WRITTEN_SCALAR.match(text, at)
                written[name] = [found.group(1)] if found else []
            seen.add(name)
        elif depth == 2 and matrix is not None and name == "data":
            found = data.match(text, at)
            written[matrix] = found.group(1).replace(",", " ").split() if found else []
            matrix = None
        if len(written) == len(READ_SCALARS) + len(READ_MATRICES):
            break
    return {name: tokens for name, tokens in written.items() if tokens}


def written_value(token: str) -> float | None:
    """The number *token* writes in an OpenCV file (``.Nan``, ``-.Inf`` too); None if it is none."""
    low = token.lower().lstrip("+")
    if low in (".nan", "-.nan", ".inf", "-.inf"):
        return float(low.replace(".", ""))
    return float(token) if is_plain_number(token) else None
