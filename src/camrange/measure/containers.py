"""Where a video file ends, by its container's own sizes and tables (AVI, Matroska/WebM, MP4/MOV).

OpenCV's reads do not tell a file cut short from a whole one whose count is
high, nor a frame decoded down to the cut from a whole one. The container
does: an AVI's RIFF chunk sizes and frame chunks, Matroska's Segment size, an
MP4's sample tables. :func:`video_end` reads them once, when
:func:`camrange.measure.sources.open_source` opens a file, so that reading the
frames costs one comparison a frame.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = [
    "MAX_MOOV_BYTES",
    "MAX_SAMPLES",
    "MJPEG_FOURCCS",
    "MP4_SUFFIXES",
    "SIZED_SUFFIXES",
    "avi_end",
    "ebml_whole",
    "file_whole",
    "mp4_end",
    "riff_whole",
    "video_end",
]

#: Motion JPEG's FourCCs (upper case): every frame a picture of its own, in the file's order.
MJPEG_FOURCCS = frozenset({"MJPG", "MJPA", "AVRN", "JPGL"})


#: Video files whose own sizes tell a cut file: AVI's RIFF chunks, Matroska's and WebM's Segment.
SIZED_SUFFIXES = frozenset({".avi", ".mkv", ".webm"})


def file_whole(path: Path) -> bool | None:
    """Whether the video file *path* ends where its own sizes say: ``False`` if cut, None if not told.

    :func:`riff_whole` for an AVI, :func:`ebml_whole` for MKV and WebM. A frame count
    estimated from a duration that an audio track lengthens, or an index that counts a
    dropped frame's empty chunk, reads short of a whole file: only a cut file is short.
    """
    return riff_whole(path) if path.suffix.lower() == ".avi" else ebml_whole(path)


def ebml_whole(path: Path) -> bool | None:
    """Whether the Matroska/WebM file *path* ends where its Segment's size says (``False``: before it).

    The file is an EBML header and a Segment whose size FFmpeg writes when it finishes
    the file; a live or unfinished recording leaves it unknown (all ones): None, as for
    anything else than one whole Segment.

    Examples
    --------
    >>> import tempfile
    >>> head = bytes.fromhex("1a45dfa3 80") + bytes.fromhex("18538067 84")  # empty header, 4 bytes
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = Path(d) / "v.mkv"
    ...     _ = p.write_bytes(head + b"abcd")
    ...     whole = ebml_whole(p)
    ...     _ = p.write_bytes(head + b"ab")
    ...     whole, ebml_whole(p)
    (True, False)
    """
    try:
        size = path.stat().st_size
        with path.open("rb") as f:
            head = f.read(4096)
    except OSError:
        return None
    try:
        if head[:4] != b"\x1a\x45\xdf\xa3":
            return None
        n, width = _vint(head, 4)
        at = 4 + width + (n or 0)
        if head[at : at + 4] != b"\x18\x53\x80\x67" or n is None:
            return None
        n, width = _vint(head, at + 4)
    except IndexError:  # a header longer than what was read, or cut inside it
        return None
    if n is None:  # unknown size: a live or unfinished recording
        return None
    end = at + 4 + width + n
    return True if end == size else (False if end > size else None)


def _vint(data: bytes, at: int) -> tuple[int | None, int]:
    """EBML's variable-length integer at ``data[at]``: its value (None for all ones: unknown) and width."""
    first = data[at]
    width = 1
    while width <= 8 and not first & (0x80 >> (width - 1)):
        width += 1
    if width > 8:
        raise IndexError("not a variable-length integer")
    value = first & ((0x80 >> (width - 1)) - 1)
    for byte in data[at + 1 : at + width]:
        value = (value << 8) | byte
    if len(data) < at + width:
        raise IndexError("cut inside a variable-length integer")
    return (None if value == (1 << (7 * width)) - 1 else value), width


