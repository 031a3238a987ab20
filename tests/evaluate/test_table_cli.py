"""``camrange eval table``: results tables, empty cells, and bad input (exit code 2, one line)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest


@pytest.fixture
def table(tmp_path):
    path = tmp_path / "r.csv"
    path.write_text("truth,est\n2,2.2\n4,\n8,6\n20,25\n,5\n", encoding="utf-8")
    return path


def test_empty_cell_is_a_missed_object(cli, table):
    code, out, err = cli(
        "eval", "table", table, "--truth", "truth", "--estimate", "est", "--json", "--range-m", "0", "10"
    )
    assert code == 0, err
    doc = json.loads(out)
    assert (doc["n_objects"], doc["n_detected"], doc["n_estimates"]) == (4, 3, 4)
    assert doc["recall"] == pytest.approx(0.75)
    assert doc["precision"] == pytest.approx(0.75)  # the row without truth is a false positive
    # |2.2-2|/2 = 0.1, |6-8|/8 = 0.25, |25-20|/20 = 0.25
    assert doc["mape_pct"] == pytest.approx(100 * 0.6 / 3)
    assert doc["mape_in_range_pct"] == pytest.approx(100 * 0.35 / 2)
    assert doc["recall_in_range"] == pytest.approx(2 / 3)
    assert doc["bins"]["20-40"]["n_objects"] == 1


def test_text_output(cli, table):
    code, out, _ = cli("eval", table, "--truth", "truth", "--estimate", "est")
    assert code == 0
    assert "3/4 detected" in out


@pytest.mark.parametrize(
    ("content", "args", "message"),
    [
        ("truth,est\n2,2\n", ("--truth", "gt", "--estimate", "est"), "missing column 'gt' (columns"),
        ("truth,est\n2,abc\n", ("--truth", "truth", "--estimate", "est"), ":2: column 'est': 'abc' is not a"),
        ("truth,est\n2,-1\n", ("--truth", "truth", "--estimate", "est"), "positive number"),
        ("truth,est\n2,1,3\n", ("--truth", "truth", "--estimate", "est"), "expected 2 cells"),
        ("", ("--truth", "truth", "--estimate", "est"), "empty file"),
        ("truth,est\n", ("--truth", "truth", "--estimate", "est"), "no data rows"),
        ("truth,est\n2,inf\n", ("--truth", "truth", "--estimate", "est"), "not a finite number"),
        # a nan truth turned the object into a false positive, silently (sweep 3)
        (
            "truth,est\n2,2\nnan,4\n",
            ("--truth", "truth", "--estimate", "est"),
            ":3: column 'truth': 'nan' is",
        ),
        (
            "truth,est\n2,2\nNaN,4\n",
            ("--truth", "truth", "--estimate", "est"),
            ":3: column 'truth': 'NaN' is",
        ),
        ("truth\nnan\n", ("--truth", "truth", "--estimate", "truth"), ":2: column 'truth': 'nan' is not a"),
        # a cell over the csv module's 131072 characters: was a traceback (_csv.Error)
        (
            "truth,est\n2,2\n" + "9" * 200_000 + ",4\n",
            ("--truth", "truth", "--estimate", "est"),
            ":3: not a valid CSV line (field larger than field limit",
        ),
        ("truth,est\n2,2\n", ("--truth", "truth", "--estimate", "est", "--range-m", "10", "0"), "LO < HI"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(cli, tmp_path, content, args, message):
    path = tmp_path / "bad.csv"
    path.write_text(content, encoding="utf-8")
    code, _, err = cli("eval", "table", path, *args)
    assert code == 2
    assert message in err
    assert len(err.strip().splitlines()) == 1
    assert "Traceback" not in err


def test_a_nan_estimate_is_still_a_missed_object_and_an_empty_truth_a_false_positive(cli, tmp_path):
    path = tmp_path / "r.csv"
    path.write_text("truth,est\n2,2.2\n4,nan\n8,N\n,5\nn/a,6\n", encoding="utf-8")
    code, out, err = cli("eval", "table", path, "--truth", "truth", "--estimate", "est", "--json")
    assert code == 0, err
    doc = json.loads(out)
    # objects 2, 4, 8 m; one estimated; two estimates without an object (empty and "n/a" truth)
    assert (doc["n_objects"], doc["n_detected"], doc["n_estimates"]) == (3, 1, 3)


def test_missing_file(cli, tmp_path):
    code, _, err = cli("eval", tmp_path / "nope.csv", "--truth", "a", "--estimate", "b")
    assert code == 2 and "nope.csv" in err and len(err.strip().splitlines()) == 1


def test_through_a_subprocess(table):
    proc = subprocess.run(
        [
            sys.executable,
            "-c",
            "import sys; from camrange.cli import main; sys.exit(main())",
            "eval",
            str(table),
            "--truth",
            "truth",
            "--estimate",
            "est",
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["n_detected"] == 3


# the spellings of a NaN that numeric code writes: numpy/Python "nan", R and Java "NaN" (R writes a
# missing value "NA"), glibc's printf "-nan", MSVC's "-nan(ind)" and, before 2015, "-1.#IND"
NAN_SPELLINGS = ["nan", "NaN", "-nan", "-NaN", "+nan", " nan ", "NAN"]
NAN_SPELLINGS += ["nan(ind)", "-nan(ind)", "1.#QNAN", "-1.#IND"]


@pytest.mark.parametrize("cell", NAN_SPELLINGS)
def test_every_spelling_of_a_nan_estimate_is_a_missed_object(cli, tmp_path, cell):
    """``nan`` was a missed object and ``-nan`` (C's printf) a refused file."""
    path = tmp_path / "r.csv"
    path.write_text(f"truth,est\n2,2.2\n4,{cell}\n8,NA\n", encoding="utf-8")
    code, out, err = cli("eval", "table", path, "--truth", "truth", "--estimate", "est", "--json")
    assert code == 0 and err == "", err
    doc = json.loads(out)
    assert (doc["n_objects"], doc["n_detected"], doc["n_estimates"]) == (3, 1, 1)


@pytest.mark.parametrize("cell", NAN_SPELLINGS)
def test_every_spelling_of_a_nan_truth_is_refused(cli, tmp_path, cell):
    path = tmp_path / "r.csv"
    path.write_text(f"truth,est\n2,2.2\n{cell},4\n", encoding="utf-8")
    code, out, err = cli("eval", "table", path, "--truth", "truth", "--estimate", "est")
    assert code == 2 and out == ""
    assert err == f"camrange: error: {path}:3: column 'truth': {cell.strip()!r} is not a finite number\n"


# 1.#INF is not finite, as inf: test_eval_folder_checks.py
@pytest.mark.parametrize("cell", ["nano", "-na", "nan(", "1.#INFX"])
def test_near_spellings_of_a_nan_are_not_numbers(cli, tmp_path, cell):
    path = tmp_path / "r.csv"
    path.write_text(f"truth,est\n2,{cell}\n", encoding="utf-8")
    code, _, err = cli("eval", "table", path, "--truth", "truth", "--estimate", "est")
    assert code == 2 and err == f"camrange: error: {path}:2: column 'est': {cell!r} is not a number\n"
