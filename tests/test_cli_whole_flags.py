"""Whole-number flags read as written: one parser for every int flag of every command.

Typer's int took any number of digits, and the command's own check echoed
them whole (``--frames must be from 1 to 100000, got 1000...0``, 401 digits
in the line); ``synth street --seed`` of 400 digits went into the frames' file
names and failed as ``could not write the images`` (the name too long for the
file system). It also took ``1_0`` as 10. Every int flag is now read by
:func:`camrange.cli._flags.whole_flag`: ASCII digits with a sign if wanted,
within a signed 64-bit integer's range (what numpy's integers and typed
languages' JSON readers hold), a value refused shown as tables show a cell
(:func:`camrange.tables.shown_cell`).
"""

from __future__ import annotations

import json
import re

import pytest
import typer
import typer.main

from camrange.cli import app, main
from camrange.cli._flags import MAX_WHOLE, whole_flag

BIG = "1" + "0" * 400  # written out: Typer's int took it, and the commands echoed it whole
BIG_SHOWN = "'1000000000000000'... (401 characters)"  # tables.shown_cell(BIG)
OUT_OF_RANGE = "is out of range (a whole number must be within +-9223372036854775807)"
NOT_DIGITS = "expected a whole number in digits, got"
assert MAX_WHOLE == 2**63 - 1 == 9223372036854775807  # int64's largest, numpy.iinfo(numpy.int64).max


def _whole_flags() -> list[tuple[tuple[str, ...], str, int]]:
    """(command path, flag, number of values) of each int flag of the CLI."""
    found = []

    def walk(command, path):
        for name, sub in getattr(command, "commands", {}).items():
            walk(sub, (*path, name))
        for param in command.params:
            ints = re.findall(r"\bint\b", str(param.type_descriptor.annotation))
            if ints and param.opts[0].startswith("--"):
                found.append((path, param.opts[0], len(ints)))

    walk(typer.main.get_command(app), ())
    return found


WHOLE_FLAGS = _whole_flags()


def test_the_cli_has_the_whole_number_flags_it_is_known_for():
    flags = {(" ".join(path), flag) for path, flag, _ in WHOLE_FLAGS}
    assert {
        ("synth street", "--frames"),
        ("synth street", "--seed"),
        ("synth corridor", "--seed"),
        ("demo", "--seed"),
        ("svf", "--rings"),
        ("svf", "--sectors"),
        ("measure", "--stride"),
        ("measure", "--selfcal-frames"),
    } <= flags
    assert len(flags) >= 14  # every command's: none is left to Typer's int


def _id(value) -> str:
    return " ".join(value) if isinstance(value, tuple) else str(value)