def riff_whole(path: Path) -> bool | None:
    """Whether the RIFF file *path* (an AVI) ends where its chunks say, ``False`` if one runs past it.

    An AVI is one ``RIFF`` chunk (more past 1 GB, OpenDML's ``AVIX``), each with its size:
    a file cut short ends inside the last one. ``None`` where that cannot be told (not
    RIFF, a size left unwritten by a crashed recorder, other data after the chunks).

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = Path(d) / "v.avi"
    ...     _ = p.write_bytes(b"RIFF" + (8).to_bytes(4, "little") + b"AVI " + b"LIST")
    ...     whole = riff_whole(p)
    ...     _ = p.write_bytes(b"RIFF" + (8).to_bytes(4, "little") + b"AVI ")
    ...     cut = riff_whole(p)
    ...     _ = p.write_bytes(b"RIFF" + (8).to_bytes(4, "little") + b"AVI LIST" + b"RIF")  # next header cut
    ...     whole, cut, riff_whole(p)
    (True, False, False)
    """
    try:
        size = path.stat().st_size
        with path.open("rb") as f:
            at = 0
            while at + 8 <= size:
                f.seek(at)
                head = f.read(8)
                n = int.from_bytes(head[4:8], "little")
                if head[:4] != b"RIFF" or n < 4:
                    return None  # not RIFF, or a size a crashed recorder left unwritten
                end = at + 8 + n
                if end > size:
                    return False
                at = end + (n & 1)  # chunks are padded to an even size (the last one may not be)
            if at >= size:
                return True
            f.seek(at)
            return False if b"RIFF".startswith(f.read(4)) else None  # cut in the next chunk's header
    except OSError:
        return None


#: MP4 and QuickTime files, whose sample tables (written before the media by a "faststart"
#: writer, as phones do) tell which frame a cut file's end falls in (:func:`mp4_end`).
MP4_SUFFIXES = frozenset({".mp4", ".m4v", ".mov"})
#: The largest ``moov`` (its sample tables) and track :func:`mp4_end` reads: a day of 30 fps
#: video has 2.6 million frames (about 30 MB of tables); past these it says nothing.
MAX_MOOV_BYTES = 1 << 28
MAX_SAMPLES = 1 << 24


def video_end(path: Path, n_claimed: int | None, codec: str) -> tuple[bool | None, int | None]:
    """A video file's end by its own sizes and tables: whether it is whole, and where it is cut.

    Told once, when the file is opened, so that reading its frames costs one
    comparison a frame (:meth:`camrange.measure.sources._Video.frames`).

    Parameters
    ----------
    path : pathlib.Path
        The video file.
    n_claimed : int or None
        Its frames by ``CAP_PROP_FRAME_COUNT`` (None where it gives none).
    codec : str
        Its FourCC (:func:`camrange.measure.sources._codec`). An AVI's frames are in decoding order, with
        nothing to tell where a B-frame is shown: its cut frame is told for Motion
        JPEG only (:data:`MJPEG_FOURCCS`; an MPEG-4 AVI with B-frames, cut in a
        P-frame, shows the B-frame before it partly decoded, one frame early).

    Returns
    -------
    whole : bool or None
        The file's frames end where it does (:func:`file_whole`; an AVI cut in
        its index after the frames is whole, :func:`avi_end`), ``False`` if cut,
        None where not told (an MP4 or a MOV but one cut in its frames).
    cut_frame : int or None
        The first frame the file's end cuts into, numbered as the reads number
        them; None when none is, or it cannot be told (an MKV, a fragmented MP4,
        an AVI of another codec than Motion JPEG).
    """
    suffix = path.suffix.lower()
    if suffix in MP4_SUFFIXES:
        cut_frame = mp4_end(path)
        return (None if cut_frame is None else False), cut_frame
    if suffix not in SIZED_SUFFIXES:
        return None, None
    whole = file_whole(path)
    if whole is False and suffix == ".avi":
        whole, cut_frame = avi_end(path, n_claimed)
        return whole, (cut_frame if codec in MJPEG_FOURCCS else None)
    return whole, None


#: AVI lists :func:`avi_end` walks into: the file's RIFF chunks (OpenDML's AVIX past 1 GB), the
#: header's, a stream's, the frames' ('movi') and their interleaved groups ('rec ').
_AVI_LISTS = frozenset({b"AVI ", b"AVIX", b"hdrl", b"strl", b"movi", b"rec "})


