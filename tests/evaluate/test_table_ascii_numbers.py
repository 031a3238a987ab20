"""Numbers in tables and label files are ASCII numbers: Python's ``float()`` takes more.

``float("1_0")`` is 10 (PEP 515 underscores) and ``float("١٢")`` is 12 (Arabic-Indic
digits); ``eval table`` and the YOLO label reader used to read such cells so.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from camrange.detect.labels import read_yolo_txt
from camrange.errors import CamrangeError


@pytest.mark.parametrize("cell", ["1_0", "١٢", "１２", "0x10", "1e", "--1"])
def test_a_cell_that_is_no_ascii_number_is_refused(cli, tmp_path, cell):
    path = tmp_path / "r.csv"
    path.write_text(f"truth,est\n2,2.2\n4,{cell}\n", encoding="utf-8")
    code, out, err = cli("eval", "table", path, "--truth", "truth", "--estimate", "est")
    assert code == 2 and out == ""
    assert err == f"camrange: error: {path}:3: column 'est': {cell!r} is not a number\n"


@pytest.mark.parametrize("cell", ["10", "+10", "1e1", "10.", ".5e1", "1E+1"])
def test_ascii_numbers_still_read(cli, tmp_path, cell):
    path = tmp_path / "r.csv"
    path.write_text(f"truth,est\n10,{cell}\n", encoding="utf-8")
    code, out, err = cli("eval", "table", path, "--truth", "truth", "--estimate", "est", "--json")
    assert code == 0 and err == "", err
    assert json.loads(out)["mape_pct"] == pytest.approx(0.0 if cell != ".5e1" else 50.0)


def test_a_yolo_label_field_that_is_no_ascii_number_is_refused(tmp_path):
    path: Path = tmp_path / "a.txt"
    path.write_text("0 0.5 0.5 0_1 0.1\n", encoding="utf-8")  # float() read 0_1 as 1
    with pytest.raises(CamrangeError, match=r"a\.txt:1: w '0_1' is not a number"):
        read_yolo_txt(path, (640, 480))


def test_a_long_cell_is_shown_shortened(cli, tmp_path):
    """A 400-digit cell was echoed whole on the one line (sweep 12)."""
    path = tmp_path / "r.csv"
    path.write_text(f"truth,est\n2,{'9' * 400}x\n", encoding="utf-8")
    code, _, err = cli("eval", "table", path, "--truth", "truth", "--estimate", "est")
    shown = "'9999999999999999'... (401 characters)"
    assert code == 2 and err == f"camrange: error: {path}:2: column 'est': {shown} is not a number\n"


def test_a_long_label_field_is_shown_shortened(tmp_path):
    path = tmp_path / "a.txt"
    path.write_text(f"0 0.5 0.5 {'1' * 500}x 0.1\n", encoding="utf-8")
    shown = r"'1111111111111111'\.\.\. \(501 characters\)"
    with pytest.raises(CamrangeError, match=rf"a\.txt:1: w {shown} is not a number$"):
        read_yolo_txt(path, (640, 480))


@pytest.mark.parametrize(
    ("args", "name", "reason"),
    [
        (("eval", "table", "{p}", "--truth", "a", "--estimate", "b"), "nope.csv", "no such file"),
        (("calibrate", "focal", "{p}", "--object-height-m", "1"), "nope.csv", "no such file"),
        (("calibrate", "focal", "{p}", "--object-height-m", "1"), "", "a folder, not a file"),
        (("calibrate", "markers", "--vertical", "{p}"), "nope.csv", "no such file"),
    ],
)
def test_a_missing_table_is_said_in_camranges_words(cli, tmp_path, args, name, reason):
    """It was the system's "No such file or directory" / "Is a directory" (sweep 12)."""
    path = tmp_path / name if name else tmp_path
    code, _, err = cli(*(a.format(p=path) for a in args))
    assert code == 2 and err == f"camrange: error: cannot read {path}: {reason}\n"
