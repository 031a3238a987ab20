"""Frame sources for ``camrange measure``: one image, a folder, a video file, a live camera.

Every source yields :class:`Frame` records in order. A frame that cannot be
decoded is yielded with ``image=None`` and an ``error`` message so that the
caller reports it and carries on with the rest of the batch; only a source
that cannot be opened at all raises :class:`~camrange.errors.CamrangeError`.
"""

from __future__ import annotations

import itertools
import math
import re
import stat
import threading
import time
from abc import ABC, abstractmethod
from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path
from urllib.parse import urlsplit, urlunsplit

import cv2
import numpy as np

from camrange import imagefiles
from camrange.errors import CamrangeError, is_real_number, plain_number
from camrange.measure.containers import MJPEG_FOURCCS, video_end
from camrange.paths import look

__all__ = [
    "IMAGE_SUFFIXES",
    "STREAM_SCHEMES",
    "TIMESTAMPED_SCHEMES",
    "TIME_DECIMALS",
    "VIDEO_SUFFIXES",
    "Frame",
    "FrameClock",
    "FrameSource",
    "images_in",
    "open_source",
    "read_image",
    "redact_url",
]

IMAGE_SUFFIXES = frozenset({".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp", ".pgm", ".ppm"})
VIDEO_SUFFIXES = frozenset({".mp4", ".avi", ".mov", ".mkv", ".webm", ".m4v", ".mpg", ".mpeg", ".wmv"})
#: Decimals of a frame's ``time_s`` (s): the microsecond, finer than the time bases of common
#: containers (MKV's 1 ms, MPEG-TS's and most MP4s' 1/90000 s), so that times read ``0.4``, not
#: the ``0.39999999999999997`` that float arithmetic on timestamps (or ``index / fps``) leaves.
TIME_DECIMALS = 6


@dataclass(frozen=True)
class Frame:
    """One input frame.

    Attributes
    ----------
    index : int
        Position in the source (0-based).
    time_s : float
        Video and cameras: seconds since the first frame, by the container's
        timestamps (:class:`FrameClock`), rounded to the microsecond
        (:data:`TIME_DECIMALS`); NaN for still images.
    source : str
        File name (images) or ``"video.mp4#index"``.
    image : numpy.ndarray or None
        BGR ``uint8`` (H, W, 3); None when the frame could not be read.
    error : str
        Why the frame could not be read ("" when it could).
    """

    index: int
    time_s: float
    source: str
    image: np.ndarray | None
    error: str = ""


def read_image(path: str | Path) -> np.ndarray:
    """Read an image as BGR ``uint8`` (H, W, 3), raising :class:`CamrangeError` if unreadable.

    Grey images are expanded to three channels and alpha is dropped.
    """
    image, problem = _decode(Path(path))
    if image is None:
        raise CamrangeError(f"cannot read image {path}: {problem}")
    return image


def _decode(path: Path) -> tuple[np.ndarray | None, str]:
    """The image at *path*, or None and why not (without the path: the caller names it)."""
    return imagefiles.decode_regular_file(path, cv2.IMREAD_COLOR)  # a FIFO or a device: not read


@dataclass(frozen=True)
class FrameSource(ABC):
    """An opened input: its kind, a human-readable name, and its frames."""

    kind: str  # "image" | "folder" | "video" | "camera" (a device or a live network stream)
    name: str
    n_frames: int | None
    fps: float

    @abstractmethod
    def frames(self) -> Iterator[Frame]:
        """Yield the frames in order."""


@dataclass(frozen=True)
class _Images(FrameSource):
    paths: tuple[Path, ...] = ()
    stride: int = 1  # every stride-th image (its index in the folder kept)

    def frames(self) -> Iterator[Frame]:
        rate = self.fps * self.stride  # the folder's own rate (open_source's fps); NaN: no times
        taken = _frame_numbers(self.paths) if rate > 0 else None
        for i in range(0, len(self.paths), self.stride):  # the frame's source names the file
            image, problem = _decode(self.paths[i])
            error = "" if image is not None else f"cannot read image: {problem}"
            time_s = round((taken[i] - taken[0]) / rate, TIME_DECIMALS) if taken is not None else math.nan
            yield Frame(i, time_s, str(self.paths[i]), image, error)