def avi_end(path: Path, n_claimed: int | None) -> tuple[bool, int | None]:
    """A cut AVI (:func:`riff_whole` ``False``): whether its frames are whole, and the first one cut.

    Walks the chunks to where the file ends. Frames are the first video stream's
    ``##dc`` and ``##db`` chunks, numbered as OpenCV's reads number them: FFmpeg
    writes an empty chunk for a dropped frame (counted in the header), which no
    read returns, so only chunks with data are frames. A file cut after its
    'movi' list (in the index, ``idx1``), with as many frame chunks as claimed,
    has every frame whole: ``(True, None)``. A file cut inside the list is cut at
    the frame whose chunk (or header) the end falls in, or at the next frame.

    Returns
    -------
    whole : bool
        ``True``: every frame is whole (the cut is in the index after them).
    cut_frame : int or None
        None when no frame is cut, or the walk cannot tell (a list's size unwritten).

    Examples
    --------
    >>> import tempfile
    >>> def chunk(fcc, data):
    ...     return fcc + len(data).to_bytes(4, "little") + data + bytes(len(data) & 1)
    >>> def lst(kind, data):
    ...     return chunk(b"LIST", kind + data)
    >>> strh = chunk(b"strh", b"vids" + bytes(52))
    >>> movi = lst(b"movi", chunk(b"00dc", b"abc") + chunk(b"00dc", b"") + chunk(b"00dc", b"defg"))
    >>> avi = chunk(b"RIFF", b"AVI " + lst(b"hdrl", lst(b"strl", strh)) + movi + chunk(b"idx1", bytes(48)))
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = Path(d) / "v.avi"
    ...     _ = p.write_bytes(avi[:-10])  # cut in the index: 3 frame chunks (one empty), as claimed
    ...     in_index = avi_end(p, 3)
    ...     _ = p.write_bytes(avi[: avi.find(b"defg") + 2])  # cut in the third chunk: the 2nd frame read
    ...     in_index, avi_end(p, 3)
    ((True, None), (False, 1))
    """
    try:
        size = path.stat().st_size
        with path.open("rb") as f:
            at, ends = 0, [(size, b"")]  # the lists being walked: (end, kind), innermost last
            n_streams, video = 0, b""  # streams seen, the first video stream's digits ("00")
            n_frames = n_chunks = 0  # its frame chunks with data (the reads' frames), and all
            movi_done = False
            while True:
                while len(ends) > 1 and at >= ends[-1][0]:
                    movi_done |= ends.pop()[1] == b"movi"
                f.seek(at)
                head = f.read(12)
                n = int.from_bytes(head[4:8], "little")
                fcc, listed = head[:4], head[:4] in (b"RIFF", b"LIST")
                if len(head) < (12 if listed else 8) or (not listed and at + 8 + n > size):
                    break  # the end: in this chunk's header or data
                if listed and head[8:12] in _AVI_LISTS:
                    if n < 4:
                        return False, None  # a size left unwritten: not told
                    n_streams += head[8:12] == b"strl"
                    ends.append((at + 8 + n, head[8:12]))
                    at += 12
                    continue
                if fcc == b"strh" and not video and head[8:12] == b"vids":
                    video = b"%02d" % (n_streams - 1)
                elif video and fcc[:2] == video and fcc[2:] in (b"dc", b"db"):
                    n_chunks += 1
                    n_frames += n > 0
                at += 8 + n + (n & 1)
    except OSError:
        return False, None
    in_movi = any(kind == b"movi" for _, kind in ends)
    if not in_movi and movi_done and n_claimed is not None and n_chunks >= n_claimed:
        return True, None  # cut in what follows the frames (the index): every frame is there
    return False, (n_frames if in_movi or movi_done else None)


