"""The ``camrange`` console script: Ctrl-C while the command line loads is said as anywhere else.

Loading :mod:`camrange.cli` imports every command's module (numpy, Typer, and
through them OpenCV) in about half a second; a Ctrl-C then printed Python's
traceback. This module imports nothing until :func:`main` runs.
"""

from __future__ import annotations

import sys

__all__ = ["main"]


def main() -> int:
    """Load the command line and run it (:func:`camrange.cli.main`); 130 if Ctrl-C comes first."""
    try:
        from camrange.cli import main as run
    except KeyboardInterrupt:
        sys.stderr.write("camrange: interrupted\n")
        return 130
    return run()
