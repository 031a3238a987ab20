"""``camrange measure``: distances to the objects in images, folders, videos and cameras.

Outputs: with ``--out DIR``, ``results.jsonl`` (or ``results.csv`` with
``--csv``) written frame by frame, ``summary.json``, and pictures
(``annotated/`` + ``birdseye/`` PNGs, or ``annotated.mp4`` + ``birdseye.mp4``
for video). On stdout: ``--json`` prints one JSON document for a single image
and JSON Lines (one object per line) for folders and video; ``--csv`` prints
CSV rows; otherwise a table (single image) or a one-line summary. Exit codes:
0, 1 when some frames failed (each reported on stderr; the rest was
processed), 2 for a user's mistake, 130 after Ctrl-C (what was written stays).
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from pathlib import Path
from typing import Annotated, Any

import typer

from camrange.cli import _signals
from camrange.cli._output import batch_end, dump_json, echo_json, print_tables, to_jsonable
from camrange.errors import CamrangeError
from camrange.outputs import check_out_folder, writing

__all__ = ["measure"]

_METHODS = ("position", "size", "fused")
_POSITION_MODELS = ("exact", "paper")
_POIS = ("bottom_center", "nearest_corner")


def _choice(flag: str, value: str, choices: tuple[str, ...]) -> Any:
    if value not in choices:
        raise CamrangeError(f"{flag} must be one of {', '.join(choices)}, got {value!r}")
    return value


def measure(
    input: Annotated[
        str,
        typer.Argument(
            help="An image, a folder of images, a video file, camera:N, or a stream URL "
            "(rtsp://, http://, ...)."
        ),
    ],
    camera: Annotated[
        Path,
        typer.Option(
            "--camera",
            help="Camera file (camrange JSON, or an OpenCV calibration: YAML, XML or JSON).",
        ),
    ],
    detector: Annotated[
        str | None,
        typer.Option(
            "--detector",
            help="default | model.onnx | model.cfg | labels:DIR | labels:coco.json | labels:SSSS.txt (KITTI "
            "tracking) | synth: (README, Detector specs).",
        ),
    ] = None,
    method: Annotated[str, typer.Option("--method", help="position | size | fused.")] = "fused",
    position_model: Annotated[
        str, typer.Option("--position-model", help="exact | paper (FOV-linear).")
    ] = "exact",
    poi: Annotated[str, typer.Option("--poi", help="bottom_center | nearest_corner.")] = "bottom_center",
    classes: Annotated[str | None, typer.Option("--classes", help="Comma-separated classes to keep.")] = None,
    confidence: Annotated[float, typer.Option("--confidence", help="Minimum detector confidence.")] = 0.25,
    input_size: Annotated[
        str | None,
        typer.Option(
            "--input-size",
            help="Network input WxH or N (default: the model's own, else 416), or auto: the camera "
            "file's aspect ratio at the model's pixel count (models with a free input size).",
        ),
    ] = None,
    max_error_pct: Annotated[
        float, typer.Option("--max-error-pct", help="Tolerated error defining the effective range (%).")
    ] = 5.0,
    track: Annotated[
        bool | None,
        typer.Option("--track/--no-track", help="Track across frames (default: video and cameras)."),
    ] = None,
    stride: Annotated[
        int,
        typer.Option(
            "--stride", help="Video files and folders: measure every Nth frame or image (its index kept)."
        ),
    ] = 1,
    fps: Annotated[
        float | None,
        typer.Option(
            "--fps",
            help="Folders: the rate the images were taken at (images/s; KITTI: 10), for their times, "
            "closing speeds and times to contact.",
        ),
    ] = None,
    every_frame: Annotated[
        bool,
        typer.Option(
            "--every-frame",
            help="Cameras and streams: measure every frame in order (they lag when the pipeline is "
            "slower than the camera) instead of the newest.",
        ),
    ] = False,
    selfcal: Annotated[
        str,
        typer.Option(
            "--selfcal",
            help="none | pitch | pitch_height | pitch_roll | pitch_roll_height: fit the camera's pitch "
            "(and roll, height) to each frame's boxes of known classes, and measure with it.",
        ),
    ] = "none",
    selfcal_frames: Annotated[
        int,
        typer.Option("--selfcal-frames", help="Frames whose boxes each fit pools (this one included)."),
    ] = 1,
    selfcal_roll: Annotated[
        str,
        typer.Option(
            "--selfcal-roll",
            help="ground | camera: a fitted roll is the ground's sideways tilt (a vehicle on a "
            "cambered road: the boxes keep the file's roll) or the camera's own (a walker's chest "
            "camera: it turns the objects in the image).",
        ),
    ] = "ground",
    out: Annotated[Path | None, typer.Option("--out", help="Folder for results, pictures, summary.")] = None,
    json_output: Annotated[
        bool, typer.Option("--json", help="JSON on stdout (JSON Lines for batches).")
    ] = False,
    csv_output: Annotated[bool, typer.Option("--csv", help="CSV rows on stdout and in --out.")] = False,
) -> int:
    """Detect objects and measure their distances, writing results frame by frame."""
    from camrange import __version__
    from camrange.camera import load_camera
    from camrange.cli.camera import warn_principal_point
    from camrange.detect import make_detector
    from camrange.detect.detections import class_ids_for
    from camrange.distance import SELFCAL_CHOICES, SELFCAL_ROLLS
    from camrange.distance.tilt import roll_warning
    from camrange.measure.run import MeasureOptions, measure_source, tracks
    from camrange.measure.selfcal import selfcal_warnings
    from camrange.measure.sources import open_source
    from camrange.measure.writers import FanoutWriter, RowWriter, open_writer

    if json_output and csv_output:
        raise CamrangeError("--json and --csv are exclusive")
    for flag, count in (("--selfcal-frames", selfcal_frames), ("--stride", stride)):
        if not 1 <= count <= MAX_COUNT:  # 2^64 overflowed a C size
            raise CamrangeError(f"{flag} must be from 1 to {MAX_COUNT}, got {count}")
    if not 0.0 <= confidence <= 1.0:  # NaN fails too
        raise CamrangeError(f"--confidence must be within 0 to 1 (a detector's score), got {confidence}")
    if not (math.isfinite(max_error_pct) and max_error_pct > 0):
        raise CamrangeError(f"--max-error-pct must be a positive number, got {max_error_pct}")
    options = MeasureOptions(
        method=_choice("--method", method, _METHODS),
        position_model=_choice("--position-model", position_model, _POSITION_MODELS),
        poi=_choice("--poi", poi, _POIS),
        max_error_pct=max_error_pct,
        classes=tuple(c.strip() for c in classes.split(",") if c.strip()) if classes else (),
        track=track,
        every_frame=every_frame,
        selfcal=_choice("--selfcal", selfcal, SELFCAL_CHOICES),
        selfcal_frames=selfcal_frames,
        selfcal_roll=_choice("--selfcal-roll", selfcal_roll, SELFCAL_ROLLS),
    )
    if out is not None:
        check_out_folder("--out", out)
    cam = load_camera(camera)
    try:
        source = open_source(input, stride=stride, fps=fps)
    except CamrangeError as exc:  # the API's argument, which starts its messages, said as the flag
        said = str(exc)
        raise CamrangeError("--" + said if said.startswith("fps ") else said) from None
    warn_principal_point(cam.model, str(camera))  # as camera show says it: once, the run goes on
    # flags that do nothing here: said once, the run goes on
    rolled = roll_warning(cam.pose.roll_deg)
    if rolled is not None:
        typer.echo(f"camrange: warning: {rolled}", err=True)
    if selfcal_frames != 1 and options.selfcal == "none":
        typer.echo("camrange: warning: --selfcal-frames has no effect without --selfcal", err=True)
    if options.selfcal_roll != "ground" and "roll" not in options.selfcal:
        typer.echo(
            "camrange: warning: --selfcal-roll has no effect without a roll fit (--selfcal pitch_roll or "
            "pitch_roll_height)",
            err=True,
        )
    if tracks(source, options) and source.kind == "folder" and fps is None:
        typer.echo(
            f"camrange: warning: the images of {source.name} have no times: closing_speed_m_s and "
            "time_to_contact_s are left empty; give --fps, the rate they were taken at (KITTI's: 10)",
            err=True,
        )
    if every_frame and source.kind != "camera":
        typer.echo(
            f"camrange: warning: --every-frame is for cameras and streams; every frame of a {source.kind} "
            "is measured anyway",
            err=True,
        )
    if source.kind == "camera" and (detector or "").strip().lower().startswith("labels:"):
        # its frames have no files, so no label file could name them: every frame would be empty
        raise CamrangeError(
            f"--detector {detector}: label files name images and video frames; a live camera or "
            f"stream ({source.name}) has none (measure a recording of it, or use a model)"
        )
    auto = input_size is not None and input_size.strip().lower() == "auto"
    det = make_detector(detector, confidence=confidence, input_size=None if auto else _input_size(input_size))
    if auto:
        det = _aspect_detector(det, detector, confidence, (cam.model.width, cam.model.height))
    names = getattr(det, "class_names", None)
    if options.classes and names:  # a misspelt class fails here, not on every frame
        class_ids_for(options.classes, names)

    single = source.kind == "image"
    writers: list[RowWriter] = []
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        writers.append(open_writer(out / ("results.csv" if csv_output else "results.jsonl")))
    if csv_output:
        writers.append(RowWriter(sys.stdout, "csv"))
    elif json_output and not single:
        writers.append(RowWriter(sys.stdout, "jsonl"))
    fanout = FanoutWriter(writers, collect=single)
    progress = None if single or json_output or csv_output else _Progress(source.n_frames)
    results = None if out is None else out / ("results.csv" if csv_output else "results.jsonl")
    with writing(results):  # a full disk: the rows' file named (standard output names itself)
        try:
            summary = measure_source(
                source,
                cam,
                det,
                fanout,
                options,
                out_dir=out,
                on_frame=progress.advance if progress else None,
            )
        finally:
            try:
                if progress:
                    progress.stop()
            finally:  # rows in flight are flushed whatever the bar does
                fanout.close()
    summary.warnings.extend(getattr(det, "run_warnings", list)())  # labels:DIR: images without labels
    if summary.selfcal is not None:  # fits on a bound, or rolled beyond the turned-box reading
        summary.warnings.extend(selfcal_warnings(summary.selfcal))
    # the run's settings beside its totals: results without them cannot be reproduced
    run = {
        "camrange": __version__,
        "input": source.name,  # a URL's password is shown as ***
        "camera": str(camera),
        "detector": detector or "default",
        "confidence": confidence,
        "input_size": input_size,
        "stride": stride,
        "fps": fps,
        **dataclasses.asdict(options),  # method, poi, classes, track (None: the default), selfcal, ...
    }
    totals = summary.as_dict() | {"run": run}
    if out is not None:
        with writing(out / "summary.json"):
            (out / "summary.json").write_text(dump_json(totals) + "\n", encoding="utf-8")
    for warning in summary.warnings:
        typer.echo(f"camrange: warning: {warning}", err=True)
    if single and summary.failures and not summary.n_frames:  # the one input: a user's mistake
        src, err = summary.failures[0]
        head, read, reason = err.partition("cannot read image: ")  # as svf and convert say it
        raise CamrangeError(f"cannot read image {src}: {reason}" if read and not head else f"{src}: {err}")
    for src, err in summary.failures:
        typer.echo(f"camrange: skipped {src}: {err}", err=True)
    if json_output and single:
        echo_json({"source": source.name, "objects": fanout.rows, "summary": totals})
    elif not (json_output or csv_output):
        if single:
            _print_table(fanout.rows)
        where = f"; results in {out}" if out else ""
        newest = (
            f" (the newest each time: {summary.n_dropped} older frame(s) dropped)"
            if source.kind == "camera" and not every_frame
            else ""
        )
        fitted = ""
        if summary.selfcal is not None:
            fit = summary.selfcal
            fitted = f"; pitch fitted in {fit['n_frames_fitted']} frame(s)" + (
                f", {fit['pitch_deg_mean']:.2f} deg on average ({fit['pitch_deg_min']:.2f} to "
                f"{fit['pitch_deg_max']:.2f})"
                if fit["n_frames_fitted"]
                else " (no whole box of a class with a height prior)"
            )
            if fit["n_frames_fitted"] and "roll" in options.selfcal:
                fitted += f", roll {fit['roll_deg_min']:.2f} to {fit['roll_deg_max']:.2f} deg"
            if fit["n_frames_fitted"] and options.selfcal.endswith("height"):
                fitted += f", height {fit['camera_height_m_min']:.2f} to {fit['camera_height_m_max']:.2f} m"
        typer.echo(
            f"{summary.n_frames} frame(s){newest}, {summary.n_objects} object(s), "
            f"{len(summary.failures)} failed, {summary.fps:.1f} fps{fitted}{where}"
        )
    if summary.interrupted:  # Ctrl-C, or SIGTERM/SIGHUP (camrange.cli._signals): 130, 143, 129
        return _signals.say("every frame before the last is written")
    item = "image" if source.kind in ("image", "folder") else "frame"  # as svf and calibrate say it
    return batch_end(summary.n_frames, len(summary.failures), item, "measured")


def _aspect_detector(det: Any, spec: str | None, confidence: float, frame_wh: tuple[int, int]) -> Any:
    """``--input-size auto``: the detector again at :func:`aspect_input_size` of the frames.

    Detectors without a network input (``labels:``, ``synth:``) are returned as
    they are; a model whose input size is fixed is refused.
    """
    from camrange.detect import make_detector
    from camrange.detect.letterbox import aspect_input_size

    nominal = getattr(det, "input_size_wh", None)
    if nominal is None:
        return det
    if not getattr(det, "dynamic_input", False):
        raise CamrangeError(
            f"--input-size auto needs a model whose input size is free; this one is fixed at "
            f"{nominal[0]}x{nominal[1]}"
        )
    wanted = aspect_input_size(frame_wh, nominal)
    return det if wanted == tuple(nominal) else make_detector(spec, confidence=confidence, input_size=wanted)


#: The most frames ``--stride`` skips or ``--selfcal-frames`` pools.
MAX_COUNT = 1_000_000
#: The largest network input side ``--input-size`` takes (px): 24x the pixels of 416x416
#: (4096 took over a minute per frame here, 32000 asked onnxruntime for 65 GB).
MAX_INPUT_SIDE_PX = 2048


def _input_size(text: str | None) -> tuple[int, int] | None:
    """``"416"`` -> (416, 416); ``"1248x384"`` -> (1248, 384) (width x height)."""
    if text is None:
        return None
    parts = text.lower().split("x")
    try:
        values = [int(p) for p in parts]
    except ValueError:
        values = []
    if len(values) not in (1, 2) or min(values, default=0) <= 0 or any(v % 32 for v in values):
        raise CamrangeError(f"--input-size must be N, WxH (multiples of 32) or auto, got {text!r}")
    if max(values) > MAX_INPUT_SIDE_PX:  # 32000 made onnxruntime ask for 65 GB after a minute
        raise CamrangeError(f"--input-size: at most {MAX_INPUT_SIDE_PX} px a side, got {text!r}")
    return (values[0], values[-1])


class _Progress:
    """A rich progress bar with frames per second, on stderr when it is a terminal.

    Never on stdout (rich's default console): with ``> log.txt`` the bar went into
    the file, and with stdout closed its last redraw failed the run before
    ``summary.json`` was written.
    """

    def __init__(self, total: int | None) -> None:
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

        self.progress = Progress(
            TextColumn("measuring"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[fps]:.1f} fps"),
            TimeElapsedColumn(),
            transient=True,
            console=Console(stderr=True),
            disable=not sys.stderr.isatty(),
        )
        self.task = self.progress.add_task("measure", total=total, fps=0.0)
        self.progress.start()
        self.n = 0
        self.t0 = time.perf_counter()

    def advance(self, _result: Any) -> None:
        self.n += 1
        elapsed = time.perf_counter() - self.t0
        self.progress.update(self.task, advance=1, fps=self.n / elapsed if elapsed > 0 else 0.0)

    def stop(self) -> None:
        self.progress.stop()


def _print_table(rows: list[dict[str, Any]]) -> None:
    from rich.table import Table

    def cell(row: dict[str, Any], key: str, fmt: str = "{:.2f}") -> str:
        value = row.get(key)
        return "-" if value is None else fmt.format(value)

    table = Table("class", "conf", "distance_m", "sigma_m", "position_m", "size_m", "bearing_deg", "status")
    for row in (to_jsonable(r) for r in rows):
        table.add_row(
            str(row["class_name"]),
            cell(row, "confidence"),
            cell(row, "distance_m"),
            cell(row, "sigma_m"),
            cell(row, "distance_position_m"),
            cell(row, "distance_size_m"),
            cell(row, "bearing_deg", "{:+.1f}"),
            str(row["status"]),
        )
    print_tables(table)  # whole in a pipe or a file (`no_estimate` read `no_estim…` at 80 columns)
