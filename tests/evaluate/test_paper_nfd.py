"""The nfd paper's Tables 8 and 9, reproduced through the CLI.

Source: shared/papers/nfd-monocular-distance.txt, section 4.3, Table 8
(MAPE within effective distance / MAPE / recall within effective distance /
recall: YOLOv4-tiny 6.18 / 14.03 / 94.12 / 72.72 %, YOLOv4 6.24 / 16.08 /
97.06 / 96.36 %) and Table 9 (position-based 6.18 / 14.03 %, size-based
6.59 / 5.96 %), computed from its Tables 6-7
(shared/data/paper/nfd_table6_7_distance_results.csv). "Within effective
distance" = true distance < 10 m. The paper prints 40/55 = 72.727 % as 72.72.
"""

from __future__ import annotations

import json
import math

import pytest

from camrange.evaluate.paper_nfd import PAPER_TABLE_8_9, paper_table_8_9
from tests.conftest import data_path

CSV = ("paper", "nfd_table6_7_distance_results.csv")

# (column, MAPE < 10 m, MAPE all, recall < 10 m as a fraction, recall all as a fraction), the paper's counts
PAPER = [
    ("tiny_position_m", 6.18, 14.03, (32, 34), (40, 55)),
    ("v4_position_m", 6.24, 16.08, (33, 34), (53, 55)),
    ("tiny_size_m", 6.59, 5.96, (32, 34), (40, 55)),
]


@pytest.mark.data
@pytest.mark.parametrize(("column", "mape_near", "mape_all", "recall_near", "recall_all"), PAPER)
def test_tables_8_9_through_the_cli(cli, column, mape_near, mape_all, recall_near, recall_all):
    path = data_path(*CSV)
    code, out, err = cli(
        "eval",
        "table",
        path,
        "--truth",
        "ground_truth_m",
        "--estimate",
        column,
        "--range-m",
        "0",
        "10",
        "--json",
    )
    assert code == 0, err
    doc = json.loads(out)
    assert round(doc["mape_in_range_pct"], 2) == mape_near
    assert round(doc["mape_pct"], 2) == mape_all
    assert (doc["n_detected_in_range"], doc["n_objects_in_range"]) == recall_near
    assert (doc["n_detected"], doc["n_objects"]) == recall_all
    assert doc["recall_in_range"] == pytest.approx(recall_near[0] / recall_near[1])
    assert doc["recall"] == pytest.approx(recall_all[0] / recall_all[1])
    assert doc["precision"] == 1.0  # Table 8: precision 100 %


@pytest.mark.data
def test_printed_recalls_match_to_the_papers_two_decimals():
    # 94.12 and 97.06 and 96.36 are rounded, 72.72 is 72.727 truncated: within 0.01 either way
    for column, (full, near) in paper_table_8_9(data_path(*CSV)).items():
        row = PAPER_TABLE_8_9[column]
        assert abs(100 * near.recall - row.recall_in_range_pct) < 0.01 or math.isnan(row.recall_in_range_pct)
        assert abs(100 * full.recall - row.recall_pct) < 0.01 or math.isnan(row.recall_pct)
        assert round(near.mape_pct, 2) == row.mape_in_range_pct
        assert round(full.mape_pct, 2) == row.mape_pct


@pytest.mark.data
def test_bare_eval_form_is_eval_table(cli):
    path = data_path(*CSV)
    args = (path, "--truth", "ground_truth_m", "--estimate", "v4_position_m", "--json")
    code, out, _ = cli("eval", *args)
    code2, out2, _ = cli("eval", "table", *args)
    assert code == code2 == 0
    assert out == out2
    assert round(json.loads(out)["mape_pct"], 2) == 16.08
