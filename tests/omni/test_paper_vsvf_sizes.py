"""``camrange paper vsvf-tables``: a width, height or mean that is not positive is refused, named."""

from __future__ import annotations

import shutil

import pytest

from tests.conftest import data_path

TABLE2 = "vsvf_table2_image_processing_estimates.csv"
TABLE5 = "vsvf_table4_5_zones.csv"


@pytest.mark.data
@pytest.mark.parametrize(
    ("table", "edit", "message"),
    [
        # the first data rows of shared/data/paper (zone 1: 0.742468 m wide, 0.85 m true width)
        (TABLE2, ("1,1,0.742468,", "1,1,-0.742468,"), ":2: column 'estimated_width_m': a size must be a "),
        (TABLE2, ("1,1,0.742468,3.195366", "1,1,0.742468,0"), ":2: column 'estimated_height_m'"),
        (TABLE5, ("1,0.85,", "1,-0.85,"), ":2: column 'true_width_m': a size must be a positive number"),
        (TABLE5, ("1,0.85,3.8,", "1,0.85,0,"), ":2: column 'true_height_m'"),
        (TABLE5, ("1.520193,0.754014,", "1.520193,-0.754014,"), ":2: column 'width_mean_m'"),
    ],
)
def test_non_positive_sizes_are_one_line_exit_2(cli, tmp_path, table, edit, message):
    """They were accepted: a -0.85 m true width gave a -188.71 % relative error and exit 0."""
    folder = tmp_path / "paper"
    shutil.copytree(data_path("paper"), folder)
    path = folder / table
    text = path.read_text(encoding="utf-8")
    assert text.count(edit[0]) == 1
    path.write_text(text.replace(edit[0], edit[1]), encoding="utf-8")
    code, out, err = cli("paper", "vsvf-tables", "--data", folder)
    assert code == 2 and out == "" and len(err.splitlines()) == 1
    assert err.startswith(f"camrange: error: {path}{message}") and "metres, got " in err


@pytest.mark.data
def test_the_papers_own_tables_still_read(cli):
    code, _, err = cli("paper", "vsvf-tables", "--data", data_path("paper"), "--json")
    assert code == 0, err
