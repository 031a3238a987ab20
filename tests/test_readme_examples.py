"""The README's checked examples print what the README shows.

Sweeps of the README against real runs found about 30 stale claims in one
session (an output line missing a field the code had gained, figures from an
older error model). The examples that need no shared data carry a marker on
the line before their block, ``<!-- checked-example: GROUP -->``, and are run
here in the README's order, each group in a fresh working folder, with this
environment's ``camrange`` first on the ``PATH``:

- a ``console`` block: each ``$ command`` (a line ending in ``\\`` goes on on
  the next) must print exactly the lines under it, up to the next ``$``;
- an ``sh`` block followed by a ``text`` block: the script must print exactly
  the ``text`` block.

Examples that read the shared data say so in their marker,
``<!-- checked-example: GROUP, shared-data -->``: they run in a folder beside
which ``../shared/data`` is the data folder (``$CAMRANGE_DATA`` or the
repository's neighbour), so the README's paths and the outputs that echo them
are used as written, and they are skipped, with the reason, without the data.

Trailing spaces are not compared. A marked block that is neither is an error
here, so a marker cannot silently check nothing.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from tests.conftest import data_root

README = Path(__file__).resolve().parents[1] / "README.md"
MARKER = re.compile(r"<!-- checked-example: ([\w-]+)(, shared-data)? -->")


@dataclass(frozen=True)
class Step:
    """One command (or script) of a checked example and the output the README shows for it."""

    group: str
    line: int  # README line of the block, for the failure message
    script: str
    expected: str
    shared_data: bool = False


def _fences(lines: list[str], start: int) -> tuple[str, list[str], int]:
    """The fenced block opening at or after *start*: its language, its lines, and the line after it."""
    i = start
    while not lines[i].startswith("```"):
        i += 1
    language = lines[i][3:].strip()
    j = i + 1
    while not lines[j].startswith("```"):
        j += 1
    return language, lines[i + 1 : j], j + 1


def _console_steps(group: str, line: int, body: list[str], shared_data: bool) -> list[Step]:
    steps: list[Step] = []
    command: list[str] = []
    output: list[str] = []

    def close() -> None:
        if command:
            steps.append(Step(group, line, "\n".join(command), "\n".join(output), shared_data))

    continued = False
    for text in body:
        if text.startswith("$ ") or (continued and command and not output):
            if text.startswith("$ "):
                close()
                command, output = [text[2:]], []
            else:
                command.append(text)
            continued = text.endswith("\\")
        else:
            output.append(text)
    close()
    return steps


def checked_steps(readme: Path = README) -> list[Step]:
    """Every checked example of *readme*, in order."""
    lines = readme.read_text(encoding="utf-8").splitlines()
    steps: list[Step] = []
    for number, text in enumerate(lines):
        found = MARKER.fullmatch(text.strip())  # a line of its own: the prose may name the marker
        if found is None:
            continue
        group, shared_data = found.group(1), found.group(2) is not None
        language, body, after = _fences(lines, number + 1)
        if language == "console":
            steps.extend(_console_steps(group, number + 1, body, shared_data))
        elif language == "sh":
            shown, expected, _ = _fences(lines, after)
            if shown != "text":
                raise AssertionError(f"README.md:{number + 1}: a checked sh block needs a text block next")
            steps.append(Step(group, number + 1, "\n".join(body), "\n".join(expected), shared_data))
        else:
            where = f"README.md:{number + 1}"
            raise AssertionError(f"{where}: a checked block must be console or sh, got {language!r}")
    return steps


STEPS = checked_steps()


def test_the_readme_has_checked_examples():
    assert len({s.group for s in STEPS}) >= 2 and len(STEPS) >= 4


@pytest.mark.parametrize("group", sorted({s.group for s in STEPS}))
def test_a_checked_example_prints_what_the_readme_shows(tmp_path, group):
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}")
    env.pop("COLUMNS", None)
    steps = [s for s in STEPS if s.group == group]
    work = tmp_path
    if any(s.shared_data for s in steps):
        root = data_root()
        if not root.is_dir():
            pytest.skip(f"shared data not found: {root} (set CAMRANGE_DATA to the data folder)")
        (tmp_path / "shared").mkdir()
        (tmp_path / "shared" / "data").symlink_to(root.resolve(), target_is_directory=True)
        work = tmp_path / "main"  # ../shared/data beside it, as beside the repository
        work.mkdir()
    for step in steps:
        run = subprocess.run(
            ["bash", "-e", "-c", step.script],
            cwd=work,
            env=env,
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert run.returncode == 0, f"README.md:{step.line}: {step.script!r} failed: {run.stderr}"
        got = "\n".join(line.rstrip() for line in run.stdout.rstrip("\n").splitlines())
        shown = "\n".join(line.rstrip() for line in step.expected.rstrip("\n").splitlines())
        assert got == shown, f"README.md:{step.line}: {step.script!r} printed\n{run.stdout}"
