"""Ctrl-C, SIGTERM and SIGHUP end a real ``camrange`` process in one line, keeping what was written.

Sweep S1 (2026-12-14) found SIGTERM killing ``measure`` on the spot: no line, no
``summary.json``, its videos unplayable; Ctrl-C in every other command exiting 130
without a word (Typer turns KeyboardInterrupt into ``Exit(130)``); and Ctrl-C while
the command line loads printing a traceback. Each case runs the installed console
script in a child process and signals it once it is at work.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import pytest

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")

CAMRANGE = [sys.executable, "-m", "camrange"]


def _start(args: list[str], cwd: Path, **kwargs) -> subprocess.Popen[str]:
    env = dict(os.environ, COLUMNS="120")
    return subprocess.Popen(
        [*CAMRANGE, *args],
        cwd=cwd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        **kwargs,
    )


def _wait_for(condition, process: subprocess.Popen[str], seconds: float = 60.0) -> None:
    end = time.monotonic() + seconds
    while not condition():
        assert process.poll() is None, f"ended before the signal: {process.communicate()}"
        assert time.monotonic() < end, "the run never got going"
        time.sleep(0.02)


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    """400 copies of one noise frame (hard links) and a camera for them."""
    root = tmp_path_factory.mktemp("signals")
    frames = root / "frames"
    frames.mkdir()
    image = np.random.default_rng(0).integers(0, 256, (240, 320, 3), dtype=np.uint8)
    cv2.imwrite(str(frames / "f0000.png"), image)
    for k in range(1, 400):
        os.link(frames / "f0000.png", frames / f"f{k:04d}.png")
    camera = {
        "format": "camrange-camera/1",
        "model": "pinhole",
        "intrinsics": {"fx": 300.0, "fy": 300.0, "cx": 159.5, "cy": 119.5, "width": 320, "height": 240},
        "pose": {"height_m": 1.5, "pitch_deg": 0.0},
    }
    (root / "cam.json").write_text(json.dumps(camera))
    return root


@pytest.mark.parametrize(
    ("signum", "code", "said"),
    [(signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "terminated (SIGTERM)")],
)
def test_measure_ends_on_a_signal_as_on_ctrl_c(folder, tmp_path, signum, code, said):
    out = tmp_path / "out"
    args = ["measure", str(folder / "frames"), "--camera", str(folder / "cam.json"), "--detector", "synth:"]
    process = _start([*args, "--out", str(out)], tmp_path)
    rows = out / "results.jsonl"
    _wait_for(lambda: rows.exists() and b'"frame": 2,' in rows.read_bytes(), process)  # frames 0, 1 done
    process.send_signal(signum)
    _, err = process.communicate(timeout=60)
    assert process.returncode == code, err
    assert err.splitlines()[-1] == f"camrange: {said}; every frame before the last is written"
    summary = json.loads((out / "summary.json").read_text())  # SIGTERM wrote none
    assert summary["interrupted"] is True and summary["n_frames"] >= 1


@pytest.mark.parametrize(
    ("signum", "code", "said"),
    [
        (signal.SIGINT, 130, "interrupted"),
        (signal.SIGTERM, 143, "terminated (SIGTERM)"),
        (signal.SIGHUP, 129, "terminated (SIGHUP)"),
    ],
)
def test_other_commands_say_the_signal_in_one_line(tmp_path, signum, code, said):
    out = tmp_path / "syn"
    process = _start(["synth", "street", "--frames", "200", "--out", str(out)], tmp_path)
    _wait_for(lambda: out.is_dir() and any(out.glob("*.json")), process)
    process.send_signal(signum)
    _, err = process.communicate(timeout=60)
    assert process.returncode == code, err
    assert err == f"camrange: {said}\n"  # Ctrl-C said nothing, SIGTERM and SIGHUP killed it silently


def test_a_signal_ignored_at_start_stays_ignored(tmp_path):
    """``nohup camrange ...``: SIGHUP is ignored when camrange starts, and stays so."""
    out = tmp_path / "syn"
    process = _start(
        ["synth", "street", "--frames", "3", "--out", str(out)],
        tmp_path,
        preexec_fn=lambda: signal.signal(signal.SIGHUP, signal.SIG_IGN),
    )
    _wait_for(lambda: out.is_dir() and any(out.glob("*.json")), process)
    process.send_signal(signal.SIGHUP)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 0, err
    assert len(list(out.glob("street_*.json"))) == 3


def test_ctrl_c_while_the_command_line_loads_is_one_line(tmp_path):
    """A KeyboardInterrupt 20 ms into loading camrange.cli (about 0.5 s of imports): no traceback."""
    code = (
        "import signal, sys\n"
        "def ctrl_c(*_):\n"
        "    raise KeyboardInterrupt\n"
        "from camrange._console import main\n"
        "signal.signal(signal.SIGALRM, ctrl_c)\n"
        "signal.setitimer(signal.ITIMER_REAL, 0.02)\n"
        "sys.exit(main())\n"
    )
    run = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=60
    )
    assert (run.returncode, run.stderr) == (130, "camrange: interrupted\n")
