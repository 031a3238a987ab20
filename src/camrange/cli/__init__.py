"""The ``camrange`` command-line interface.

One entry point, sub-commands grouped by domain, each in its own module that
exposes a :class:`typer.Typer` named ``app`` (a group) or a function
registered as a single command. A user's mistake (:class:`CamrangeError`)
becomes one line on stderr and exit code 2, never a traceback; so does a file
the system refuses (an ``OSError``: ``--out`` naming a file where a folder is
needed, a full disk, no permission). A reader that closes the pipe early
(``camrange measure DIR --json | head``) ends the run quietly with exit code 1
(click's handling of ``EPIPE``; rows already in ``--out`` are kept). Output on a
closed or full stdout (``>&-``, ``> /dev/full``) is an error naming ``standard
output``, exit code 2 (:mod:`camrange.cli._stdout`), never lost in silence.
"""

from __future__ import annotations

import os
import sys
import warnings
from collections.abc import Sequence

import typer

from camrange import __version__
from camrange.cli import _signals
from camrange.cli._flags import apply_flag_conventions
from camrange.cli._stdout import named_stdout
from camrange.errors import EXIT_USER_ERROR, CamrangeError

__all__ = ["app", "main"]

app = typer.Typer(
    name="camrange",
    help="Distances from camera images (monocular ranging, 360-degree and fisheye measures).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"camrange {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print the version and exit."
    ),
) -> None:
    """Distances from camera images."""


def _register() -> None:
    """Attach the command groups; each module owns one domain."""
    # one line per command group, in the order `camrange --help` shows them
    from camrange.cli import calibrate as calibrate_cli
    from camrange.cli import camera as camera_cli

    app.add_typer(camera_cli.app, name="camera")
    app.add_typer(calibrate_cli.app, name="calibrate")
    from camrange.cli import eval as eval_cli

    app.add_typer(eval_cli.app, name="eval")
    from camrange.cli import range_cmd as range_cli

    app.command("range")(range_cli.range_)
    from camrange.cli import paper as paper_cli

    app.add_typer(paper_cli.app, name="paper")
    from camrange.cli import layout as layout_cli

    app.command("layout")(layout_cli.layout)
    from camrange.cli import synth as synth_cli

    app.add_typer(synth_cli.app, name="synth")
    from camrange.cli import demo as demo_cli

    app.command("demo")(demo_cli.demo)
    from camrange.cli import svf as svf_cli

    app.command("svf")(svf_cli.svf)
    from camrange.cli import measure as measure_cli

    app.command("measure")(measure_cli.measure)
    from camrange.cli import models as models_cli

    app.add_typer(models_cli.app, name="models")
    from camrange.cli import convert as convert_cli

    app.command("convert")(convert_cli.convert)


_register()
apply_flag_conventions(app)  # numbers as written (never Typer's inf of 1e999); outputs need not be readable


def _quiet_libraries() -> None:
    """Keep OpenCV's and FFmpeg's own warnings off stderr: the CLI names the problem itself.

    ``camrange measure`` on a truncated video says ``skipped v.avi#6: frame 6 of
    300 could not be decoded`` once, without FFmpeg's ``[mjpeg @ 0x...] overread
    8`` before it, and ``camera:7`` without OpenCV's V4L2 warnings; a damaged
    image without libpng's ``libpng error: Read Error`` or libjpeg's ``Premature
    end of JPEG file`` (:mod:`camrange.native_stderr`). ``OPENCV_LOG_LEVEL`` or
    ``OPENCV_FFMPEG_LOGLEVEL`` set by the user win (``OPENCV_LOG_LEVEL=INFO``
    shows everything, the image libraries' lines included).
    """
    import cv2

    from camrange import native_stderr

    # AV_LOG_QUIET, read when a capture opens: FFmpeg logs a corrupt MJPEG frame ("No JPEG
    # data found in image") as fatal, and OpenCV's log callback prints it on stdout, inside
    # the rows of `measure --csv`/`--json`
    os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")
    if not sys.warnoptions:  # numpy's overflow/invalid warnings: results carry NaN and a status
        warnings.simplefilter("ignore", RuntimeWarning)
    if "OPENCV_LOG_LEVEL" not in os.environ:
        # its decoders' errors too ("readHeader IHDR chunk shall be first"): the CLI names them
        logging = getattr(cv2.utils, "logging", None)  # OpenCV 4.13 and later
        if logging is not None:
            logging.setLogLevel(logging.LOG_LEVEL_SILENT)
        else:  # OpenCV 4.11-4.12: at the top level, LOG_LEVEL_SILENT = 0
            cv2.setLogLevel(0)  # type: ignore[attr-defined]  # (gone from 4.13 on)
        native_stderr.enable()  # libpng's and libjpeg's own lines while decoding


