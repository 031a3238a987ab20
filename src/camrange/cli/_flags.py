"""The API's argument names in a library message, written as the CLI's flags.

Library functions name their arguments (``ring_max_deg must be in (0, 90]``);
a command that passes a flag through says the flag (``--ring-max-deg must be
in (0, 90]``), as ``camrange layout`` and ``camrange svf`` do. Translate only
messages of the option checks, not ones that may hold a user's path.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator
from contextlib import contextmanager

from camrange.errors import CamrangeError

__all__ = ["as_flags", "named_as_flags"]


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
