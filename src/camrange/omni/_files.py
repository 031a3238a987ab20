"""Users' files for the 360-degree and fisheye commands, read with one clear error naming the file.

Text files of annotations and tables: a missing file, a binary one (an image
given for a CSV) or one in another encoding (UTF-16 from a spreadsheet) and a
CSV the ``csv`` module cannot parse each become one
:class:`~camrange.errors.CamrangeError` naming the file; a UTF-8 byte-order
mark is accepted (:func:`camrange.textfiles.read_text`).

Mask files (:func:`read_mask`, for ``camrange svf --mask`` and ``camrange
layout --mask``): one channel of :data:`camrange.semantic.LABEL_IDS` ids, or
a binary 0/255 mask where the command takes one; any other values are refused
with the values found listed. The values cannot tell a binary mask saved as 0/1
from label ids 0 (void) and 1 (sky): ``mask_kind="binary"`` (``camrange svf
--mask-kind binary``) says which, and reads every non-zero value as sky.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Literal, get_args

import cv2
import numpy as np

from camrange import imagefiles
from camrange.errors import CamrangeError
from camrange.semantic import LABEL_IDS
from camrange.textfiles import read_text

__all__ = [
    "MASK_KINDS",
    "MaskKind",
    "MaskKindChoice",
    "detect_mask_kind",
    "read_csv_rows",
    "read_mask",
    "read_text",
]

#: What a mask file holds: label ids, or a binary mask (0 = not sky, any other value = sky).
MaskKind = Literal["labels", "binary"]
#: How to read a mask: ``auto`` tells the kind from the values (:func:`detect_mask_kind`).
MaskKindChoice = Literal["auto", "labels", "binary"]
MASK_KINDS: tuple[str, ...] = get_args(MaskKindChoice)


def read_csv_rows(
    path: Path, *, required: Sequence[str] = (), strict: bool = False
) -> tuple[list[str], list[tuple[int, dict[str, str]]]]:
    r"""The header and the data rows of a CSV file, each row with its line number in the file.

    Lines are numbered as an editor shows them, and as
    :func:`camrange.tables.read_columns` numbers them: 1-based over the whole
    file, blank lines (spaces only, too) skipped but counted, so ``path:7`` is
    line 7; the header is the first non-blank line, its names stripped of
    spaces (``u, v, kind``), as :func:`camrange.tables.read_columns` strips them. A row whose quoted cell
    runs over several lines has the number of its last line.

    Parameters
    ----------
    path : Path
        The file.
    required : sequence of str
        Columns the header must hold: a missing one is refused (the columns
        found listed) before any row is looked at.
    strict : bool
        Read each row as :func:`camrange.tables.read_columns` does: one row per
        line (a quote that opens a cell and does not close on its line is
        refused, named by the line it opens on, not left to swallow the rest of
        the file) and as many cells as the header (a stray cell is more likely
        a shifted row than a note to ignore). By default (False) rows are read
        as :class:`csv.DictReader` reads them.

    Returns
    -------
    header : list of str
        The header's cells (empty for a file of blank lines only).
    rows : list of (int, dict of str to str)
        Each data row's line number and its cells by header name
        (as :class:`csv.DictReader`: ``None`` for a cell a short row lacks,
        the cells beyond the header's under the key ``None``).

    Raises
    ------
    CamrangeError
        Unreadable or non-UTF-8 file (:func:`read_text`), or a line the ``csv``
        module refuses (named ``path:line``); a *required* column missing; with *strict*, a row over several
        lines or of another number of cells than the header (in the words of
        :func:`camrange.tables.read_columns`).

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = Path(d) / "t.csv"; _ = p.write_text("\n  \nu,v\n1,2\n \n3,4\n")
    ...     read_csv_rows(p)
    (['u', 'v'], [(4, {'u': '1', 'v': '2'}), (6, {'u': '3', 'v': '4'})])
    """
    text = read_text(path)
    numbered = [(n, line) for n, line in enumerate(text.splitlines(keepends=True), start=1) if line.strip()]
    reader = csv.reader(line for _, line in numbered)
    header: list[str] | None = None
    rows: list[tuple[int, dict[str, str]]] = []
    start = 0  # how many lines the rows before this one took
    try:
        for cells in reader:
            first, last = numbered[start][0], numbered[reader.line_num - 1][0]
            # more than one line, or the last line with a quote left open (an odd number of them)
            if strict and (reader.line_num - start > 1 or numbered[start][1].count('"') % 2):
                raise CamrangeError(f'{path}:{first}: a quote (") opens a cell that does not end on its line')
            start = reader.line_num
            if header is None:  # "u, v, kind" as spreadsheets and people write it: names without spaces
                header = [name.strip() for name in cells]
                missing = [c for c in required if c not in header]
                if missing:
                    found = ", ".join(_names(header))
                    raise CamrangeError(f"{path}: missing column(s) {', '.join(missing)}; found {found}")
                continue
            if strict and len(cells) != len(header):
                names = ", ".join(_names(header, 6))
                raise CamrangeError(
                    f"{path}:{last}: expected {len(header)} cells like the header ({names}), got {len(cells)}"
                )
            row: dict[Any, Any] = dict(zip(header, cells, strict=False))
            if len(cells) > len(header):
                row[None] = cells[len(header) :]
            for name in header[len(cells) :]:
                row[name] = None
            rows.append((last, row))
    except csv.Error as exc:
        lineno = numbered[max(reader.line_num, 1) - 1][0]
        raise CamrangeError(f"{path}:{lineno}: not a valid CSV line ({exc})") from None
    return header or [], rows


def _names(header: list[str], most: int = 0) -> list[str]:
    """The header's names for a message, each shortened past 24 characters.

    More than *most* of them (if given) are the first three, ``...`` and the last.
    """
    names = [name if len(name) <= 24 else name[:20] + "..." for name in header]
    return names if not most or len(names) <= most else [*names[:3], "...", names[-1]]


def detect_mask_kind(path: Path, values: np.ndarray, binary: bool = True) -> MaskKind:
    """Whether the distinct *values* of mask *path* are label ids or (if *binary* is allowed) binary.

    Binary is 0 and 255, or 0 and 65535 in 16 bits, the high value present;
    label ids are values of :data:`~camrange.semantic.LABEL_IDS` (0-7). A
    mask of 0 only is label ids (all void), and so is one of 0 and 1 (void
    and sky; a binary mask saved as 0/1 needs ``mask_kind="binary"``).

    Parameters
    ----------
    path : Path
        The file, for the message.
    values : numpy.ndarray, shape (N,), integer
        The mask's distinct values, ascending (:func:`numpy.unique`).
    binary : bool
        Whether a binary mask is accepted.

    Raises
    ------
    CamrangeError
        Listing the values found (the first eight) and the ones expected.

    Examples
    --------
    >>> detect_mask_kind(Path("m.png"), np.array([0, 255])), detect_mask_kind(Path("m.png"), np.array([0, 1]))
    ('binary', 'labels')
    >>> detect_mask_kind(Path("m.png"), np.array([0, 77]), binary=False)
    Traceback (most recent call last):
    ...
    camrange.errors.CamrangeError: mask m.png has values 0, 77: expected label ids (0 void, ..., 7 object)
    """
    found = set(values.tolist())
    if binary and any(found <= {0, top} and top in found for top in (255, 65535)):
        return "binary"
    if found <= set(LABEL_IDS.values()):
        return "labels"
    shown = ", ".join(f"{v:g}" for v in values[:8])
    if values.size > 8:
        shown += f", ... ({values.size} values)"
    ids = ", ".join(f"{i} {name}" for name, i in LABEL_IDS.items())
    also = " or a binary mask of 0 and 255 (255 = sky; 65535 in a 16-bit file)" if binary else ""
    raise CamrangeError(f"mask {path} has values {shown}: expected label ids ({ids}){also}")


def read_mask(path: Path, mask_kind: MaskKindChoice = "auto") -> tuple[np.ndarray, MaskKind]:
    """The pixels of a mask file and what they are.

    Parameters
    ----------
    path : Path
        A single-channel image (a 3-channel one with equal channels, or with
        an alpha channel, is accepted), 8 or 16 bits. 16-bit values are not scaled.
    mask_kind : {"auto", "labels", "binary"}
        ``auto``: label ids or a binary 0/255 mask, told apart by the values
        (:func:`detect_mask_kind`; ``camrange svf``); ``labels``: label ids
        only (``camrange layout``); ``binary``: any values, 0 = not sky and
        any other value = sky.

    Returns
    -------
    mask : numpy.ndarray, shape (H, W), uint8 or uint16
    kind : {"labels", "binary"}

    Raises
    ------
    CamrangeError
        An unreadable file, a colour image, or values that are not of the kind
        (:func:`detect_mask_kind`); each names the file.
    ValueError
        An unknown *mask_kind*.
    """
    if mask_kind not in MASK_KINDS:
        raise ValueError(f"mask_kind must be one of {', '.join(MASK_KINDS)}, got {mask_kind!r}")
    img, _ = imagefiles.read_image_file(path, "mask", cv2.IMREAD_UNCHANGED, upright=False)
    if img.ndim == 3:
        if not (np.array_equal(img[..., 0], img[..., 1]) and np.array_equal(img[..., 0], img[..., 2])):
            what = {"auto": "label ids or 0/255", "labels": "label ids", "binary": "0 and non-zero"}
            raise CamrangeError(f"mask {path} must be single-channel ({what[mask_kind]}), not colour")
        img = img[..., 0]
    if mask_kind == "binary":
        return img, "binary"
    return img, detect_mask_kind(path, np.unique(img), binary=mask_kind == "auto")
