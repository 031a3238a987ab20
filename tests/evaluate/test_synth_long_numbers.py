"""``camrange eval synth`` on a frame with an integer of thousands of digits: that frame skipped, one line.

Past Python's 4300 digits the parser's ``ValueError`` (advising
``sys.set_int_max_str_digits``) and beyond a float's range an
``OverflowError`` in the field checks were tracebacks that ended the batch.
"""

from __future__ import annotations

import json

import pytest


@pytest.fixture(scope="module")
def frames(tmp_path_factory):
    from camrange.cli import main

    out = tmp_path_factory.mktemp("synth")
    assert main(["synth", "street", "--out", str(out), "--frames", "2", "--objects", "3"]) == 0
    return sorted(out.glob("*.json"))


@pytest.mark.parametrize(
    ("field", "digits", "shown"),
    [
        # said as tables say a cell (shown_cell): it was 'a number of 5001 digits', '... 400', '... 4400'
        # Python's ValueError for the whole document; an OverflowError in math.isfinite
        ("distance_m", "1" + "0" * 5000, "'1000000000000000'... (5001 characters)"),
        ("distance_m", "9" * 400, "'9999999999999999'... (400 characters)"),
        ("visible_px", "-" + "9" * 4400, "'-999999999999999'... (4401 characters)"),
    ],
)
def test_the_frame_is_skipped_naming_the_field(cli, frames, tmp_path, field, digits, shown):
    folder = tmp_path / "f"
    folder.mkdir()
    for path in frames:
        (folder / path.name).write_text(path.read_text())
    bad = folder / frames[1].name
    doc = json.loads(bad.read_text())
    k = next(i for i, o in enumerate(doc["objects"]) if o["xyxy"] is not None)
    doc["objects"][k][field] = "@long"
    bad.write_text(json.dumps(doc).replace('"@long"', digits))
    code, out, err = cli("eval", "synth", folder, "--json")
    assert code == 1, err  # the batch goes on past the bad frame, then exits 1
    result = json.loads(out)
    assert result["n_frames"] == 1 and result["n"] > 0
    reason = f"{bad}: objects[{k}].{field} is out of range, got {shown}"
    assert result["skipped"] == [{"frame": bad.stem, "reason": reason}]
    assert err == f"camrange: skipped {bad.stem}: {reason}\n"