def _empty_argument(args: Sequence[str]) -> str:
    """What is wrong with the first empty argument (``''`` or ``--opt=``), or "" when there is none.

    No value of camrange's is empty, and an empty path reads as the working
    folder: an unset shell variable would run a batch over it.
    """
    for i, arg in enumerate(args):
        if arg == "" or (arg.startswith("--") and arg.endswith("=")):
            where = f"{arg[:-1]}" if arg else (f"after {args[i - 1]}" if i else "first")
            return f"an empty argument ({where}); an unset shell variable? every value must be given"
    return ""


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI and return its exit code (``camrange`` console script).

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name; ``sys.argv[1:]`` by default.

    Returns
    -------
    int
        0 on success, 1 when items of a batch failed, 2 for a user's mistake
        (or a file the system refuses), 130 on Ctrl-C, 143 on SIGTERM and 129 on
        SIGHUP, which end a run as Ctrl-C does (:mod:`camrange.cli._signals`).
    """
    args = list(sys.argv[1:] if argv is None else argv)
    _drop_unreadable_sizes()
    empty = _empty_argument(args)
    if empty:  # Path("") is ".": `svf "$DIR"` with DIR unset measured the working folder
        typer.echo(f"camrange: error: {empty}", err=True)
        return EXIT_USER_ERROR
    with _signals.terminated_as_interrupted():  # kill, timeout, docker stop: as Ctrl-C, said
        code = _run(args)
        if _signals.received():  # Typer returns Ctrl-C as 130, saying nothing: said here, once
            return _signals.say()
        return code


def _drop_unreadable_sizes() -> None:
    """Leave out a ``COLUMNS`` or ``LINES`` that rich cannot read, as the terminal's size is read then.

    rich takes what ``str.isdigit`` takes for a width and then calls ``int()``,
    which refuses some of it: ``COLUMNS=²`` stopped every command with a
    traceback. Such a value asks for no size, as an empty one or a word does.
    """
    import os

    for name in ("COLUMNS", "LINES"):
        value = os.environ.get(name)
        if value is not None and value.isdigit():
            try:
                int(value)
            except ValueError:  # a superscript, a circled digit
                del os.environ[name]


def _run(args: list[str]) -> int:
    """:func:`main` after its argument check: the command, and its failure said in one line."""
    try:
        _quiet_libraries()  # cv2's import: Ctrl-C there is said as anywhere else
        with named_stdout():  # a closed or full stdout is said as such, not lost with exit code 0
            result = app(args=args, prog_name="camrange", standalone_mode=False)
    except CamrangeError as exc:
        typer.echo(f"camrange: error: {exc}", err=True)
        return EXIT_USER_ERROR
    except typer.Exit as exc:
        return int(exc.exit_code or 0)
    except typer.TyperException as exc:  # usage errors: unknown option, bad value, ...
        # one line, as for every other mistake (click's own form is three: usage, hint, error)
        ctx = getattr(exc, "ctx", None)
        command = ctx.command_path if ctx is not None else "camrange"
        hint = f" (see '{command} --help')" if ctx is not None else ""
        message = " ".join(exc.format_message().split())  # click may wrap a long choice list
        if not message:  # a group without its command: typer has printed the group's help
            return int(getattr(exc, "exit_code", EXIT_USER_ERROR))
        typer.echo(f"camrange: error: {message}{hint}", err=True)
        return int(getattr(exc, "exit_code", EXIT_USER_ERROR))
    except typer.Abort as exc:
        return _signals.say(exc=exc.__cause__ or KeyboardInterrupt())
    except KeyboardInterrupt as exc:
        return _signals.say(exc=exc)
    except OSError as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        typer.echo(f"camrange: error: {where}{exc.strerror or exc}", err=True)
        return EXIT_USER_ERROR
    return int(result) if isinstance(result, int) else 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