def _frame_numbers(paths: tuple[Path, ...]) -> list[int]:
    """When each image of a sequence was taken, in frames since the first: its name's number, or its place.

    Images named by their frame numbers (KITTI's ``000000.png``, FFmpeg's
    ``%06d.png``), increasing in the folder's order, are placed by them, so that
    missing images leave their gap in time; others by their place in the folder.
    Numbers are frame numbers when their usual step (the median) is at most
    :data:`MAX_FRAME_STEP` (a folder that keeps every 2nd or 10th frame) and no
    gap exceeds :data:`MAX_FRAME_GAP`: names that are timestamps (ms at 30 fps,
    ns: steps of 33 or 10^8) or dates are not, and were taken as frames 10^7 s apart.

    Examples
    --------
    >>> _frame_numbers((Path("000010.png"), Path("000012.png"), Path("000016.png")))  # every 2nd, 14 missing
    [10, 12, 16]
    >>> _frame_numbers((Path("a.png"), Path("b.png")))
    [0, 1]
    >>> _frame_numbers((Path("1624538400000.png"), Path("1624538400033.png")))  # ms timestamps
    [0, 1]
    """
    stems = [p.stem for p in paths]
    if all(stem.isascii() and stem.isdigit() for stem in stems):
        numbers = [int(stem) for stem in stems]
        steps = [b - a for a, b in itertools.pairwise(numbers)]
        if all(0 < step <= MAX_FRAME_GAP for step in steps) and (
            not steps or sorted(steps)[len(steps) // 2] <= MAX_FRAME_STEP
        ):
            return numbers
    return list(range(len(paths)))


#: A numbered sequence's usual step (the median) and its largest gap, in frames, beyond which its
#: numbers are no frame numbers: timestamps step by 33 (ms at 30 fps) or more, and a name of 80
#: digits overflowed the tracker's filter (10^7 frames: 3.8 days at 30 fps, a drop-out kept).
MAX_FRAME_STEP, MAX_FRAME_GAP = 10, 10**7


class FrameClock:
    """Timestamps of a capture's frames, in seconds since its first frame (to the microsecond).

    The container's own presentation times (``CAP_PROP_POS_MSEC`` after each
    read) where they advance, so variable frame rates (phone videos, MKV
    recordings) keep their real spacing, which tracking's closing speed and
    time to contact divide by. Where a timestamp is missing or does not
    advance, the frame is one interval after the previous one: ``1 / fps`` for
    files, the wall clock's for a live camera whose driver gives none.

    Parameters
    ----------
    fps : float
        Nominal frame rate (frames/s), > 0.
    live : bool
        A camera: fall back on the wall clock rather than on ``1 / fps``.
    timestamps : bool
        Use the capture's timestamps. ``False`` for live network streams
        whose timestamps FFmpeg makes up from a nominal rate (an MJPEG stream
        over HTTP advances 40 ms per frame whatever its real rate): every
        frame then gets the wall clock at its arrival. RTSP, MPEG-TS over UDP
        and the other :data:`TIMESTAMPED_SCHEMES` keep their sender's times,
        which the wall clock would bunch (the frames FFmpeg buffers while it
        probes a stream arrive together).
    """

    def __init__(self, fps: float, live: bool = False, timestamps: bool = True) -> None:
        self.fps, self.live, self.timestamps = float(fps), live, timestamps
        self.origin_ms: float | None = None
        self.last_s: float | None = None  # the last frame's time, as returned (rounded)
        self._exact_s = 0.0  # the same, unrounded
        self.started = 0.0  # the wall clock at the first frame
        self._missed = 0  # frames lost since the last one timed (corrupt ones): see skip()

    def __call__(self, position_ms: float) -> float:
        """The time of the frame just read.

        Parameters
        ----------
        position_ms : float
            The capture's ``CAP_PROP_POS_MSEC`` right after the read (ms; NaN or
            negative when it has none).

        Returns
        -------
        float
            Seconds since the first frame, rounded to the microsecond
            (:data:`TIME_DECIMALS`); 0 for the first (one interval per frame
            lost before it, :meth:`skip`), and always more than the previous
            frame's.
        """
        usable = self.timestamps and math.isfinite(position_ms) and position_ms >= 0
        if self.origin_ms is None:  # frames lost before it (corrupt ones) keep their intervals
            lead_s, self._missed = self._missed / self.fps, 0
            self.origin_ms = (position_ms if usable else 0.0) - 1000.0 * lead_s
            self._exact_s, self.started = lead_s, time.monotonic() - lead_s
            self.last_s = round(lead_s, TIME_DECIMALS)
            return self.last_s
        assert self.last_s is not None
        t = (position_ms - self.origin_ms) / 1000.0 if usable else math.nan
        rounded = round(t, TIME_DECIMALS)
        if not rounded > self.last_s:  # missing or not advancing (NaN fails too)
            step = (1 + self._missed) / self.fps
            # the fallback adds to the unrounded time: rounding every step would drift
            t = time.monotonic() - self.started if self.live else self._exact_s + step
            t = max(t, self.last_s + 1e-6)
            rounded = round(t, TIME_DECIMALS)
        self._exact_s, self.last_s, self._missed = t, rounded, 0
        return rounded

    def next_s(self) -> float:
        """One nominal interval after the last frame timed (0 before any): a lost frame's time."""
        return 0.0 if self.last_s is None else round(self._exact_s + 1.0 / self.fps, TIME_DECIMALS)

    def skip(self, n_frames: int) -> None:
        """Note *n_frames* frames lost before the next one (not decoded): its fallback time is later."""
        self._missed += int(n_frames)

    def ended_early(self, n_read: int, n_claimed: int, n_undecoded: int = 0) -> bool:
        """Whether a capture that stopped after *n_read* frames is short of its *n_claimed*.

        ``CAP_PROP_FRAME_COUNT`` is exact where the container has an index (AVI,
        MP4) and an estimate, duration x fps, where it has none (MKV, WebM): a
        variable-rate MKV can claim 46 frames and hold 8. So a shortfall counts
        only when the last frame's time is also short of the claimed duration
        (by more than 2.5 frame intervals).

        Parameters
        ----------
        n_read : int
            Frames the capture held before it stopped: decoded, or there but
            undecodable (corrupt frames whose data the reader still held).
        n_claimed : int
            ``CAP_PROP_FRAME_COUNT`` of the capture.
        n_undecoded : int
            Of the *n_read*, the last ones, after the last frame timed, that
            could not be decoded: one nominal interval each.

        Returns
        -------
        bool
            True for a video that is cut (or unreadable) before its end.
        """
        if n_read >= n_claimed:
            return False
        if self.last_s is None:
            return True
        return self.last_s + (n_undecoded + 2.5) / self.fps < n_claimed / self.fps


#: Network streams: how long opening, and then each read, may wait (FFmpeg's own
#: defaults can block a dead RTSP address for minutes).
STREAM_OPEN_TIMEOUT_MS = 10_000
STREAM_READ_TIMEOUT_MS = 10_000
#: A video file's reads that fail one after another before its end is believed: a corrupt
#: frame fails its own read only (the next one goes on after it); at the end every read fails.
#: Counted from the last failed read that held a frame's data within the claimed frames (an
#: MJPEG frame's, :meth:`_Video.frames`): a longer corrupt stretch of such frames is read through.
MAX_UNDECODABLE_FRAMES = 100
#: How many frames before the one a cut file's end falls in a read may fail for the cut (H.264's
#: largest reorder depth, the frames a decoder may hold back until it has the later packets).
MAX_REORDER_FRAMES = 16
#: Schemes of the live network streams ``camrange measure`` reads (through FFmpeg).
STREAM_SCHEMES = ("rtsp", "rtsps", "rtmp", "rtmps", "http", "https", "udp", "tcp", "srt")
#: Live streams whose container carries the sender's own frame times (RTP's, MPEG-TS's,
#: FLV's): those times are the frames' ``time_s``. Over HTTP (an IP camera's MJPEG) FFmpeg
#: makes them up from a nominal 25 fps, and an MJPEG stream has none of its own on any
#: scheme, so those take the wall clock at each frame's arrival.
TIMESTAMPED_SCHEMES = ("rtsp", "rtsps", "rtmp", "rtmps", "udp", "tcp", "srt")


def _codec(cap: cv2.VideoCapture) -> str:
    """The capture's FourCC, upper case (``"MJPG"``)."""
    fourcc = int(cap.get(cv2.CAP_PROP_FOURCC)) & 0xFFFFFFFF
    return fourcc.to_bytes(4, "little").decode("latin-1").upper()


def _sender_times(url: str, cap: cv2.VideoCapture) -> bool:
    """Whether a live stream's container times are its sender's (see :data:`TIMESTAMPED_SCHEMES`)."""
    scheme = url.partition("://")[0].lower()
    return scheme in TIMESTAMPED_SCHEMES and _codec(cap) not in MJPEG_FOURCCS


def redact_url(url: str) -> str:
    """*url* with its password, if any, replaced by ``***`` (for names printed and saved).

    Examples
    --------
    >>> redact_url("rtsp://admin:secret@192.168.1.20:554/stream1")
    'rtsp://admin:***@192.168.1.20:554/stream1'
    """
    parts = urlsplit(url)
    if parts.password is None:
        return url
    head, sep, rest = url.partition("://")
    userinfo, _, host = parts.netloc.rpartition("@")
    if not sep or not rest.startswith(parts.netloc):  # not the usual form: hide the whole userinfo
        return urlunsplit(parts._replace(netloc=f"***@{host}"))
    # only the password changes: the rest of the text stays as it was (an empty query too)
    return f"{head}{sep}{userinfo.partition(':')[0]}:***@{host}{rest[len(parts.netloc) :]}"


def _capture(target: str | int, network: bool) -> cv2.VideoCapture:
    if not network:
        return cv2.VideoCapture(target)
    timeouts = [cv2.CAP_PROP_OPEN_TIMEOUT_MSEC, STREAM_OPEN_TIMEOUT_MS]
    timeouts += [cv2.CAP_PROP_READ_TIMEOUT_MSEC, STREAM_READ_TIMEOUT_MS]
    return cv2.VideoCapture(str(target), cv2.CAP_FFMPEG, timeouts)


class _Opened:
    """The capture :func:`open_source` probed, handed once to the first ``frames()`` call.

    Opening twice costs a network stream a second connection (an IP camera may
    allow one) and its start-up again (about 0.7 s for MPEG-TS over UDP), and a
    camera device its initialisation. A capture never taken is released with
    this holder.
    """

    def __init__(self, cap: cv2.VideoCapture | None = None) -> None:
        self._cap, self._lock = cap, threading.Lock()

    def take(self) -> cv2.VideoCapture | None:
        """The probed capture the first time, None after (the caller opens its own)."""
        with self._lock:
            cap, self._cap = self._cap, None
        return cap

    def __del__(self) -> None:
        cap = self._cap
        if cap is not None:
            cap.release()


@dataclass(frozen=True)
class _Video(FrameSource):
    target: str | int = ""
    network: bool = False  # a URL, opened through FFmpeg with timeouts
    stride: int = 1  # every stride-th frame is yielded (fps and n_frames are those of the yielded)
    claimed_frames: int | None = None  # the container's frame count (the truncation check)
    # the end by the file's own sizes and tables, told at open (video_end): whether the file, or
    # all its frames, end where it does (None: not told), and the first frame its end cuts into
    whole: bool | None = None
    cut_frame: int | None = None
    reorders: bool = True  # its codec may hold frames back (not Motion JPEG): see MAX_REORDER_FRAMES
    opened: _Opened = field(default_factory=_Opened, compare=False, repr=False)

    def frames(self) -> Iterator[Frame]:
        cap = self.opened.take() or _capture(self.target, self.network)
        if not cap.isOpened():
            raise CamrangeError(f"cannot open {self.name}")
        fps = self.fps * self.stride if self.fps > 0 else 30.0  # the file's own rate
        live = self.kind == "camera"
        claimed = self.claimed_frames if self.claimed_frames is not None else self.n_frames
        # a live network stream: its sender's times where its container has them, else arrival
        timestamps = not (live and self.network) or _sender_times(str(self.target), cap)
        clock = FrameClock(fps, live=live, timestamps=timestamps)
        cut_frame, reorders = self.cut_frame, self.reorders
        try:
            index = 0
            bad_from: int | None = None  # first frame of the run that could not be decoded
            held_to: int | None = None  # its last failed read that held a frame's data (see below)
            corrupt_before = 0  # frames of corrupt stretches the reads went on after
            while True:
                wanted = index % self.stride == 0
                if wanted:
                    ok, image = cap.read()
                    ok = ok and image is not None
                else:  # skipped: decoded (the next frames may need it), not converted
                    ok, image = cap.grab(), None
                if ok:
                    if bad_from is not None:  # a corrupt stretch ends: said once, then on
                        if _wants_any(bad_from, index, self.stride):
                            yield _undecodable(self.name, bad_from, index, clock)
                        clock.skip(index - bad_from)
                        corrupt_before += index - bad_from
                        bad_from = None
                    time_s = clock(cap.get(cv2.CAP_PROP_POS_MSEC))
                    if index == cut_frame:  # decoded, but only down to where the file ends: not measured
                        yield self._cut_short(index, claimed, time_s)
                        return
                    if wanted:
                        yield Frame(index, time_s, f"{self.name}#{index}", image)
                    index += 1
                    continue
                if live:  # only Ctrl-C ends a live run on purpose
                    if index == 0:  # nothing at all: a camera that sends nothing
                        why = "the camera sent no frame (empty or unreadable?)"
                        yield Frame(0, 0.0, f"{self.name}#0", None, why)
                    else:
                        quiet_s = STREAM_READ_TIMEOUT_MS // 1000
                        waited = f", or nothing for {quiet_s} s" if self.network else ""
                        yield Frame(
                            index,
                            clock(math.nan),
                            f"{self.name}#{index}",
                            None,
                            f"the camera stopped sending frames after {index} (disconnected{waited}?)",
                        )
                    return
                if reorders and cut_frame is not None and 0 <= cut_frame - index <= MAX_REORDER_FRAMES:
                    # The file ends in frame cut_frame: a read failing there, or up to a decoder's
                    # reorder depth before it (H.264 with B-frames: the decoder needs the cut
                    # packet to give out the frames before it) is the end, said as the cut. The
                    # reads went on, and a frame decoded after them was numbered one early.
                    # (Motion JPEG holds nothing back: its failed reads take the paths below.)
                    if bad_from is not None and _wants_any(bad_from, index, self.stride):
                        yield _undecodable(self.name, bad_from, index, clock)
                    yield self._cut_short(index, claimed, clock.next_s(), cut_frame)
                    return
                # A file: a corrupt frame fails its read and the next read goes on with the
                # frame after it, while at the end (or a cut) every read fails. So the reads
                # go on for up to MAX_UNDECODABLE_FRAMES before the end is believed.
                if bad_from is None:
                    bad_from, held_to = index, None
                # FFmpeg's capture keeps the packet of a read that would not decode, and the end
                # leaves none: a key frame's packet held (every MJPEG frame is one) is a frame
                # of the file, not its end. Asked after failed reads only: off the frames' path.
                if cap.get(cv2.CAP_PROP_LRF_HAS_KEY_FRAME) > 0:
                    held_to = index
                index += 1
                # Held data within the claimed frames is the file going on: a corrupt stretch
                # longer than the bound is read through (it ended the run), the bound counted
                # from the last frame held. Past the count OpenCV 4 holds the last good packet
                # on every read: not counted, so the reads still end.
                last_held = (
                    held_to if held_to is not None and claimed is not None and held_to < claimed else None
                )
                if index - (bad_from if last_held is None else last_held + 1) < MAX_UNDECODABLE_FRAMES:
                    continue
                if clock.last_s is None:  # nothing at all: an empty or unreadable file
                    why = "no frame could be decoded (empty or unreadable?)"
                    yield Frame(0, 0.0, f"{self.name}#0", None, why)
                    return
                # The frames whose data was held are in the file: a file that ends after them
                # (by its claimed count) has corrupt frames up to its end (or the file ends
                # partway into its last one: a cut through a frame's header holds that part),
                # while one that ends short of it is cut, or, short by less than an estimated
                # count's slack, either.
                # Past the claimed frames OpenCV 4's reader stops by the count, the last good
                # frame's packet held on every read after: those are not frames of the file.
                if held_to is not None and claimed is not None:
                    held_to = min(held_to, claimed - 1)
                present = bad_from if held_to is None or held_to < bad_from else held_to + 1
                n_held = present - bad_from
                whole = self.whole
                if claimed is not None and present < claimed:
                    yield from self._end_short(
                        bad_from, present, index, claimed, clock, corrupt_before, whole
                    )
                elif n_held and _wants_any(bad_from, present, self.stride):
                    # the last frames were there but would not decode: corrupt, as in the middle (in
                    # a file that is not known whole, a cut through the last frame's header too)
                    yield _undecodable(self.name, bad_from, present, clock, at_end=not whole)
                return
        finally:
            cap.release()

    def _cut_short(
        self, index: int, claimed: int | None, time_s: float, cut_frame: int | None = None
    ) -> Frame:
        """The failed item for frame *index*, at or just before the frame the file's end cuts into.

        *cut_frame* (:attr:`cut_frame`), where a read before it failed (a decoder's
        reorder delay). Said whatever the stride, as a cut is, in the words of the
        other cuts (:meth:`_end_short`): FFmpeg decodes what is there of the frame
        (an MJPEG frame grey below the cut), a picture no detector should measure.
        """
        of = f" of a claimed {claimed}" if claimed is not None else ""
        if cut_frame is None or cut_frame == index:
            cause = "the file ends before its data does: truncated video?"
            why = f"frame {index}{of} could not be decoded ({cause})"
        else:  # its data is there: corrupt, or held back by a decoder that needed the cut data
            why = (
                f"frame {index}{of} could not be decoded (corrupt, or held back by its decoder for frame "
                f"{cut_frame}, which the file's end cuts into: truncated video?)"
            )
        return Frame(index, time_s, f"{self.name}#{index}", None, f"{why}; stopping there")

    def _end_short(
        self,
        bad_from: int,
        present: int,
        index: int,
        claimed: int,
        clock: FrameClock,
        corrupt_before: int,
        whole: bool | None,
    ) -> Iterator[Frame]:
        """The end of a file that holds *present* of its *claimed* frames, failing from *bad_from*.

        *index* is the reads made, *corrupt_before* the frames of earlier corrupt
        stretches, *whole* :attr:`whole` (None where not told). A failure,
        said whatever the stride, as a cut is; nothing where the shortfall may be
        the count's own (an index's empty frames, a duration that an audio track or
        a variable rate lengthens).
        """
        n_held, where = present - bad_from, f"{self.name}#{bad_from}"
        cut = whole is False  # a file that ends inside its RIFF chunk or Segment: cut for certain
        if whole and not n_held and Path(str(self.target)).suffix.lower() != ".avi":
            return  # a whole MKV or WebM: its count is estimated from a duration (audio's too)
        # a damaged frame's read may take the next frame's packet with it, or a damaged chunk
        # header hide a frame (MJPEG in AVI): the reads then end short of a whole file's count
        lost = 0 < claimed - present <= corrupt_before
        if (cut and not n_held) or clock.ended_early(present, claimed, n_held):
            cause = "truncated video?"
            if whole:  # its RIFF chunks or Segment end where the file does: not cut
                cause = "the file is whole: " + (
                    "a frame lost with the corrupt ones before it?" if lost else "frames lost to damage?"
                )
            elif lost and not cut:
                cause = "truncated video, or a frame lost with the corrupt ones before it?"
            if index < claimed:  # the reads gave up within the claimed frames: a long corrupt stretch?
                many = f"{MAX_UNDECODABLE_FRAMES} corrupt frames in a row"
                reason = (
                    f"the file is whole: {many}, or a frame count too high?"
                    if whole
                    else f"truncated video, or {many}?"
                )
                why = (
                    f"frames {bad_from} to {index - 1} of a claimed {claimed} could not be decoded ({reason})"
                )
            else:
                why = f"frame {bad_from} of a claimed {claimed} could not be decoded ({cause})"
            yield Frame(bad_from, clock.next_s(), where, None, f"{why}; stopping there")
        elif n_held and cut:
            # Held frames, then the end a frame or two short of the count, in a cut file: the
            # frames after the held ones are lost as well (a cut through a frame's header
            # holds that part)
            why = (
                f"frames {bad_from} to {claimed - 1} of a claimed {claimed} could not be decoded "
                "(corrupt, or truncated video?)"
            )
            yield Frame(bad_from, clock.next_s(), where, None, why)
        elif n_held:  # a count may be a frame or two high: none named past the file's own
            which = f"frame {bad_from}" if n_held == 1 else f"frames {bad_from} to {present - 1}"
            cause = "corrupt?" if whole else "corrupt, or truncated video?"
            why = (
                f"{which} could not be decoded, and the video ends there, short of a claimed "
                f"{claimed} frames ({cause})"
            )
            yield Frame(bad_from, clock.next_s(), where, None, why)


def _wants_any(first: int, end: int, stride: int) -> bool:
    """Whether ``--stride`` measures any frame from ``first`` to ``end - 1`` (a multiple of *stride*).

    Examples
    --------
    >>> _wants_any(5, 8, 4), _wants_any(5, 9, 4), _wants_any(8, 8, 4)
    (False, True, False)
    """
    return -(-first // stride) * stride < end


def _undecodable(name: str, first: int, end: int, clock: FrameClock, at_end: bool = False) -> Frame:
    """The failed item for frames ``first`` to ``end - 1`` of a video, which could not be decoded.

    *at_end*: the file ends after them, maybe partway into the last (a cut
    through its header leaves that part, which fails as a corrupt frame does).
    """
    which = f"frame {first}" if end - first == 1 else f"frames {first} to {end - 1}"
    cause = "corrupt?"
    if at_end:
        cause = "corrupt, or the file ends partway into " + (
            "it?" if end - first == 1 else f"frame {end - 1}?"
        )
    return Frame(first, clock.next_s(), f"{name}#{first}", None, f"{which} could not be decoded ({cause})")


def _is_dir(entry: Path) -> bool:
    """Whether a folder's *entry* is a folder (or a link to one).

    Raises the ``OSError`` when the folder itself refuses the look (read
    permission without search permission); an entry that is a link into a
    place that refuses it is not a folder, but an item its reader names.
    """
    try:
        return entry.is_dir()
    except OSError:
        entry.lstat()  # raises when the folder holding the entry refuses the look
        return False


def images_in(folder: Path) -> tuple[Path, ...]:
    """The entries of *folder* named like images (by suffix, :data:`IMAGE_SUFFIXES`), sorted by name.

    Every entry but a sub-folder is one: a dangling link, a FIFO or a device
    named like an image is an item of the batch that its reader reports
    (``no such file``, ``not a regular file (a FIFO or a device?)``), not
    left out in silence. The readers do not open what is not a regular file,
    so that a FIFO in a folder cannot hang the batch.

    Parameters
    ----------
    folder : pathlib.Path
        An existing folder; its sub-folders (and links to folders) are not
        images, whatever their names end in, and are not searched.

    Returns
    -------
    tuple of pathlib.Path
        At least one path.

    Raises
    ------
    CamrangeError
        When it holds none, naming the suffixes looked for, or cannot be
        listed or looked into (``cannot read folder F: Permission denied``).
    """
    try:
        entries = list(folder.iterdir())
        paths = tuple(sorted(p for p in entries if p.suffix.lower() in IMAGE_SUFFIXES and not _is_dir(p)))
    except OSError as exc:  # no permission to list it, or to look at what it lists
        raise CamrangeError(f"cannot read folder {folder}: {exc.strerror or exc}") from exc
    if not paths:
        looked = ", ".join(sorted(IMAGE_SUFFIXES))
        raise CamrangeError(f"no images in folder {folder} (looked for {looked})")
    return paths


def _open_stream(url: str) -> FrameSource:
    """A network URL: a live stream (kind ``"camera"``), or a video file when it has a length."""
    name = redact_url(url)
    cap = _capture(url, network=True)
    if not cap.isOpened():
        raise CamrangeError(
            f"cannot open stream {name} (unreachable, refused, not a video, or nothing within "
            f"{STREAM_OPEN_TIMEOUT_MS // 1000} s?)"
        )
    n = cap.get(cv2.CAP_PROP_FRAME_COUNT)
    fps = float(cap.get(cv2.CAP_PROP_FPS))
    kind, count = ("video", int(n)) if 0 < n < 2**53 else ("camera", None)  # a file served: every frame
    return _Video(kind, name, count, fps or 30.0, url, network=True, opened=_Opened(cap))


#: The image rates a folder may be given (images per second): from one image in about 12 days (a
#: time-lapse; 1e-100 overflowed the tracker's filter) to a high-speed camera's.
MIN_FOLDER_FPS, MAX_FOLDER_FPS = 1e-6, 100_000.0


def _check_fps(fps: object) -> float:
    """*fps* as a float within [:data:`MIN_FOLDER_FPS`, :data:`MAX_FOLDER_FPS`], or the error naming it."""
    fps = plain_number(fps)
    wanted = f"a number of images per second from {MIN_FOLDER_FPS:g} to {MAX_FOLDER_FPS:g}"
    if not is_real_number(fps):
        raise TypeError(f"fps must be {wanted}, got {type(fps).__name__} {fps!r}")
    try:
        value = float(fps)
    except OverflowError:  # an int beyond a float
        value = math.inf
    if not MIN_FOLDER_FPS <= value <= MAX_FOLDER_FPS:  # NaN fails too
        raise CamrangeError(f"fps must be {wanted}, got {value:g}")
    return value


def open_source(spec: str | Path, stride: int = 1, fps: float | None = None) -> FrameSource:
    """Open an image, a folder of images, a video file, ``camera:N`` or a stream URL.

    Parameters
    ----------
    spec : str or Path
        The ``INPUT`` of ``camrange measure``. A URL of one of
        :data:`STREAM_SCHEMES` (``rtsp://``, ``http://``, ...) is opened through
        FFmpeg with timeouts: a live stream (no frame count) is a camera, a file
        served over the network a video. A password in it is shown as ``***``.
    stride : int
        Video files and folders: every *stride*-th frame or image (``>= 1``),
        keeping its index and time; the source's ``fps`` and ``n_frames`` are
        then those of the frames it yields. The frames between are decoded
        (a video's next frames may depend on them) but not converted.
    fps : float, optional
        A folder of images only: the rate they were taken at (images per
        second, a sequence's; KITTI's are 10), which gives each frame its time
        (s; :func:`_frame_numbers`: by the images' frame numbers where their
        names are numbers, else by their places), and so the tracker's closing
        speeds and times to contact. Without it a folder's frames have no time
        (NaN). Videos, cameras and streams carry their own times.

    Raises
    ------
    CamrangeError
        The input does not exist (``cannot read image F: no such file`` for an
        image's name), is not a regular file (``/dev/null``), has an unknown
        type, is an empty folder, or a video/camera/stream that cannot be opened; a *stride* below 1, or
        above 1 for a live camera (its newest frame is measured anyway); an *fps*
        outside [:data:`MIN_FOLDER_FPS`, :data:`MAX_FOLDER_FPS`], or given for
        another input than a folder (``TypeError`` for one that is no number).
    """
    if stride < 1:
        raise CamrangeError(f"stride must be at least 1, got {stride}")
    if fps is not None:
        fps = _check_fps(fps)
    source = _open(spec)
    if fps is not None:
        if source.kind != "folder":
            what = (
                "an image, which has no time to give"
                if source.kind == "image"
                else f"a {source.kind}, which carries its own times"
            )
            raise CamrangeError(f"fps is for a folder of images: {source.name} is {what}")
        source = replace(source, fps=float(fps))
    if stride == 1 or source.kind == "image":
        return source
    if source.kind == "camera":
        raise CamrangeError(
            f"{source.name}: a stride is for video files and folders; a live camera's newest frame "
            "is measured, whatever the pipeline's speed"
        )
    n = None if source.n_frames is None else -(-source.n_frames // stride)
    fps = source.fps / stride if math.isfinite(source.fps) else source.fps
    if isinstance(source, _Video):
        return replace(source, n_frames=n, fps=fps, stride=stride, claimed_frames=source.n_frames)
    assert isinstance(source, _Images)
    return replace(source, n_frames=n, fps=fps, stride=stride)


def _open(spec: str | Path) -> FrameSource:
    text = str(spec)
    scheme = text.partition("://")[0].lower() if "://" in text else ""
    if scheme in STREAM_SCHEMES:
        return _open_stream(text)
    match = re.fullmatch(r"camera:(\d+)", text, re.ASCII)
    if match:
        if len(match.group(1)) > 4:  # OpenCV takes an int32 index; /dev/video numbers are small
            raise CamrangeError(f"cannot open camera {match.group(1)[:12]}: a camera index is 0 to 9999")
        cap = cv2.VideoCapture(int(match.group(1)))
        if not cap.isOpened():
            raise CamrangeError(f"cannot open camera {match.group(1)} (no such device here?)")
        fps = cap.get(cv2.CAP_PROP_FPS)
        return _Video("camera", text, None, fps or 30.0, int(match.group(1)), opened=_Opened(cap))
    path = Path(text)
    suffix = path.suffix.lower()
    mode, refusal = look(path)
    if mode is None:  # an image or a video is named as svf and convert name it; else what it is not
        # missing, or a folder on the way refuses the look
        reason = "no such file" if refusal is None else refusal.strerror or str(refusal)
        if suffix in IMAGE_SUFFIXES:
            raise CamrangeError(f"cannot read image {path}: {reason}") from refusal
        if suffix in VIDEO_SUFFIXES:
            raise CamrangeError(f"cannot open video {path}: {reason}") from refusal
        said = f"input not found: {path}" if refusal is None else f"cannot read input {path}: {reason}"
        raise CamrangeError(said) from refusal
    if stat.S_ISDIR(mode):
        paths = images_in(path)
        return _Images("folder", str(path), len(paths), math.nan, paths)
    if suffix in IMAGE_SUFFIXES:
        return _Images("image", str(path), 1, math.nan, (path,))
    if suffix in VIDEO_SUFFIXES:
        cap = cv2.VideoCapture(str(path))
        if not cap.isOpened():
            raise CamrangeError(f"cannot open video {path} (not a video, or a codec this OpenCV lacks)")
        n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
        fps = float(cap.get(cv2.CAP_PROP_FPS))
        codec = _codec(cap)
        whole, cut_frame = video_end(path, n if n > 0 else None, codec)
        return _Video(
            "video",
            str(path),
            n if n > 0 else None,
            fps or 30.0,
            str(path),
            whole=whole,
            cut_frame=cut_frame,
            reorders=codec not in MJPEG_FOURCCS,
            opened=_Opened(cap),
        )
    if not path.is_file():  # /dev/null, /dev/video0, a FIFO: not read
        raise CamrangeError(
            f"cannot read input {path}: {imagefiles.why_unreadable(path)}; "
            "give an image, a folder, a video or camera:N"
        )
    raise CamrangeError(
        f"unknown input type {path.suffix!r} for {path}: give an image, a folder, a video or camera:N"
    )
