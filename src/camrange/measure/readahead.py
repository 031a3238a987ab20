"""Read frames ahead on a second thread, in the gaps between inferences.

onnxruntime already uses every core during an inference, so decoding the next
frame at the same time only takes cores away from it. Between inferences,
though, the pipeline is serial Python (box decoding, NMS, distances, tracking,
rows) and the other core idles. :class:`ReadAhead` decodes there: its worker
reads up to ``depth`` items ahead, and :meth:`ReadAhead.paused` holds it back
(waiting for a read already in flight) while the caller's block, the
inference, runs.

Once the caller has paused, reads are paced by the pauses: each pause that ends
lets the worker read one more item. That read then starts at the beginning of
the serial window (the post-processing) instead of whenever the consumer takes
an item (just before the next inference), where it would hold that inference
up. OpenCV releases the GIL while it decodes, so the read really runs beside
the Python work; the end of a pause hands the GIL to the woken worker
(``time.sleep(0)``), so that its read starts at once instead of at the caller's
next blocking call.

After its first read the worker is pinned to one CPU, the last one the
process may use (Linux; threads that first read starts, such as FFmpeg's
decoder threads, keep every CPU). Unpinned, the scheduler often woke it on the
consumer's CPU, and the consumer then queued behind the decode for about
1.5 ms (10-18 % of the windows between inferences on 640x480 MJPG video, 3 %
pinned; the p90 window fell from 3.0 to 2.2-2.5 ms). The inference is not
affected: the worker is held back while it runs.
"""

from __future__ import annotations

import os
import threading
import time
from collections import deque
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Generic, TypeVar

__all__ = ["ReadAhead"]

T = TypeVar("T")

_END = object()


def _pin_to_last_cpu() -> None:
    """Pin the calling thread to the last CPU the process may use (two or more; Linux)."""
    getaffinity = getattr(os, "sched_getaffinity", None)
    setaffinity = getattr(os, "sched_setaffinity", None)
    if getaffinity is None or setaffinity is None:
        return
    try:
        allowed = getaffinity(0)
        if len(allowed) >= 2:
            setaffinity(0, {max(allowed)})  # pid 0: this thread only
    except OSError:  # a sandbox that forbids it: unpinned, only slower
        pass


class _Failure:
    def __init__(self, exc: BaseException) -> None:
        self.exc = exc


class ReadAhead(Generic[T]):
    """An iterator that produces the items of *items* from a worker thread, ahead of use.

    Parameters
    ----------
    items : iterator
        Consumed only by the worker thread (a generator is not thread-safe).
    depth : int
        How many read items may wait ahead of the consumer (>= 1).
    pin : bool
        After the first read, pin the worker thread to the last CPU the process
        may use, when it may use two or more (Linux; elsewhere a no-op).

    Notes
    -----
    An exception raised by *items* is raised by ``next()`` in the consumer, in
    order, and ends the iteration. When the consumer waits for an item, the
    worker reads it whatever the pacing, so a loop that skips its pause (an
    item it cannot use) never stalls. :meth:`close` (also on leaving a ``with``
    block) stops the worker after its read in flight and closes *items*, so a
    generator's ``finally`` (releasing a video capture) runs.

    Examples
    --------
    >>> with ReadAhead(iter(range(3))) as frames:
    ...     for x in frames:
    ...         with frames.paused():  # no read runs beside this block
    ...             pass
    >>> list(ReadAhead(iter("ab")))
    ['a', 'b']
    """

    def __init__(self, items: Iterator[T], depth: int = 2, pin: bool = True) -> None:
        if depth < 1:
            raise ValueError(f"depth must be >= 1, got {depth}")
        self._items = items
        self._depth = int(depth)
        self._ready: deque[object] = deque()
        self._cond = threading.Condition()
        self._paused = False
        self._busy = False
        self._closed = False
        self._paced = False  # set by the first pause: from then on one read per pause ended
        self._credit = self._depth
        self._waiting = False  # the consumer waits in next()
        self._pin = pin
        self._worker = threading.Thread(target=self._run, name="camrange-readahead", daemon=True)
        self._worker.start()

    def _may_read(self) -> bool:
        if self._closed:
            return True
        if self._paused or len(self._ready) >= self._depth:
            return False
        return not self._paced or self._credit > 0 or self._waiting

    def _run(self) -> None:
        # pinned after its first read: threads that read starts (FFmpeg's decoder
        # threads, OpenCV's pool) inherit the affinity of the thread that starts them
        pin_pending = self._pin
        while True:
            with self._cond:
                self._cond.wait_for(self._may_read)
                if self._closed:
                    return
                self._busy = True
                self._credit = max(self._credit - 1, 0)
            item: object
            try:
                item = next(self._items)
            except StopIteration:
                item = _END
            except BaseException as exc:  # handed to the consumer, raised there
                item = _Failure(exc)
            with self._cond:
                self._busy = False
                self._ready.append(item)
                self._cond.notify_all()
            if item is _END or isinstance(item, _Failure):
                return
            if pin_pending:
                _pin_to_last_cpu()
                pin_pending = False

    def __iter__(self) -> ReadAhead[T]:
        return self

    def __next__(self) -> T:
        with self._cond:
            if not self._ready:
                self._waiting = True
                self._cond.notify_all()
                self._cond.wait_for(lambda: bool(self._ready))
                self._waiting = False
            item = self._ready[0]
            if item is not _END:  # the end stays: next() keeps raising StopIteration
                self._ready.popleft()
            if isinstance(item, _Failure):  # raised once, then the end
                self._ready.appendleft(_END)
        if item is _END:
            raise StopIteration
        if isinstance(item, _Failure):
            raise item.exc
        return item  # type: ignore[return-value]

    @contextmanager
    def paused(self) -> Iterator[None]:
        """Hold reading back for the ``with`` block (after waiting for a read in flight)."""
        with self._cond:
            self._paused = self._paced = True
            self._cond.wait_for(lambda: not self._busy)
        try:
            yield
        finally:
            with self._cond:
                self._paused = False
                self._credit = min(self._credit + 1, self._depth)
                self._cond.notify_all()
            # Hand the GIL to the worker just woken: otherwise it starts its read only
            # when this thread next blocks or releases the GIL, often at the end of the
            # serial window, and the next pause waits for it (0.5 ms per frame on
            # 640x480 video, benchmarks/measure_pipeline.py).
            time.sleep(0)

    def close(self, timeout_s: float = 10.0) -> None:
        """Stop the worker (after its read in flight) and close *items*."""
        with self._cond:
            self._closed = True
            self._cond.notify_all()
        self._worker.join(timeout_s)
        close = getattr(self._items, "close", None)
        if close is not None and not self._worker.is_alive():
            close()

    def __enter__(self) -> ReadAhead[T]:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
