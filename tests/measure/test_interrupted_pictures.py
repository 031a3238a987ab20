"""Ctrl-C while a frame's pictures are written: summary.json counts the frame its rows hold.

The frame in flight's rows were flushed before its pictures, and counted
after them: interrupted there, ``summary.json`` said one frame (and its
objects) fewer than ``results.jsonl`` held. The picture is held up by a named
pipe that nobody reads (opening it for writing waits), so Ctrl-C comes while
the frame's pictures are written, every time.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.conftest import labelled_images

pytestmark = pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no named pipes here")


def _rows(path: Path) -> list[dict[str, object]]:
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        return []
    return [json.loads(line) for line in text.splitlines() if line.endswith("}")]


def test_summary_counts_the_interrupted_frame_whose_rows_are_written(tmp_path):
    camera, images, labels, out = labelled_images(tmp_path, "abc")
    (out / "annotated").mkdir(parents=True)
    os.mkfifo(out / "annotated" / "b.png")  # frame 1's picture: writing it waits for a reader
    args = [sys.executable, "-m", "camrange", "measure", str(images), "--camera", str(camera)]
    child = subprocess.Popen(
        [*args, "--detector", f"labels:{labels}", "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 60
        while len({r["frame"] for r in _rows(out / "results.jsonl")}) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(0.3)  # frame 1's rows are flushed: its annotated picture waits on the pipe
        child.send_signal(signal.SIGINT)
        _, err = child.communicate(timeout=60)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert child.returncode == 130, err
    rows = _rows(out / "results.jsonl")
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert {r["frame"] for r in rows} == {0, 1}
    assert (summary["n_frames"], summary["n_objects"]) == (2, len(rows)) == (2, 2)  # were (1, 1)
    assert summary["interrupted"] is True
    assert not (out / "birdseye" / "b.png").exists()  # the frame in flight lacks its pictures
    assert sorted(os.listdir(out / "birdseye")) == ["a.png"]  # whole ones, no temporary file left
