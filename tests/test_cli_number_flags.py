"""Number flags read as written: one parser for every float flag of every command.

Typer's float made ``inf`` of a number of thousands of digits (or of ``1e999``),
so ``--height-m 1000...0`` was refused as ``got inf``, a value the user never
wrote; it also took ``1_0`` as 10, which the tables refuse. Every float flag
is now read by :func:`camrange.cli._flags.number_flag`: the value is shown
as tables and label files show a cell (:func:`camrange.tables.shown_cell`:
its first 16 characters and its length).
"""

from __future__ import annotations

import pytest
import typer.main

from camrange.cli import app, main

BIG = "1" + "0" * 400  # 1e400 written out: float() makes inf of it
BIG_SHOWN = "'1000000000000000'... (401 characters)"  # tables.shown_cell(BIG)
OUT_OF_RANGE = "is out of range (a number must be within +-1.797e308)"


def _float_flags() -> list[tuple[tuple[str, ...], str, int]]:
    """(command path, flag, number of values) of each float flag of the CLI."""
    found = []

    def walk(command, path):
        for name, sub in getattr(command, "commands", {}).items():
            walk(sub, (*path, name))
        for param in command.params:
            annotation = str(param.type_descriptor.annotation)
            if "float" in annotation and param.opts[0].startswith("--"):
                found.append((path, param.opts[0], annotation.count("float")))

    walk(typer.main.get_command(app), ())
    return found


FLOAT_FLAGS = _float_flags()


def test_the_cli_has_the_float_flags_it_is_known_for():
    flags = {(" ".join(path), flag) for path, flag, _ in FLOAT_FLAGS}
    assert {("camera new", "--height-m"), ("camera new", "--fx"), ("convert", "--pitch-deg")} <= flags
    assert ("svf", "--circle") in flags and ("synth street", "--distance-range-m") in flags
    assert len(flags) > 60  # every command's: none is left to Typer's float


def _id(value) -> str:
    return " ".join(value) if isinstance(value, tuple) else str(value)


@pytest.mark.parametrize(("path", "flag", "n"), FLOAT_FLAGS, ids=_id)
def test_a_number_of_thousands_of_digits_is_shown_as_written_by_every_float_flag(capsys, path, flag, n):
    # refused while the flags are read, before a missing option or a file is looked at
    code = main([*path, flag, *([BIG] * n)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1, err
    assert err.startswith(f"camrange: error: Invalid value for '{flag}'") and BIG_SHOWN in err, err
    assert OUT_OF_RANGE in err and "inf" not in err and BIG not in err, err


CAMERA_NEW = ("camera", "new", "--model", "pinhole", "--size", "640x480", "--fx", "500")


@pytest.mark.parametrize(
    ("value", "said"),
    [
        (BIG, f"{BIG_SHOWN} {OUT_OF_RANGE}"),
        ("-" + BIG, f"'-100000000000000'... (402 characters) {OUT_OF_RANGE}"),
        ("1e400", f"'1e400' {OUT_OF_RANGE}"),
        ("1_0", "'1_0' is not a number"),  # float() read it as 10
        ("\u0661\u0662", "'\u0661\u0662' is not a number"),  # other scripts' digits, as in a table
        ("abc", "'abc' is not a number"),  # was pydantic's "Input should be a valid number, ..."
        ("x" * 3000, "'xxxxxxxxxxxxxxxx'... (3000 characters) is not a number"),
    ],
)
def test_a_value_that_is_no_number_is_one_line_naming_the_flag_and_the_value(cli, value, said):
    code, out, err = cli(*CAMERA_NEW, "--height-m", value)
    assert code == 2 and out == ""
    assert err == (
        f"camrange: error: Invalid value for '--height-m': {said} (see 'camrange camera new --help')\n"
    )


@pytest.mark.parametrize("value", ["inf", "-inf", "nan"])
def test_an_infinity_or_nan_written_so_is_left_to_the_commands_check(cli, value):
    code, _, err = cli(*CAMERA_NEW, "--height-m", value)
    assert (
        code == 2 and err == f"camrange: error: --height-m must be a positive height in metres, got {value}\n"
    )


def test_numbers_as_tables_write_them_are_read(cli):
    import json

    code, out, err = cli(*CAMERA_NEW, "--height-m", " 1.5e0 ", "--pitch-deg", "-.5", "--roll-deg", "+2.")
    assert code == 0, err
    pose = json.loads(out)["pose"]
    assert (pose["height_m"], pose["pitch_deg"], pose["roll_deg"]) == (1.5, -0.5, 2.0)


@pytest.mark.parametrize(
    ("text", "value"),
    [("1.5", 1.5), ("-2e-3", -0.002), ("1E3", 1000.0), (3, 3.0), (2.5, 2.5), ("1e308", 1e308)],
)
def test_number_flag_reads_a_text_or_a_default(text, value):
    from camrange.cli._flags import number_flag

    assert number_flag(text) == value


def test_the_bound_said_is_below_the_value_refused():
    """``1.8e308`` is beyond a float: the bound said must not read as if it were within it."""
    import typer

    from camrange.cli._flags import number_flag

    with pytest.raises(typer.BadParameter) as refused:
        number_flag("1.8e308")
    assert refused.value.message == "'1.8e308' is out of range (a number must be within +-1.797e308)"
    assert number_flag("1.797e308") == 1.797e308  # the bound said is a float


# -0 is 0: a float flag said "got -0.0" where a whole-number flag said "got 0", and wrote
# -0.0 into camera files; both now read it as 0, refused and written exactly as 0 is


@pytest.mark.parametrize("zero", ["-0", "-0.0", "-0e5", "-.0", " -0 "])
def test_a_negative_zero_is_refused_as_zero_is(cli, zero):
    code, _, refused_zero = cli(*CAMERA_NEW, "--height-m", "0")
    assert (
        code == 2
        and refused_zero == "camrange: error: --height-m must be a positive height in metres, got 0.0\n"
    )
    code, _, err = cli(*CAMERA_NEW, "--height-m", zero)
    assert code == 2 and err == refused_zero  # was "... got -0.0"


def test_a_negative_zero_is_written_as_zero(cli):
    import json

    code, out, err = cli(*CAMERA_NEW, "--height-m", "1.5", "--pitch-deg", "-0", "--roll-deg", "-0.0")
    assert code == 0, err
    assert '"pitch_deg": 0.0' in out and '"roll_deg": 0.0' in out and "-0.0" not in out  # was -0.0
    assert json.loads(out)["pose"]["pitch_deg"] == 0.0


def test_number_flag_gives_no_negative_zero():
    import math

    from camrange.cli._flags import number_flag

    assert all(math.copysign(1.0, number_flag(z)) == 1.0 for z in ("-0", "-0.0", "-0e-9", "0", "+0"))
    assert math.copysign(1.0, number_flag("-1e-300")) == -1.0  # a small negative keeps its sign