@pytest.mark.parametrize(("path", "flag", "n"), WHOLE_FLAGS, ids=_id)
def test_a_number_of_hundreds_of_digits_is_shown_as_written_by_every_whole_number_flag(capsys, path, flag, n):
    # refused while the flags are read, before a missing option or a file is looked at
    code = main([*path, flag, *([BIG] * n)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1, err
    assert err.startswith(f"camrange: error: Invalid value for '{flag}'") and BIG_SHOWN in err, err
    assert OUT_OF_RANGE in err and BIG not in err, err  # was the whole of it, in the command's line


def test_a_seed_of_hundreds_of_digits_is_refused_before_a_file_is_named_after_it(cli, tmp_path):
    code, _, err = cli("synth", "street", "--seed", BIG, "--out", tmp_path / "s")
    assert code == 2 and err == (
        f"camrange: error: Invalid value for '--seed': {BIG_SHOWN} {OUT_OF_RANGE} "
        "(see 'camrange synth street --help')\n"
    )  # was "could not write the images to ...": street_s1000...0.png is too long a name
    assert not (tmp_path / "s").exists()


SVF = ("svf", "no-such.png", "--circle", "1", "1", "1")


@pytest.mark.parametrize(
    ("value", "said"),
    [
        (BIG, f"{BIG_SHOWN} {OUT_OF_RANGE}"),
        ("-" + BIG, f"'-100000000000000'... (402 characters) {OUT_OF_RANGE}"),
        ("9223372036854775808", f"'9223372036854775808' {OUT_OF_RANGE}"),  # 2^63
        ("-9223372036854775808", f"'-9223372036854775808' {OUT_OF_RANGE}"),
        # each was "'1e3' is not a whole number": untrue of 1e3, 0x10, 1_0 and other scripts' 12
        ("1_0", f"{NOT_DIGITS} '1_0'"),  # Typer's int read it as 10
        ("0x10", f"{NOT_DIGITS} '0x10'"),
        ("1e3", f"{NOT_DIGITS} '1e3'"),  # as head -n 1e3, --size 1e3x480, a KITTI frame '1e3'
        ("1.5", f"{NOT_DIGITS} '1.5'"),
        ("inf", f"{NOT_DIGITS} 'inf'"),
        ("\u0661\u0662", f"{NOT_DIGITS} '\u0661\u0662'"),  # other scripts' digits
        ("\uff11", f"{NOT_DIGITS} '\uff11'"),  # a full-width 1
        ("abc", f"{NOT_DIGITS} 'abc'"),  # was pydantic's "Input should be a valid integer, ..."
        ("x" * 3000, f"{NOT_DIGITS} 'xxxxxxxxxxxxxxxx'... (3000 characters)"),
    ],
)
def test_a_value_that_is_no_whole_number_is_one_line_naming_the_flag_and_the_value(cli, value, said):
    code, out, err = cli(*SVF, "--rings", value)
    assert code == 2 and out == ""
    assert err == f"camrange: error: Invalid value for '--rings': {said} (see 'camrange svf --help')\n"


@pytest.mark.parametrize("zero", ["-0", "-00", "-0.0"])
def test_a_negative_zero_is_refused_as_zero_is_as_by_a_float_flag(cli, zero):
    code, _, err = cli(*SVF, "--rings", zero)
    assert code == 2 and err == "camrange: error: --rings must be a whole number from 1 to 3600, got 0\n"
    code, _, err = cli(
        "camera", "new", "--model", "pinhole", "--size", "64x48", "--height-m", "1", "--fx", zero
    )
    assert code == 2 and err.endswith(", got 0.0\n"), err  # a float flag said "got -0.0"


@pytest.mark.parametrize("value", ["9223372036854775807", "-9223372036854775807"])
def test_a_value_within_range_is_left_to_the_commands_check(cli, value):
    code, _, err = cli(*SVF, "--rings", value)
    assert (
        code == 2 and err == f"camrange: error: --rings must be a whole number from 1 to 3600, got {value}\n"
    )


def test_whole_numbers_as_typer_took_them_are_read(cli, tmp_path):
    args = ("synth", "street", "--out", tmp_path, "--json", "--camera", "paper")
    code, out, err = cli(*args, "--seed", "007", "--objects", " +1 ", "--frames", "2.0")
    assert code == 0, err
    frames = json.loads(out)["frames"]
    assert [(frame["seed"], frame["objects"]) for frame in frames] == [(7, 1), (8, 1)]


@pytest.mark.parametrize(
    ("text", "value"),
    [("7", 7), ("+7", 7), (" 7 ", 7), ("007", 7), ("-3", -3), ("-0", 0), ("7.0", 7), ("7.", 7), (3, 3)],
)
def test_whole_flag_reads_a_text_or_a_default(text, value):
    assert whole_flag(text) == value


def test_whole_flag_reads_exactly_where_a_float_would_round():
    assert whole_flag("9007199254740993") == 2**53 + 1  # float("9007199254740993") is 2^53
    assert whole_flag(str(MAX_WHOLE)) == MAX_WHOLE and whole_flag("0" * 500 + "5") == 5
    with pytest.raises(typer.BadParameter, match="out of range"):
        whole_flag("9" * 5000)  # never int() of it: more digits than Python converts


# --seed: each frame's seed is in its file names and its JSON, and the frames of a run take
# seed, seed + 1, ...: all of them within int64, as the parser takes a flag


def test_the_largest_seed_names_its_frame(cli, tmp_path):
    code, out, err = cli(
        "synth", "street", "--seed", MAX_WHOLE, "--objects", "1", "--out", tmp_path, "--json"
    )
    assert code == 0, err
    assert json.loads(out)["frames"][0]["seed"] == MAX_WHOLE
    assert (tmp_path / f"street_s{MAX_WHOLE}.png").is_file()
    assert json.loads((tmp_path / f"street_s{MAX_WHOLE}.json").read_text())["seed"] == MAX_WHOLE


@pytest.mark.parametrize("kind", ["street", "corridor"])
def test_frames_whose_seeds_go_beyond_the_largest_are_refused(cli, tmp_path, kind):
    seed = MAX_WHOLE - 1
    code, _, err = cli("synth", kind, "--seed", seed, "--frames", "3", "--out", tmp_path / "s")
    assert code == 2 and err == (
        f"camrange: error: --seed {seed} with --frames 3 takes seeds up to {MAX_WHOLE + 1}, "
        f"beyond the largest, {MAX_WHOLE}\n"
    )
    assert not (tmp_path / "s").exists()
