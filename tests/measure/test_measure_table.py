"""The single-image table keeps every header and status whole when stdout is no terminal."""

from __future__ import annotations

import json


def test_the_table_is_not_cut_to_80_columns_in_a_pipe(tmp_path, cli, monkeypatch):
    """At rich's default 80 columns the 8 columns read `distance…`, `position…`, `bearing_…`."""
    monkeypatch.delenv("COLUMNS", raising=False)
    code, _, _ = cli("synth", "street", "--out", tmp_path / "st", "--seed", "3")
    assert code == 0
    frame = json.loads((tmp_path / "st" / "street_s0003.json").read_text())
    (tmp_path / "cam.json").write_text(json.dumps(frame["camera"]))
    code, out, err = cli(
        "measure",
        tmp_path / "st" / "street_s0003.png",
        "--camera",
        tmp_path / "cam.json",
        "--detector",
        "synth:",
    )
    assert code == 0, err
    header = next(line for line in out.splitlines() if "class" in line)
    names = [cell.strip() for cell in header.strip("┃").split("┃")]
    assert names == [
        "class",
        "conf",
        "distance_m",
        "sigma_m",
        "position_m",
        "size_m",
        "bearing_deg",
        "status",
    ]
    assert "…" not in out
    assert len(out.splitlines()) >= 5  # the seed-3 street's objects, one row each