def mp4_end(path: Path) -> int | None:
    """The first frame an MP4's or MOV's end cuts into, by its video track's sample table.

    The sample sizes (``stsz``), chunk offsets (``stco``/``co64``) and samples per
    chunk (``stsc``) place every frame's bytes; the first whose bytes run past the
    file's size is cut (:func:`_first_cut_frame`).

    Returns
    -------
    int or None
        None when no frame is cut, or it cannot be told: the file's boxes end
        where it does, its ``moov`` follows the frames (a cut file of that layout
        does not open), fragments (``moof``: live recorders', camrange's own
        writer's), no video track, an edit list of more than one part.

    Examples
    --------
    >>> import tempfile
    >>> def box(kind, data, full=False):  # full: a version and flags (0) first
    ...     data = bytes(4) + data if full else data
    ...     return (8 + len(data)).to_bytes(4, "big") + kind + data
    >>> def u32(*v):
    ...     return b"".join(x.to_bytes(4, "big") for x in v)
    >>> hdlr = box(b"hdlr", u32(0) + b"vide" + bytes(12), True)
    >>> def moov(first):  # three frames of 10 bytes, 1 tick apart, in one chunk at *first*
    ...     tables = [box(b"stsz", u32(0, 3, 10, 10, 10), True), box(b"stsc", u32(1, 1, 3, 1), True)]
    ...     tables += [box(b"stts", u32(1, 3, 1), True), box(b"stco", u32(1, first), True)]
    ...     stbl = box(b"stbl", b"".join(tables))
    ...     return box(b"moov", box(b"trak", box(b"mdia", hdlr + box(b"minf", stbl))))
    >>> mp4 = moov(len(moov(0)) + 8) + box(b"mdat", bytes(30))
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = Path(d) / "v.mp4"
    ...     _ = p.write_bytes(mp4)
    ...     whole = mp4_end(p)
    ...     _ = p.write_bytes(mp4[:-5])  # half the last frame
    ...     whole, mp4_end(p)
    (None, 2)
    """
    try:
        size = path.stat().st_size
        with path.open("rb") as f:
            at, moov, cut = 0, (0, 0), False  # moov: its payload's span
            while at < size:
                f.seek(at)
                head = f.read(16)
                n, kind, width = int.from_bytes(head[:4], "big"), head[4:8], 8
                if n == 1:
                    n, width = int.from_bytes(head[8:16], "big"), 16
                if len(head) < width:
                    cut = True  # in a box's header
                    break
                if n < width or kind == b"moof":
                    return None  # not a box (0: one to the file's end, unfinished), or fragments
                if at + n > size:
                    cut = True
                    break
                if kind == b"moov":
                    moov = (at + width, at + n)
                at += n
            if not cut or not 0 < moov[1] - moov[0] <= MAX_MOOV_BYTES:  # whole, or no table to read
                return None
            f.seek(moov[0])
            tables = f.read(moov[1] - moov[0])
    except OSError:
        return None
    try:
        return _first_cut_frame(tables, size)
    except (KeyError, ValueError, IndexError):  # a box missing or malformed: not told
        return None


def _boxes(data: bytes, start: int = 0, end: int | None = None) -> dict[bytes, list[tuple[int, int]]]:
    """The ISO-BMFF (MP4, QuickTime) boxes in ``data[start:end]``: type -> [(payload's start, end)].

    Raises ``ValueError`` where a box runs past *end* or its size is not one.
    """
    end = len(data) if end is None else end
    found: dict[bytes, list[tuple[int, int]]] = {}
    while start + 8 <= end:
        n, head = int.from_bytes(data[start : start + 4], "big"), 8
        if n == 1:
            n, head = int.from_bytes(data[start + 8 : start + 16], "big"), 16
        elif n == 0:
            n = end - start  # to the end of what holds it
        if n < head or start + n > end:
            raise ValueError("not a box")
        found.setdefault(data[start + 4 : start + 8], []).append((start + head, start + n))
        start += n
    return found


def _box(data: bytes, span: tuple[int, int], *path: bytes) -> tuple[int, int]:
    """The payload's span of the first box at *path* (types, outer first) in *span*; KeyError if none."""
    for kind in path:
        span = _boxes(data, *span)[kind][0]
    return span


def _table(data: bytes, span: tuple[int, int], dtype: str, columns: int = 1, skip: int = 0) -> np.ndarray:
    """A full box's table at *span*: its rows, after version and flags, *skip* bytes and the count."""
    at = span[0] + 4 + skip
    count = int.from_bytes(data[at : at + 4], "big")
    if at + 4 + count * columns * np.dtype(dtype).itemsize > span[1]:
        raise ValueError("a table longer than its box")
    rows = np.frombuffer(data, dtype, count * columns, at + 4).astype(np.int64)
    return rows.reshape(count, columns) if columns > 1 else rows


