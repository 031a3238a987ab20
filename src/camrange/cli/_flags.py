"""Flags as the user wrote them: their names in library messages, their numbers as read.

Library functions name their arguments (``ring_max_deg must be in (0, 90]``);
a command that passes a flag through says the flag (``--ring-max-deg must be
in (0, 90]``), as ``camrange layout`` and ``camrange svf`` do. Translate only
messages of the option checks, not ones that may hold a user's path.

Every number flag (``--height-m``, ``--fx``, each of ``--circle X Y R``) is
read by :func:`number_flag`: a number as tables write one (ASCII digits, a
point, an exponent, ``inf``, ``nan``), and one beyond a float's range
(``1e999``, a thousand digits) refused as written, never as the ``inf`` a
float makes of it, as is one not 0 as written that is too small to be told
from 0 (``1e-400``: never ``got 0.0``). Every whole-number flag
(``--frames``, ``--seed``, ``--rings``) is read by :func:`whole_flag`: ASCII
digits with a sign if wanted, within a 64-bit integer's range, refused as
written beyond it. A
``-0`` is 0 for both (no float flag gives a negative zero): refused, and
written to files, exactly as ``0`` is. No path
is checked by Typer for readability: each command's reader says an input it
cannot read, and an output need not be readable. All three are given to all
the commands at once, where they are registered (:func:`apply_flag_conventions`).
"""

from __future__ import annotations

import inspect
import math
import re
import types
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Any, Union, get_args, get_origin

import typer
from typer.models import ParameterInfo

from camrange.errors import CamrangeError
from camrange.tables import is_plain_number, shown_cell
from camrange.textfiles import MAX_WHOLE, underflows

__all__ = [
    "MAX_WHOLE",
    "apply_flag_conventions",
    "as_flags",
    "named_as_flags",
    "number_flag",
    "whole_flag",
]


def as_flags(message: str, names: Iterable[str]) -> str:
    """*message* with each of the argument *names* written as its flag (``_`` becomes ``-``).

    Only whole words are replaced, and not ones that are already part of a
    flag or a longer name.

    Examples
    --------
    >>> as_flags("ring_max_deg must be in (0, 90], got 95.0", ["ring_max_deg"])
    '--ring-max-deg must be in (0, 90], got 95.0'
    >>> as_flags("rings must be whole; give --rings or a ring_max_deg", ["rings"])
    '--rings must be whole; give --rings or a ring_max_deg'
    """
    words = "|".join(re.escape(name) for name in names)
    if not words:
        return message
    pattern = re.compile(rf"(?<![\w-])({words})(?![\w-])")
    return pattern.sub(lambda m: "--" + m.group(1).replace("_", "-"), message)


@contextmanager
def named_as_flags(*names: str) -> Iterator[None]:
    """Re-raise a :class:`CamrangeError` of the block with *names* written as flags (:func:`as_flags`)."""
    try:
        yield
    except CamrangeError as exc:
        raise CamrangeError(as_flags(str(exc), names)) from None


