"""``camrange eval table``: a spreadsheet's ``#N/A`` is a missing value, like ``NA``, in both columns.

Excel, LibreOffice and Google Sheets write ``#N/A`` for a value not available
(``NA()``, or a lookup that found nothing: the estimate of an object the
detector missed, or the truth of a detection with no object). It was
"'#N/A' is not a number", and a row whose first cell it was read as a ``#``
comment and dropped without a word.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from camrange.evaluate.table import read_distance_columns
from camrange.tables import MISSING_CELLS, read_columns


def _summary(cli, path):
    """``eval table --json`` of *path*, which must succeed silently."""
    code, out, err = cli("eval", "table", path, "--truth", "truth", "--estimate", "est", "--json")
    assert code == 0 and err == "", err
    return json.loads(out)


def _counts(cli, path):
    doc = _summary(cli, path)
    return doc["n_objects"], doc["n_detected"], doc["n_estimates"]


@pytest.mark.parametrize("cell", ["#N/A", "#n/a", " #N/A "])
def test_na_estimate_is_a_missed_object_and_na_truth_a_false_positive(cli, tmp_path, cell):
    path = tmp_path / "r.csv"
    path.write_text(f"truth,est\n2,2.2\n4,{cell}\n8,NA\n{cell},3\n", encoding="utf-8")
    # objects: 2, 4, 8 (4 and 8 missed); estimates: 2.2 and 3 (3 matches no object)
    assert _counts(cli, path) == (3, 1, 2)
    truth, estimate = read_distance_columns(path, "truth", "est")
    assert np.isnan(truth).tolist() == [False, False, False, True]
    assert np.isnan(estimate).tolist() == [False, True, True, False]


def test_a_row_starting_with_na_is_a_row_not_a_comment(cli, tmp_path):
    """Truth first: the row "#N/A,3" was skipped as a comment (precision 1.0 instead of 0.5)."""
    path = tmp_path / "r.csv"
    path.write_text("# exported from a spreadsheet\ntruth,est\n2,2.2\n#N/A,3\n", encoding="utf-8")
    doc = _summary(cli, path)
    assert (doc["n_objects"], doc["n_detected"], doc["n_estimates"], doc["precision"]) == (1, 1, 2, 0.5)
    semicolons = tmp_path / "s.csv"  # a European spreadsheet's export
    semicolons.write_text("truth;est\n2;2,2\n#N/A;3\n", encoding="utf-8")
    assert _counts(cli, semicolons) == (1, 1, 2)


def test_other_spreadsheet_errors_are_refused_on_their_line_not_skipped(cli, tmp_path):
    """A first cell #DIV/0! was a comment too: the row vanished; now it is "not a number" on its line."""
    path = tmp_path / "r.csv"
    path.write_text("truth,est\n2,2.2\n#DIV/0!,3\n", encoding="utf-8")
    code, out, err = cli("eval", "table", path, "--truth", "truth", "--estimate", "est")
    assert code == 2 and out == ""
    assert err == f"camrange: error: {path}:3: column 'truth': '#DIV/0!' is not a number\n"


def test_comment_lines_are_still_skipped(tmp_path):
    path = tmp_path / "r.csv"
    path.write_text("#N/A marks a missing value below\n# note\na,b\n#N/A,1\n2,3\n", encoding="utf-8")
    table = read_columns(path, ["a", "b"], missing=MISSING_CELLS)
    assert table.lines.tolist() == [4, 5] and np.isnan(table["a"][0]) and table["b"].tolist() == [1.0, 3.0]
