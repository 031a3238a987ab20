"""ReadAhead: order, errors, pauses (no read beside the inference), pacing, closing."""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Iterator

import pytest

from camrange.measure.readahead import ReadAhead


class Recorder:
    """Items 0..n-1, noting for each read whether the consumer was inside a pause."""

    def __init__(self, n: int, fail_at: int | None = None) -> None:
        self.n, self.fail_at = n, fail_at
        self.in_pause = False
        self.reads: list[tuple[int, bool, bool]] = []  # (item, paused at start, paused at end)
        self.closed = False
        self.produced = threading.Semaphore(0)

    def items(self) -> Iterator[int]:
        try:
            for i in range(self.n):
                start = self.in_pause
                if i == self.fail_at:
                    raise OSError(f"frame {i} unreadable")
                time.sleep(0.002)  # a decode takes time
                self.reads.append((i, start, self.in_pause))
                self.produced.release()
                yield i
        finally:
            self.closed = True


@pytest.mark.timeout(20)
def test_items_in_order_and_all_of_them():
    assert list(ReadAhead(iter(range(200)), depth=2)) == list(range(200))
    assert list(ReadAhead(iter([]))) == []


@pytest.mark.timeout(20)
def test_reads_ahead_up_to_depth_without_pauses():
    rec = Recorder(10)
    reader = ReadAhead(rec.items(), depth=3)
    assert next(reader) == 0
    for _ in range(4):  # item 0 plus three ahead
        assert rec.produced.acquire(timeout=5)
    time.sleep(0.05)
    assert len(rec.reads) == 4  # and no more: the queue is full
    reader.close()
    assert rec.closed  # the generator's finally ran


@pytest.mark.timeout(20)
def test_no_read_runs_while_paused_and_each_pause_paces_one_read():
    rec = Recorder(30)
    with ReadAhead(rec.items(), depth=3) as reader:
        got = []
        for item in reader:
            with reader.paused():
                rec.in_pause = True
                time.sleep(0.005)  # a broken pause would let the worker read here
                rec.in_pause = False
            got.append(item)
    assert got == list(range(30))
    assert all(not start and not end for _, start, end in rec.reads), rec.reads


@pytest.mark.timeout(20)
def test_a_loop_that_stops_pausing_still_gets_every_item():
    # after the first pause reads are paced by pauses; a consumer that skips them
    # (frames it cannot use) must not wait forever
    with ReadAhead(iter(range(20)), depth=2) as reader:
        first = next(reader)
        with reader.paused():
            pass
        assert [first, *reader] == list(range(20))


@pytest.mark.timeout(20)
def test_an_error_is_raised_in_order_then_the_iteration_ends():
    rec = Recorder(10, fail_at=3)
    reader = ReadAhead(rec.items(), depth=2)
    assert [next(reader) for _ in range(3)] == [0, 1, 2]
    with pytest.raises(OSError, match="frame 3 unreadable"):
        next(reader)
    with pytest.raises(StopIteration):
        next(reader)
    reader.close()


@pytest.mark.timeout(20)
def test_close_mid_iteration_stops_the_worker_and_closes_the_items():
    rec = Recorder(1000)
    reader = ReadAhead(rec.items(), depth=2)
    assert next(reader) == 0
    reader.close()
    assert rec.closed and len(rec.reads) < 10
    assert not reader._worker.is_alive()


def test_depth_must_be_positive():
    with pytest.raises(ValueError, match="depth"):
        ReadAhead(iter(()), depth=0)


def _worker_affinity(pin: bool) -> list[set[int]]:
    seen: list[set[int]] = []

    def items() -> Iterator[int]:
        for i in range(3):
            seen.append(os.sched_getaffinity(0))  # runs in the worker thread
            yield i

    assert list(ReadAhead(items(), pin=pin)) == [0, 1, 2]
    return seen


@pytest.mark.skipif(
    not hasattr(os, "sched_getaffinity") or len(os.sched_getaffinity(0)) < 2,
    reason="needs Linux thread affinity and two or more CPUs",
)
def test_worker_is_pinned_to_the_last_cpu_after_its_first_read_and_the_consumer_is_not():
    allowed = os.sched_getaffinity(0)
    try:
        os.sched_setaffinity(0, allowed)  # unchanged: only whether this sandbox allows it
    except OSError as exc:
        pytest.skip(f"thread affinity cannot be set here ({exc}); ReadAhead then runs unpinned")
    # the first read runs unpinned: threads it starts (a decoder's) inherit every CPU
    assert _worker_affinity(pin=True) == [allowed, {max(allowed)}, {max(allowed)}]
    assert _worker_affinity(pin=False) == [allowed] * 3
    assert os.sched_getaffinity(0) == allowed  # the consumer's thread keeps every CPU
