"""``camrange paper vsvf-tables``: rows that would be read as wrong numbers are refused, named by line.

The edits are made to copies of shared/data/paper (Table 2: 27 shots of zone
1 on lines 2-28 and later zones after; Table 5: zones 1-7 on lines 2-8), so
each case is one changed line of the paper's own tables.
"""

from __future__ import annotations

import shutil
from collections.abc import Callable
from pathlib import Path

import pytest

from tests.conftest import data_path

TABLE2 = "vsvf_table2_image_processing_estimates.csv"
TABLE5 = "vsvf_table4_5_zones.csv"


def _lines(text: str, edit: Callable[[list[str]], list[str]]) -> str:
    return "\n".join(edit(text.splitlines())) + "\n"


@pytest.mark.data
@pytest.mark.parametrize(
    ("table", "edit", "message"),
    [
        # a zone-4 shot on line 12 given zone 1.5: it was zone 1 (n 27 -> 28, mean 0.754 -> 0.825 m)
        (
            TABLE2,
            lambda ls: [*ls[:11], "1.5" + ls[11][1:], *ls[12:]],
            ":12: column 'zone' must be a whole number, got '1.5'",
        ),
        (
            TABLE2,
            lambda ls: [*ls[:11], "4,2.5" + ls[11][3:], *ls[12:]],
            ":12: column 'shot' must be a whole number",
        ),
        # 6 cells under the 4-cell header: the extra ones were ignored (zone 3 n 24 -> 25)
        (
            TABLE2,
            lambda ls: [*ls[:8], "3,9,1,2,5,6", *ls[8:]],
            ":9: expected 4 cells like the header (zone, shot, estimated_width_m, estimated_height_m), got 6",
        ),
        (TABLE2, lambda ls: [*ls[:8], "3,9", *ls[8:]], ":9: expected 4 cells like the header"),
        # zone 1 twice in Table 5, another true width: the last was kept (se 0.048 -> 0.098)
        (
            TABLE5,
            lambda ls: [*ls, ls[1].replace("1,0.85,", "1,0.95,", 1)],
            ":9: zone 1 is given more than once (lines 2 and 9)",
        ),
        # zone 1 shot 1 twice in Table 2: it was a 28th shot
        (TABLE2, lambda ls: [*ls, ls[1]], "zone 1 shot 1 is given more than once (lines 2 and "),
        # float() read "1_0" as zone 10 and Arabic-Indic digits as numbers (sweep 12, finding 5)
        (TABLE2, lambda ls: [*ls[:11], "1_0" + ls[11][1:], *ls[12:]], ":12: column 'zone' is not a number"),
        (TABLE2, lambda ls: [*ls[:11], "\u0664" + ls[11][1:], *ls[12:]], ":12: column 'zone' is not a"),
    ],
)
def test_rows_read_as_wrong_numbers_are_refused(cli, tmp_path: Path, table, edit, message):
    """All of these exited 0 with figures computed from the wrong rows (sweep 11, finding 3)."""
    folder = tmp_path / "paper"
    shutil.copytree(data_path("paper"), folder)
    path = folder / table
    path.write_text(_lines(path.read_text(encoding="utf-8"), edit), encoding="utf-8")
    code, out, err = cli("paper", "vsvf-tables", "--data", folder)
    assert code == 2 and out == "" and len(err.splitlines()) == 1, err
    assert err.startswith(f"camrange: error: {path}:") and message in err


@pytest.mark.data
@pytest.mark.parametrize(
    ("table", "edit", "message"),
    [
        # the quote opened on line 9 took the rest of the file into one cell: ':134: ... '1.0\n1,2,...'
        (
            TABLE2,
            lambda ls: [*ls[:8], '3,9,"1.0', *ls[8:]],
            ':9: a quote (") opens a cell that does not end on its line',
        ),
        (
            TABLE2,
            lambda ls: [*ls, '3,9,"1.0,2.0'],
            ': a quote (") opens a cell that does not end on its line',
        ),
        # a short row said "is not a number: None"
        (
            TABLE2,
            lambda ls: [*ls[:8], "3,9", *ls[8:]],
            ":9: expected 4 cells like the header (zone, shot, estimated_width_m, estimated_height_m), got 2",
        ),
        # an empty cell said "is not a number: ''"
        (
            TABLE5,
            lambda ls: [*ls[:3], ls[3].replace(",0.041208,", ",,", 1), *ls[4:]],
            ":4: column 'vsvf' is empty",
        ),
        # a cell of 3000 characters is not echoed whole
        (
            TABLE2,
            lambda ls: [ls[0], "1,1," + "7" * 3000 + "x,3.1", *ls[2:]],
            ":2: column 'estimated_width_m' is not a number: '7777777777777777'... (3001 characters)",
        ),
        # 1e-400 was read as a width of 0.0 in silence
        (
            TABLE2,
            lambda ls: [ls[0], "1,1,1e-400,3.1", *ls[2:]],
            ":2: column 'estimated_width_m' is too small to be told from 0, got '1e-400'",
        ),
        # Table 5 has 14 columns: the header is shortened in the message
        (
            TABLE5,
            lambda ls: [ls[0], ls[1] + ",9", *ls[2:]],
            ":2: expected 14 cells like the header (zone, true_width_m, true_height_m, ..., "
            "height_standard_error), got 15",
        ),
    ],
)
def test_file_problems_are_said_as_eval_table_says_them(cli, tmp_path: Path, table, edit, message):
    """One short line naming the line where the problem is (sweep 11, finding 6)."""
    folder = tmp_path / "paper"
    shutil.copytree(data_path("paper"), folder)
    path = folder / table
    path.write_text(_lines(path.read_text(encoding="utf-8"), edit), encoding="utf-8")
    code, out, err = cli("paper", "vsvf-tables", "--data", folder)
    assert code == 2 and out == "" and len(err.splitlines()) == 1, err
    assert err.startswith(f"camrange: error: {path}:") and message in err
    assert len(err) < 200 + len(str(path))


def test_read_csv_rows_keeps_dict_reader_rows_unless_strict(tmp_path: Path):
    """The layout CSV reads rows as before; strict is what vsvf-tables asks for."""
    from camrange.errors import CamrangeError
    from camrange.omni._files import read_csv_rows

    path = tmp_path / "t.csv"
    path.write_text('u,v,kind\n1,2\n1,2,floor,x\n3,"4\n5",floor\n', encoding="utf-8")
    header, rows = read_csv_rows(path)
    assert header == ["u", "v", "kind"]
    assert rows == [
        (2, {"u": "1", "v": "2", "kind": None}),
        (3, {"u": "1", "v": "2", "kind": "floor", None: ["x"]}),
        (5, {"u": "3", "v": "4\n5", "kind": "floor"}),
    ]
    with pytest.raises(CamrangeError, match=r":2: expected 3 cells like the header \(u, v, kind\), got 2"):
        read_csv_rows(path, strict=True)
