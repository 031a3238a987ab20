"""Every command's rich table keeps its own width when stdout is no terminal (a pipe, a file), as the
single-image ``measure`` table does (tests/measure/test_measure_table.py): at rich's default 80
columns the demo's headers wrapped (``positi… m``, ``fused err %`` on two lines)."""

from __future__ import annotations

import pytest


def _headers(out: str, first: str) -> list[str]:
    line = next(line for line in out.splitlines() if line.startswith("┃") and first in line)
    return [cell.strip() for cell in line.strip("┃").split("┃")]


@pytest.mark.parametrize("columns", [None, "", "abc", "²"])  # "²": rich's traceback (sweep S2)
def test_the_demo_tables_are_whole(cli, tmp_path, monkeypatch, columns):
    """A COLUMNS rich ignores (empty, not digits) asks for no width (it cut the tables again: sweep S1)."""
    if columns is None:
        monkeypatch.delenv("COLUMNS", raising=False)
    else:
        monkeypatch.setenv("COLUMNS", columns)
    code, out, err = cli("demo", "--out", tmp_path / "demo")
    assert code == 0, err
    assert _headers(out, "class") == [
        "#",
        "class",
        "true m",
        "position m",
        "size m",
        "fused m",
        "+- m",
        "fused err %",
        "paper pos. m",
    ]
    assert _headers(out, "method") == ["method", "all", "within range", "beyond range", "n within / beyond"]
    assert "…" not in out
    last = out.splitlines()[-1]  # one line, greppable: it wrapped after annotated.png
    assert last.startswith("recall 100% (10 detections), ") and last.endswith("results.json")


def test_columns_still_fits_the_tables_to_it(cli, tmp_path, monkeypatch):
    """``COLUMNS`` is a width asked for: rich fits the tables to it, as in a terminal."""
    monkeypatch.setenv("COLUMNS", "60")
    code, out, err = cli("demo", "--out", tmp_path / "demo")
    assert code == 0, err
    assert max(len(line) for line in out.splitlines() if line.startswith(("┃", "│"))) <= 60


def test_the_synth_table_is_whole(cli, tmp_path, monkeypatch):
    monkeypatch.delenv("COLUMNS", raising=False)
    code, out, err = cli("synth", "corridor", "--camera", "equirect", "--out", tmp_path / "s" / "deep")
    assert code == 0, err
    assert _headers(out, "frame") == ["frame", "objects", "visible", "nearest (m)", "farthest (m)"]
    assert "…" not in out