def number_flag(text: Any) -> float:
    """The value of a number flag, as the user wrote it (the parser of every float flag).

    Parameters
    ----------
    text : str or float
        The flag's text, or its default.

    Returns
    -------
    float
        ``inf`` and ``nan`` only where written so (the command's own check
        refuses them, naming the flag). Never ``-0.0``: ``-0`` is 0, as a
        whole-number flag reads it, so that a bound refuses it in the words
        it refuses ``0`` in (``--fx must be a positive focal length in
        pixels, got 0.0``, not ``got -0.0``), and a camera file says ``0.0``.

    Raises
    ------
    typer.BadParameter
        Not a number as a table writes one (:func:`camrange.tables.is_plain_number`:
        ``1_0``, ``0x10`` and other scripts' digits are not), one beyond a
        float's range, or one not 0 as written that a float cannot tell from 0
        (:func:`camrange.textfiles.underflows`: ``1e-400``, which the command's
        check said as ``got 0.0``; ``5e-324``, a float, is read), each shown as
        written (:func:`camrange.tables.shown_cell`).

    Examples
    --------
    >>> number_flag("1.5"), number_flag("-2e-3"), number_flag("inf"), number_flag(4), number_flag("-0")
    (1.5, -0.002, inf, 4.0, 0.0)
    >>> number_flag("5e-324"), number_flag("0e-400")
    (5e-324, 0.0)
    >>> for text in ("1" + "0" * 400, "1e999", "1e-400", "1_0"):
    ...     try:
    ...         number_flag(text)
    ...     except typer.BadParameter as exc:
    ...         print(exc.message)
    '1000000000000000'... (401 characters) is out of range (a number must be within +-1.797e308)
    '1e999' is out of range (a number must be within +-1.797e308)
    '1e-400' is too small to be told from 0 (the smallest number other than 0 is +-5e-324)
    '1_0' is not a number
    """
    if not isinstance(text, str):  # a default
        return float(text)
    if not is_plain_number(text):
        raise typer.BadParameter(f"{shown_cell(text)} is not a number")
    value = float(text)
    if math.isinf(value) and "inf" not in text.lower():  # 1e999 is no float, and not the inf it became
        raise typer.BadParameter(
            f"{shown_cell(text)} is out of range (a number must be within {_FLOAT_RANGE})"
        )
    if value == 0 and underflows(text):  # 1e-400 is 0.0: refused as "got 0.0", which it is not
        raise typer.BadParameter(
            f"{shown_cell(text)} is too small to be told from 0 "
            f"(the smallest number other than 0 is {_FLOAT_TINY})"
        )
    return 0.0 if value == 0 else value  # -0 is 0 ("got -0.0" where --rings -0 said "got 0")


_FLOAT_RANGE = "+-1.797e308"  # sys.float_info.max, 1.7976931348623157e308 (1.8e308 is beyond it)
_FLOAT_TINY = "+-5e-324"  # the smallest subnormal float, 2^-1074 (4.94e-324; 2e-324 rounds to 0)

# MAX_WHOLE, the largest whole-number flag (camrange.textfiles): ``--seed`` is written in file
# names and documents, counts go into numpy (``--rings`` of 2^64 overflowed there).


def whole_flag(text: Any) -> int:
    """The value of a whole-number flag, as the user wrote it (the parser of every int flag).

    ASCII digits with a sign if wanted, and spaces around them: ``7``,
    ``+7`` and ``007`` are 7, as Typer read them, and so is ``7.0`` (a
    script's float), which Typer took too. Not ``1_0``, which Typer took as
    10, nor ``0x10``, ``1e3``, ``1.5`` or other scripts' digits, which it
    refused in pydantic's words (``Input should be a valid integer, ...``):
    each is ``expected a whole number in digits, got '1e3'``, true of them
    all (``1e3`` and ``0x10`` are whole numbers, not written in digits). As
    other command-line tools (``head -n 1e3``) and camrange's own digit
    fields (``--size WxH``, a KITTI tracking label's frame) refuse them.

    Parameters
    ----------
    text : str or int
        The flag's text, or its default.

    Returns
    -------
    int
        Within +-:data:`MAX_WHOLE`; the command's own check says its bounds.

    Raises
    ------
    typer.BadParameter
        Not a whole number so written, or one beyond +-:data:`MAX_WHOLE`,
        shown as written (:func:`camrange.tables.shown_cell`).

    Examples
    --------
    >>> whole_flag("7"), whole_flag(" +7 "), whole_flag("007"), whole_flag("7.0"), whole_flag(4)
    (7, 7, 7, 7, 4)
    >>> for text in ("1" + "0" * 400, "1.5", "1_0"):  # doctest: +NORMALIZE_WHITESPACE
    ...     try:
    ...         whole_flag(text)
    ...     except typer.BadParameter as exc:
    ...         print(exc.message)
    '1000000000000000'... (401 characters) is out of range
    (a whole number must be within +-9223372036854775807)
    expected a whole number in digits, got '1.5'
    expected a whole number in digits, got '1_0'
    """
    if not isinstance(text, str):  # a default
        return int(text)
    written = _WHOLE_NUMBER.fullmatch(text.strip())
    if written is None:  # not "'1e3' is not a whole number": it is one
        raise typer.BadParameter(f"expected a whole number in digits, got {shown_cell(text)}")
    sign, digits = written.group(1), written.group(2).lstrip("0") or "0"
    if len(digits) > len(str(MAX_WHOLE)) or int(digits) > MAX_WHOLE:  # never int() of 5000 digits
        raise typer.BadParameter(
            f"{shown_cell(text)} is out of range (a whole number must be within +-{MAX_WHOLE})"
        )
    return -int(digits) if sign == "-" else int(digits)


