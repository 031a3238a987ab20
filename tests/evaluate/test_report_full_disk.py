"""``eval --report`` on a full disk: the file is named, and ``objects.csv`` keeps whole lines.

It said ``camrange: error: File too large`` (or ``No space left on device``)
naming no file, and the last row of ``objects.csv`` was cut without its line
end. A full disk is ``/dev/full`` behind a link (``ENOSPC``), or a child
process under a file-size limit (``RLIMIT_FSIZE``: ``EFBIG``; ``SIGXFSZ``
ignored).
"""

from __future__ import annotations

import os
import resource
import signal
import subprocess
import sys

import pytest

needs_dev_full = pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full here")


@pytest.fixture(scope="module")
def frames(tmp_path_factory):
    from camrange.cli import main

    out = tmp_path_factory.mktemp("synth")
    assert main(["synth", "street", "--out", str(out), "--frames", "4", "--objects", "5"]) == 0
    return out


@needs_dev_full
@pytest.mark.parametrize("name", ["objects.csv", "report.md", "error_vs_distance.png"])
def test_a_full_disk_under_a_report_file_names_it(cli, frames, tmp_path, name):
    if name.endswith(".png"):
        pytest.importorskip("matplotlib", reason="the figures need camrange[plot]")
    (tmp_path / name).symlink_to("/dev/full")
    code, _, err = cli("eval", "synth", frames, "--report", tmp_path)
    assert code == 2
    assert err == f"camrange: error: {tmp_path / name}: No space left on device\n"  # was no file named


def _limited(limit: int) -> None:  # in the child, before exec: writing beyond *limit* bytes fails (EFBIG)
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (limit, resource.RLIM_INFINITY))


def test_objects_csv_cut_by_a_full_disk_keeps_whole_lines(cli, frames, tmp_path):
    whole = tmp_path / "whole"
    code, _, err = cli("eval", "synth", frames, "--report", whole)
    assert code == 0, err
    lines = (whole / "objects.csv").read_bytes().splitlines(keepends=True)
    first = lines[1].split(b",")[0]
    in_first = sum(1 for line in lines[1:] if line.split(b",")[0] == first)
    assert 2 <= in_first < len(lines) - 2  # the rows of frame 0 and more behind them
    # the limit falls in the middle of the second frame's rows
    kept = b"".join(lines[: 1 + in_first])
    limit = len(kept) + len(lines[1 + in_first]) // 2 + len(lines[2 + in_first])
    report = tmp_path / "cut"
    done = subprocess.run(
        [sys.executable, "-m", "camrange", "eval", "synth", str(frames), "--report", str(report)],
        capture_output=True,
        text=True,
        timeout=120,
        preexec_fn=lambda: _limited(limit),
    )
    # the header and the first frame's rows, whole (was cut at the limit, mid-row)
    assert (report / "objects.csv").read_bytes() == kept
    assert done.returncode == 2
    assert done.stderr == f"camrange: error: {report / 'objects.csv'}: File too large\n"  # named no file
