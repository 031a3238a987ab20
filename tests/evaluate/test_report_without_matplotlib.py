"""``eval kitti|synth --report`` without the ``plot`` extra is refused before any work, as ``svf
--polar-picture`` is: it used to write part of the report, print no metrics and exit 2."""

from __future__ import annotations

import sys

import pytest


@pytest.fixture(scope="module")
def frames(tmp_path_factory):
    from camrange.cli import main

    out = tmp_path_factory.mktemp("synth")
    assert main(["synth", "street", "--out", str(out), "--frames", "1", "--objects", "2"]) == 0
    return out


def test_report_without_matplotlib_is_refused_before_the_work(cli, frames, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # not importable, as without the plot extra
    report = tmp_path / "report"
    code, out, err = cli("eval", "synth", frames, "--report", report)
    assert code == 2 and out == ""
    assert err.splitlines() == [
        "camrange: error: --report (its figures) needs the 'matplotlib' package: pip install 'camrange[plot]'"
    ]
    assert not report.exists()  # nothing half written


def test_without_report_matplotlib_is_not_needed(cli, frames, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    code, out, err = cli("eval", "synth", frames)
    assert code == 0 and err == ""
    assert out.startswith("synth: 2 objects in 1 frames") and "AbsRel" in out