#: A whole-number flag: ASCII digits, a sign, a point and zeros (``7.0``, as Typer took it).
_WHOLE_NUMBER = re.compile(r"([+-]?)([0-9]+)(?:\.0*)?", re.ASCII)


def _is_flag_of(annotation: Any, kind: type) -> bool:
    """Whether *annotation* is *kind*, a tuple or list of them, or one of these or None.

    ``bool`` is no ``int`` here: ``--json`` is a switch.
    """
    if get_origin(annotation) in (Union, types.UnionType):
        args = [a for a in get_args(annotation) if a is not type(None)]
        return len(args) == 1 and _is_flag_of(args[0], kind)
    if get_origin(annotation) in (tuple, list):
        return all(a is kind for a in get_args(annotation))
    return annotation is kind


def _parameters(callback: Callable[..., Any]) -> Iterator[tuple[str, Any, Any, ParameterInfo]]:
    """Each ``typer.Option``/``Argument`` of *callback*: its name, annotation, type and info."""
    for param in inspect.signature(callback, eval_str=True).parameters.values():
        annotation, info = param.annotation, param.default
        if get_origin(annotation) is Annotated:
            kind, *extras = get_args(annotation)
            info = next((e for e in extras if isinstance(e, ParameterInfo)), info)
        else:
            kind = annotation
        if isinstance(info, ParameterInfo):
            yield param.name, annotation, kind, info


def apply_flag_conventions(app: typer.Typer) -> None:
    """Read the flags of *app*'s commands, its groups' too, in camrange's ways rather than Typer's.

    * Every float flag gets the parser :func:`number_flag` (Typer's float made
      ``inf`` of a thousand digits, and took ``1_0`` as 10); one with its own
      parser or bounds keeps them.
    * Every int flag gets the parser :func:`whole_flag` (Typer's int took any
      number of digits, echoed whole by the command's check, and ``1_0`` as
      10), on the same terms.
    * Every path goes without Typer's check that an existing path is readable
      (``os.access(R_OK)``, made by default whenever the path exists). An
      output (``--out``, ``-o``, ``--report``, ``--picture``, ...) need not be: a write-only file or a
      folder of mode ``-wx`` can be written, and was refused with Typer's
      ``path 'F' is not readable``. An input is read by the command, whose
      reader says one it cannot read in camrange's words (``cannot read camera
      file F: Permission denied``), as it says a file it cannot open for any
      other reason. Typer checks nothing else of a path by default (not that
      it exists, is a file or a folder).

    Done once, where the commands are registered. Their modules write their
    annotations as text (``from __future__ import annotations``), which Typer
    evaluates anew for each run: each changed flag's evaluated annotation
    takes the text's place.
    """
    callbacks = [c.callback for c in app.registered_commands]
    if app.registered_callback is not None:
        callbacks.append(app.registered_callback.callback)
    for callback in callbacks:
        for name, annotation, kind, info in _parameters(callback) if callback is not None else ():
            changed = False
            own = info.parser is not None or info.min is not None or info.max is not None
            for number, parser in ((float, number_flag), (int, whole_flag)):
                if _is_flag_of(kind, number) and not own:
                    info.parser, changed = parser, True
            if _is_flag_of(kind, Path) and info.readable:
                info.readable, changed = False, True
            if changed:
                callback.__annotations__[name] = annotation
    for group in app.registered_groups:
        if group.typer_instance is not None:
            apply_flag_conventions(group.typer_instance)