def _first_cut_frame(moov: bytes, size: int) -> int | None:
    """The first frame of *moov*'s video track whose bytes run past *size*, as the reads number it.

    In decoding order the first sample cut is the first whose bytes end past
    *size*. The reads number frames in display order (``stts`` times plus the
    ``ctts`` offsets of B-frames, signed as FFmpeg reads them), from the first
    the edit list keeps: the first frame cut is the first in display order at
    or after that sample, less the frames shown before the edit's start.
    None as :func:`mp4_end` says; ``KeyError`` or ``ValueError`` for a table
    missing or malformed.
    """
    top = _boxes(moov)
    if b"mvex" in top:
        return None  # fragments follow
    traks = [t for t in top.get(b"trak", []) if _handler(moov, t) == b"vide"]
    if not traks:
        return None
    trak = traks[0]  # the first video track: OpenCV's
    tables = _boxes(moov, *_box(moov, trak, b"mdia", b"minf", b"stbl"))
    stsz = tables[b"stsz"][0]
    sample_size = int.from_bytes(moov[stsz[0] + 4 : stsz[0] + 8], "big")
    n_samples = int.from_bytes(moov[stsz[0] + 8 : stsz[0] + 12], "big")
    if n_samples > MAX_SAMPLES:
        raise ValueError("more samples than told")
    if sample_size:
        sizes = np.full(n_samples, sample_size, np.int64)
    else:
        sizes = _table(moov, stsz, ">u4", skip=4)
    co64 = b"co64" in tables
    offsets = _table(moov, tables[b"co64" if co64 else b"stco"][0], ">u8" if co64 else ">u4")
    stsc = _table(moov, tables[b"stsc"][0], ">u4", 3)
    # samples per chunk: each row's count from its first chunk (1-based) to the next row's
    per_chunk = np.repeat(stsc[:, 1], np.diff(np.append(stsc[:, 0] - 1, len(offsets))))
    if len(per_chunk) != len(offsets) or per_chunk.sum() < n_samples:
        raise ValueError("a sample table that does not hold its samples")
    chunk = _runs(np.arange(len(offsets)), per_chunk, n_samples)
    before = np.cumsum(sizes) - sizes  # the bytes of the samples before each
    first_in_chunk = (np.cumsum(per_chunk) - per_chunk)[chunk]
    cut = np.flatnonzero(offsets[chunk] + before - before[first_in_chunk] + sizes > size)
    if not len(cut):
        return None
    stts = _table(moov, tables[b"stts"][0], ">u4", 2)
    steps = _runs(stts[:, 1], stts[:, 0], n_samples)
    times = np.cumsum(steps) - steps
    if b"ctts" in tables:
        ctts = _table(moov, tables[b"ctts"][0], ">i4", 2)
        shifts = _runs(ctts[:, 1], ctts[:, 0], min(n_samples, int(ctts[:, 0].sum())))
        times[: len(shifts)] += shifts
    first_cut = int(np.count_nonzero(times < times[cut[0] :].min()))
    starts = _edit_starts(moov, trak)
    if len(starts) > 1:
        return None  # an edit list of parts: the reads' numbering not told
    dropped = int(np.count_nonzero(times < starts[0])) if len(starts) else 0
    return max(first_cut - dropped, 0)


def _runs(values: np.ndarray, counts: np.ndarray, n: int) -> np.ndarray:
    """The first *n* of *values* each repeated by *counts* (a table's runs); ``ValueError`` if fewer.

    Examples
    --------
    >>> _runs(np.array([7, 8]), np.array([2, 10**9]), 4).tolist()
    [7, 7, 8, 8]
    """
    ends = np.cumsum(counts)
    if n < 0 or (n and (not len(ends) or ends[-1] < n)):
        raise ValueError("fewer in the runs than wanted")
    k = int(np.searchsorted(ends, n)) + 1 if n else 0  # the runs that hold the first n
    counts = counts[:k].copy()
    if k:
        counts[-1] -= ends[k - 1] - n
    return np.repeat(values[:k], counts)


def _handler(moov: bytes, trak: tuple[int, int]) -> bytes:
    """A track's handler type (``vide``, ``soun``, ...)."""
    hdlr = _box(moov, trak, b"mdia", b"hdlr")
    return moov[hdlr[0] + 8 : hdlr[0] + 12]


def _edit_starts(moov: bytes, trak: tuple[int, int]) -> np.ndarray:
    """The media times at which a track's edits start (none: no edit list), empty edits left out."""
    try:
        elst = _box(moov, trak, b"edts", b"elst")
    except KeyError:
        return np.zeros(0, np.int64)
    v1 = moov[elst[0]] == 1  # 64-bit duration and time; then the rate, 4 bytes
    width, field = (20, slice(8, 16)) if v1 else (12, slice(4, 8))
    count = int.from_bytes(moov[elst[0] + 4 : elst[0] + 8], "big")
    if elst[0] + 8 + count * width > elst[1]:
        raise ValueError("an edit list longer than its box")
    rows = np.frombuffer(moov, np.uint8, count * width, elst[0] + 8).reshape(count, width)
    starts = np.ascontiguousarray(rows[:, field]).view(">i8" if v1 else ">i4").ravel().astype(np.int64)
    return starts[starts != -1]  # -1: an empty edit, a delay
