"""MSVC's ``%f`` forms of NaN and infinity read as its ``%g`` forms do, by every reader of numbers.

The older MSVC runtime (before Visual Studio 2015) printed a NaN ``1.#QNAN``
(``1.#SNAN``, or ``-1.#IND`` for the "indefinite" NaN of 0/0) and an infinity
``1.#INF`` with ``%g``; with ``%f`` it pads them with zeros to six decimals:
``1.#QNAN0``, ``-1.#IND00``, ``1.#INF00`` (Raymond Chen, "What does -1.#IND mean?",
The Old New Thing, 2013-02-21). Old Windows tools' CSVs hold them. ``1.#QNAN0``
was "not a number" where ``1.#QNAN`` is a NaN: a missed object in an
estimate column, refused in a truth column. Every reader now takes them from
:func:`camrange.tables.read_number`: the results tables of ``eval table``,
the calibration readings, YOLO and KITTI label files, the paper's tables and
layout boundary CSVs.
"""

from __future__ import annotations

import json
import re

import pytest

from camrange.errors import CamrangeError

# printf("%f") of the older MSVC runtime, beside its %g form (a NaN in any case and with a sign)
NAN_F = ["1.#QNAN0", "-1.#QNAN0", "1.#SNAN0", "-1.#IND00", "1.#IND00", "1.#qnan0", "1.#QNAN00000"]
INF_F = ["1.#INF00", "-1.#INF00", "+1.#INF00", "1.#INF0000"]
# not what MSVC writes: still not numbers
NEAR = ["1.#QNAN5", "1.#QNANX", "1.#IND0X", "1.#INF05", "1.#QO", "1.#INF00e+000"]


@pytest.mark.parametrize("cell", NAN_F)
def test_the_f_forms_of_an_msvc_nan_are_nans(cell):
    from camrange.tables import is_nan_cell, read_number

    assert is_nan_cell(cell) and str(read_number(cell)) == "nan"


@pytest.mark.parametrize(
    ("cell", "value"), [(c, float("-inf") if c[0] == "-" else float("inf")) for c in INF_F]
)
def test_the_f_forms_of_an_msvc_infinity_are_infinities(cell, value):
    from camrange.tables import is_nan_cell, read_number

    assert read_number(cell) == value and not is_nan_cell(cell)


@pytest.mark.parametrize("cell", NEAR)
def test_near_forms_are_no_numbers(cell):
    from camrange.tables import is_nan_cell, read_number

    assert read_number(cell) is None and not is_nan_cell(cell)


def _eval_table(cli, tmp_path, truth: str, estimate: str):
    path = tmp_path / "r.csv"
    path.write_text(f"truth,est\n2,2.2\n{truth},{estimate}\n8,NA\n", encoding="utf-8")
    return path, cli("eval", "table", path, "--truth", "truth", "--estimate", "est", "--json")


@pytest.mark.parametrize("cell", NAN_F)
def test_an_f_nan_estimate_is_a_missed_object_as_the_g_form_is(cli, tmp_path, cell):
    _, (code, out, err) = _eval_table(cli, tmp_path, "4", cell)
    assert code == 0 and err == "", err  # was: "'1.#QNAN0' is not a number", exit 2
    _, (_, want, _) = _eval_table(cli, tmp_path, "4", "1.#QNAN")
    assert json.loads(out) == json.loads(want)
    assert (json.loads(out)["n_objects"], json.loads(out)["n_detected"]) == (3, 1)


@pytest.mark.parametrize("cell", NAN_F + INF_F)
def test_an_f_nan_or_infinity_truth_is_not_a_finite_number(cli, tmp_path, cell):
    path, (code, out, err) = _eval_table(cli, tmp_path, cell, "4")
    assert (code, out) == (2, "")
    assert err == f"camrange: error: {path}:3: column 'truth': {cell!r} is not a finite number\n"


@pytest.mark.parametrize("cell", INF_F)
def test_an_f_infinity_estimate_is_not_a_finite_number(cli, tmp_path, cell):
    path, (code, out, err) = _eval_table(cli, tmp_path, "4", cell)
    assert (code, out) == (2, "")
    assert err == f"camrange: error: {path}:3: column 'est': {cell!r} is not a finite number\n"


@pytest.mark.parametrize("cell", ["1.#QNAN", "1.#QNAN0", "-1.#IND00", "1.#INF00"])
def test_calibration_readings_refuse_them_as_not_finite(cli, tmp_path, cell):
    readings = tmp_path / "focal.csv"
    readings.write_text(f"distance_m,object_height_px\n2,300\n4,{cell}\n8,75\n", encoding="utf-8")
    code, _, err = cli("calibrate", "focal", readings, "--object-height-m", "1.7")
    assert code == 2
    assert (
        err == f"camrange: error: {readings}:3: column 'object_height_px': {cell!r} is not a finite number\n"
    )


@pytest.mark.parametrize("cell", ["nan", "1.#QNAN", "1.#QNAN0", "-1.#IND00", "inf", "1.#INF", "-1.#INF00"])
def test_label_files_refuse_them_as_not_finite_as_nan_and_inf(tmp_path, cell):
    """``1.#QNAN`` and ``1.#INF`` (either form) were "not a number" where ``nan`` is "not a finite number"."""
    from camrange.detect.labels.kitti import read_kitti_label
    from camrange.detect.labels.yolo import read_yolo_txt

    yolo = tmp_path / "a.txt"
    yolo.write_text(f"0 0.5 0.5 0.1 0.1\n0 {cell} 0.5 0.1 0.1\n")
    with pytest.raises(CamrangeError, match=rf"a\.txt:2: cx '{re.escape(cell)}' is not a finite number$"):
        read_yolo_txt(yolo, (640, 480))
    kitti = tmp_path / "000001.txt"
    kitti.write_text(f"Car 0 0 0 1 2 3 {cell} 1 1 1 1 1 1 1\n")
    with pytest.raises(
        CamrangeError, match=rf"000001\.txt:1: y2 '{re.escape(cell)}' is not a finite number$"
    ):
        read_kitti_label(kitti)


@pytest.mark.parametrize("cell", ["nan", "1.#QNAN0", "-1.#INF00"])
def test_the_papers_tables_refuse_them_as_not_finite(tmp_path, cell):
    from camrange.omni.paper_vsvf import read_table2

    table = tmp_path / "t2.csv"
    table.write_text(f"zone,shot,estimated_width_m,estimated_height_m\n1,1,0.7,{cell}\n", encoding="utf-8")
    with pytest.raises(
        CamrangeError, match=r"t2\.csv:2: column 'estimated_height_m' must be a finite number"
    ):
        read_table2(table)


@pytest.mark.parametrize("cell", ["nan", "1.#QNAN0", "1.#INF00"])
def test_a_boundary_csv_says_them_as_it_says_nan(tmp_path, cell):
    from camrange.omni.layout_io import read_boundary_csv

    corners = tmp_path / "b.csv"
    corners.write_text(f"u,v,kind\n10,400,floor\n{cell},400,floor\n", encoding="utf-8")
    with pytest.raises(CamrangeError) as info:  # as written (it said the pixel (nan, 400.0) was outside)
        read_boundary_csv(corners, 1024, 512)
    assert str(info.value) == f"{corners}:3: u '{cell}' is not a finite number"
