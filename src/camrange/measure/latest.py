"""The newest frame of a live source: read it continuously on a thread, drop the stale ones.

A camera delivers frames at its own pace whether the pipeline is ready or not.
Read one frame per measurement, a pipeline slower than the camera is handed
frames that waited in a queue: the driver's (V4L2 keeps four buffers), the
socket's and FFmpeg's for a network stream. Each is then older by the queue's
length times the processing time, and older still for slower detectors; for a
navigation aid that is a distance to where an obstacle was.
:class:`LatestFrame` reads the source on its own thread as fast as the source
delivers, keeps only the newest frame, and hands that one to the consumer: a
measured frame is at most one camera interval (plus the read) old, and the
frames in between are counted as dropped. ``benchmarks/live_latency.py``
measures both ways on a local 30 fps stream.
"""

from __future__ import annotations

import threading
from collections import deque
from collections.abc import Callable, Iterator
from typing import Generic, TypeVar

from camrange.measure.readahead import _END, _Failure  # the same hand-off markers

__all__ = ["LatestFrame"]

T = TypeVar("T")

_NOTHING = object()


class LatestFrame(Generic[T]):
    """An iterator over the newest item of *items*, which a worker thread reads continuously.

    Parameters
    ----------
    items : iterator
        A live source (a camera's frames); consumed only by the worker thread.
    keep : callable, optional
        ``keep(item)`` True for items that must not be dropped (a frame that
        could not be read, whose error is to be reported). They are handed
        out in order, and a newer item never replaces them, nor they the
        newest droppable one.

    Attributes
    ----------
    n_read : int
        Items the worker has read so far.
    n_dropped : int
        Items replaced by a newer one before the consumer took them.

    Notes
    -----
    ``next()`` returns the newest item not yet returned (after any kept ones
    that came before it), waiting for one when there is none; it never returns
    an item twice. When *items* ends, the items waiting are returned first,
    then ``StopIteration``; an exception raised by *items* is raised by
    ``next()`` after them, once.
    :meth:`close` (also on leaving a ``with`` block) stops the worker after
    its read in flight and closes *items*, so a generator's ``finally``
    (releasing the capture) runs. A worker blocked longer than the timeout in
    a read (a stalled network stream) is left to finish on its own as a
    daemon thread, and *items* is then not closed by it (the capture is
    released when the generator is collected).

    Examples
    --------
    >>> with LatestFrame(iter(range(3))) as frames:
    ...     got = list(frames)
    >>> got[-1], sorted(set(got)) == got  # the newest last, none twice
    (2, True)
    """

    def __init__(self, items: Iterator[T], keep: Callable[[T], bool] | None = None) -> None:
        self._items = items
        self._keep = keep
        self._cond = threading.Condition()
        # waiting items, oldest first: kept ones, and at most one droppable one (the newest)
        self._waiting: deque[tuple[T, bool]] = deque()
        self._end: object = _NOTHING  # _END or a _Failure once the source has ended
        self._closed = False
        self.n_read = 0
        self.n_dropped = 0
        self._worker = threading.Thread(target=self._run, name="camrange-latest-frame", daemon=True)
        self._worker.start()

    def _run(self) -> None:
        while not self._closed:
            end: object = _NOTHING
            try:
                item = next(self._items)
                kept = self._keep is not None and self._keep(item)
            except StopIteration:
                end = _END
            except BaseException as exc:  # handed to the consumer, raised there
                end = _Failure(exc)
            with self._cond:
                if end is not _NOTHING:
                    self._end = end
                    self._cond.notify_all()
                    return
                if not kept:  # replaces the droppable one waiting, if any
                    n = len(self._waiting)
                    self._waiting = deque(w for w in self._waiting if w[1])
                    self.n_dropped += n - len(self._waiting)
                self._waiting.append((item, kept))
                self.n_read += 1
                self._cond.notify_all()

    def __iter__(self) -> LatestFrame[T]:
        return self

    def __next__(self) -> T:
        with self._cond:
            self._cond.wait_for(lambda: bool(self._waiting) or self._end is not _NOTHING)
            if self._waiting:
                return self._waiting.popleft()[0]
            end, self._end = self._end, _END  # a failure is raised once, then the end
        if isinstance(end, _Failure):
            raise end.exc
        raise StopIteration

    def close(self, timeout_s: float = 1.0) -> None:
        """Stop the worker (after its read in flight) and close *items*.

        A live read returns within a frame interval; one that does not (a
        stalled stream, whose read may wait for FFmpeg's timeout) is not waited
        for beyond *timeout_s*, so that Ctrl-C ends a run at once.
        """
        self._closed = True
        self._worker.join(timeout_s)
        close = getattr(self._items, "close", None)
        if close is not None and not self._worker.is_alive():
            close()

    def __enter__(self) -> LatestFrame[T]:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
