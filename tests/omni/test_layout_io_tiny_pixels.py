"""A corners CSV's pixel too small to be told from 0 is refused, as tables and label files refuse it.

Before: ``u`` or ``v`` of ``1e-400`` (a float makes it 0.0) was read as pixel
0 in silence, where ``read_columns``, the label files and every JSON input
said ``'1e-400' is too small to be told from 0``. A 0 written as one
(``0``, ``0.0``, ``0e-400``) is a pixel like any other.
"""

from __future__ import annotations

import pytest

from camrange.errors import CamrangeError
from camrange.omni.layout_io import read_boundaries, read_boundary_csv

ZEROS_1 = "0." + "0" * 400 + "1"  # 1e-401 without an exponent


@pytest.mark.parametrize(
    ("row", "message"),
    [
        ("1e-400,300,floor", "u '1e-400' is too small to be told from 0"),
        ("10, -2E-324 ,floor", "v '-2E-324' is too small to be told from 0"),
        (f"{ZEROS_1},300,ceiling", "u '0.00000000000000'...'0000000000000001' (403 characters) is too small"),
    ],
)
def test_a_pixel_too_small_for_a_float_is_refused_by_its_line(tmp_path, row, message):
    path = tmp_path / "corners.csv"
    path.write_text(f"u,v,kind\n\n{row}\n")
    with pytest.raises(CamrangeError) as info:
        read_boundaries(path, 1024, 512)
    assert str(info.value).startswith(f"{path}:3: {message}")


def test_a_zero_written_so_is_read(tmp_path):
    path = tmp_path / "corners.csv"
    path.write_text("u,v,kind\n0e-400,300,floor\n0.0,-0.0,ceiling\n5e-324,300,floor\n")
    b = read_boundary_csv(path, 1024, 512)
    assert b.floor_uv.tolist() == [[0.0, 300.0], [5e-324, 300.0]]  # 5e-324: the smallest float, read
    assert b.ceiling_uv.tolist() == [[0.0, 0.0]]


@pytest.mark.parametrize(
    ("row", "message"),
    [
        ("1e999,300,floor", "u '1e999' is not a finite number"),  # was "pixel (inf, 300.0) is outside"
        ("10,-inf,ceiling", "v '-inf' is not a finite number"),
        ("NaN,300,floor", "u 'NaN' is not a finite number"),
    ],
)
def test_a_pixel_beyond_a_float_or_nan_is_said_as_written(tmp_path, row, message):
    """As ``eval table`` says a cell (``column 'gt': 'nan' is not a finite number``)."""
    path = tmp_path / "corners.csv"
    path.write_text(f"u,v,kind\n{row}\n")
    with pytest.raises(CamrangeError) as info:
        read_boundaries(path, 1024, 512)
    assert str(info.value) == f"{path}:2: {message}"
