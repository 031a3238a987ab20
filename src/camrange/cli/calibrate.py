"""``camrange calibrate``: markers, focal, chessboard and spec calibrations.

Each command prints a readable summary or, with ``--json``, one JSON document,
and with ``--out camera.json`` writes a camera file (which needs the pose:
``--height-m``, optionally ``--pitch-deg`` / ``--roll-deg``, and the image size
where the calibration does not give it).

``calibrate chessboard`` is a batch: a photo where the board is not found, a
repeat or one of another size is reported (``camrange: warning: ...``) and left
out, exit 0; a file that cannot be read as an image (missing, a dangling
link, a folder, a FIFO, no read permission, not decodable), named or found in
a folder, is a failed item (``camrange: skipped ...``), and so is a folder
given that cannot be looked into (no read or search permission): the
calibration of the rest is still printed and written, and the exit code is
1. Fewer boards than a calibration needs, or no photo found at all, is a
user's mistake: one line, exit 2.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Annotated, Any

import typer

from camrange import imagefiles
from camrange.calibrate import (
    Rejected,
    calibrate_chessboard,
    calibrate_focal,
    calibrate_markers,
    pinhole_from_spec,
)
from camrange.camera import Camera, Pose
from camrange.camera.io import camera_to_dict, save_camera
from camrange.cli._output import batch_end, dump_json, echo_json
from camrange.cli.camera import check_out, parse_size, pose_from_flags, written_to
from camrange.errors import CamrangeError
from camrange.outputs import check_outputs_spare_inputs, is_dash, is_stdout
from camrange.textfiles import os_reason

__all__ = ["app"]

app = typer.Typer(
    help="Calibrate a camera: ground markers, focal length, chessboard, lens spec.", no_args_is_help=True
)

_OUT_HELP = "Write a camera file (- for stdout; needs --height-m)."

# options shared by every calibrate command (one definition, one help text)
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON document.")]
SizeOpt = Annotated[str | None, typer.Option("--size", help="Image size WxH (px), for --out.")]
HeightOpt = Annotated[float | None, typer.Option("--height-m", help="Camera height (m), for --out.")]
PitchOpt = Annotated[float, typer.Option("--pitch-deg", help="Camera pitch (deg), for --out.")]
RollOpt = Annotated[float, typer.Option("--roll-deg", help="Camera roll (deg), for --out.")]


def _positive(flag: str, value: float, unit: str) -> None:
    """Refuse a value of *flag* that is not a positive, finite number of *unit*."""
    if not (math.isfinite(value) and value > 0):
        raise CamrangeError(f"{flag} must be a positive, finite number of {unit}, got {value:g}")


#: What a calibration does with ``--out -`` and without ``--json``.
_INSTEAD = "leave out --json (the camera file is printed, the report goes to stderr)"


def _pose_for_out(
    out: Path | None, height_m: float | None, pitch_deg: float, roll_deg: float, json_out: bool
) -> Pose | None:
    check_out(out, json_out, _INSTEAD)
    if out is None:
        return None
    if height_m is None:
        raise CamrangeError("--out needs --height-m (the camera height above the ground, m)")
    return pose_from_flags(height_m, pitch_deg, roll_deg)


def _size_for_out(out: Path | None, size: str | None) -> tuple[int, int] | None:
    if out is None:
        return None
    if size is None:
        raise CamrangeError("--out needs --size WxH (the image size of the camera, px)")
    return parse_size(size)


def _finish(
    doc: dict[str, Any], text: Sequence[str], camera: Camera | None, out: Path | None, json_out: bool
) -> None:
    """Write the camera file to *out* and print the report (*text*, or *doc* as JSON).

    An *out* of ``-`` prints the camera file on stdout; the report (ending
    ``wrote standard output``) then goes to stderr, as when *out* is stdout by
    another name (``/dev/stdout``). With *json_out* such an *out* is refused
    before the calibration (:func:`_pose_for_out`).
    """
    on_stderr = False
    if camera is not None and out is not None:
        if is_dash(out):
            echo_json(camera_to_dict(camera))
        else:
            save_camera(camera, out)
        on_stderr = is_stdout(out)
        doc["camera_file"] = str(out)
        text = [*text, f"wrote {written_to(out)}"]
    typer.echo(dump_json(doc) if json_out else "\n".join(text), err=on_stderr)


def _table(rows: list[dict[str, Any]], keys: Sequence[str], digits: int = 3) -> list[str]:
    """Fixed-width table of *rows* (dicts) with columns *keys*."""
    cells = [[str(r[k]) if isinstance(r[k], int) else f"{r[k]:.{digits}f}" for k in keys] for r in rows]
    widths = [max(len(k), *(len(c[i]) for c in cells)) for i, k in enumerate(keys)]
    lines = ["  ".join(k.rjust(w) for k, w in zip(keys, widths, strict=True))]
    lines += ["  ".join(c.rjust(w) for c, w in zip(row, widths, strict=True)) for row in cells]
    return lines


@app.command("markers")
def markers(
    vertical: Annotated[
        Path | None,
        typer.Option("--vertical", help="CSV: camera_height_m,blind_area_m (one row per reading)."),
    ] = None,
    horizontal: Annotated[
        Path | None,
        typer.Option("--horizontal", help="CSV: camera_height_m,ground_distance_m,marker_span_m."),
    ] = None,
    readings_pitch_deg: Annotated[
        float,
        typer.Option(
            "--readings-pitch-deg", help="Camera pitch during the vertical readings (deg, + down; paper: 0)."
        ),
    ] = 0.0,
    json_out: JsonOpt = False,
    out: Annotated[
        Path | None, typer.Option("--out", help=_OUT_HELP + " A fov_linear camera; needs --size.")
    ] = None,
    size: SizeOpt = None,
    height_m: HeightOpt = None,
    pitch_deg: PitchOpt = 0.0,
    roll_deg: RollOpt = 0.0,
) -> None:
    """Horizontal and vertical FOV from ground markers (the paper's section 4.1)."""
    if not (math.isfinite(readings_pitch_deg) and abs(readings_pitch_deg) <= 90):
        raise CamrangeError(
            f"--readings-pitch-deg must be a finite angle within +-90 degrees, got {readings_pitch_deg:g}"
        )
    check_outputs_spare_inputs({"--out": out}, [vertical, horizontal])
    pose = _pose_for_out(out, height_m, pitch_deg, roll_deg, json_out)
    wh = _size_for_out(out, size)
    result = calibrate_markers(vertical, horizontal, readings_pitch_deg)
    doc = result.to_dict()
    text: list[str] = []
    if result.vertical is not None:
        text.append(
            f"vertical FOV from {result.vertical.camera_height_m.size} blind-area readings ({vertical}),"
            f" pitch {readings_pitch_deg:g} deg"
        )
        keys = ("line", "camera_height_m", "blind_area_m", "beta_deg", "alpha_deg", "vertical_fov_deg")
        text += _table(doc["readings"]["vertical"], keys)
    if result.horizontal is not None:
        text.append(
            f"horizontal FOV from {result.horizontal.camera_height_m.size} edge-marker readings"
            f" ({horizontal})"
        )
        keys = (
            "line",
            "camera_height_m",
            "ground_distance_m",
            "marker_span_m",
            "gamma_deg",
            "horizontal_fov_deg",
        )
        text += _table(doc["readings"]["horizontal"], keys)
    for key in ("vertical_fov_deg", "horizontal_fov_deg"):
        if doc[key] is not None:
            sd = doc[key.replace("_deg", "_sd_deg")]
            spread = f" (sd {sd:.2f})" if sd is not None else ""
            text.append(f"{key} {doc[key]:.2f}{spread}")
    camera = result.camera(*wh, pose) if wh is not None and pose is not None else None
    _finish(doc, text, camera, out, json_out)


@app.command("focal")
def focal(
    readings: Annotated[Path, typer.Argument(help="CSV: distance_m,object_height_px (one row per photo).")],
    object_height_m: Annotated[
        float, typer.Option("--object-height-m", help="Real height of the object (m).")
    ],
    json_out: JsonOpt = False,
    out: Annotated[
        Path | None, typer.Option("--out", help=_OUT_HELP + " A centred pinhole; needs --size.")
    ] = None,
    size: SizeOpt = None,
    height_m: HeightOpt = None,
    pitch_deg: PitchOpt = 0.0,
    roll_deg: RollOpt = 0.0,
) -> None:
    """Focal length (px) from photos of an object of known height, f = h_px * D / H (eq. 13)."""
    _positive("--object-height-m", object_height_m, "metres")
    check_outputs_spare_inputs({"--out": out}, [readings])
    pose = _pose_for_out(out, height_m, pitch_deg, roll_deg, json_out)
    wh = _size_for_out(out, size)
    result = calibrate_focal(readings, object_height_m)
    doc = result.to_dict()
    text = [
        f"focal length from {result.distance_m.size} photos ({readings}), object height {object_height_m:g} m"
    ]
    text += _table(doc["readings"], ("line", "distance_m", "object_height_px", "focal_length_px"), digits=2)
    sd = doc["focal_length_sd_px"]
    text.append(f"focal_length_px {doc['focal_length_px']:.2f}" + (f" (sd {sd:.2f})" if sd == sd else ""))
    camera = result.camera(*wh, pose) if wh is not None and pose is not None else None
    _finish(doc, text, camera, out, json_out)


def _parse_board(text: str) -> tuple[int, int]:
    try:
        return parse_size(text, "--board")
    except CamrangeError:
        raise CamrangeError(f"--board must be COLSxROWS inner corners, e.g. 9x6, got {text!r}") from None


def _photos(paths: Sequence[Path]) -> tuple[list[Path], list[Rejected]]:
    """The photos named in *paths* or found in its folders, and the folders that could not be read.

    A folder that cannot be listed, or whose entries cannot be looked at (read
    permission without search permission), is a failed item of the batch, as
    an unreadable photo is. A folder without images is a user's mistake, and
    so is a command line where no photo could be found at all: one line, as
    ``measure`` says it (``cannot read folder F: Permission denied``).
    """
    from camrange.measure.sources import images_in

    photos: list[Path] = []
    unread: list[tuple[Path, str]] = []
    for path in paths:
        if not imagefiles.is_folder(path):  # under an unsearchable folder: a photo its reader names
            photos.append(path)
            continue
        if any(os.path.samefile(path, lost) for lost, _ in unread):  # given twice: one failed item
            continue
        try:
            photos += images_in(path)
        except CamrangeError as exc:  # it cannot be listed, or its entries cannot be looked at
            if not isinstance(exc.__cause__, OSError):  # not an OS refusal: no images in it
                raise
            unread.append((path, os_reason(exc.__cause__)))
    if unread and not photos:
        raise CamrangeError(f"cannot read folder {unread[0][0]}: {unread[0][1]}")
    return photos, [Rejected(str(path), f"cannot read folder: {why}") for path, why in unread]


@app.command("chessboard")
def chessboard(
    images: Annotated[
        list[Path],
        typer.Argument(
            help="Photos of the chessboard (all the same size), or folders of them.",
        ),
    ],
    board: Annotated[str, typer.Option("--board", help="Inner corners per row x per column.")] = "9x6",
    square_m: Annotated[float, typer.Option("--square-m", help="Side of a square (m).")] = 0.025,
    fix_aspect_ratio: Annotated[
        bool, typer.Option("--fix-aspect-ratio", help="Enforce fx = fy (cv2.CALIB_FIX_ASPECT_RATIO).")
    ] = False,
    json_out: JsonOpt = False,
    out: Annotated[Path | None, typer.Option("--out", help=_OUT_HELP)] = None,
    height_m: HeightOpt = None,
    pitch_deg: PitchOpt = 0.0,
    roll_deg: RollOpt = 0.0,
) -> None:
    """Pinhole intrinsics and distortion from chessboard photos (OpenCV).

    Exit 1 (after the results) when a file or a folder could not be read; a
    photo without the board is reported and left out (exit 0); too few boards
    left is exit 2.
    """
    pattern = _parse_board(board)
    _positive("--square-m", square_m, "metres")
    pose = _pose_for_out(out, height_m, pitch_deg, roll_deg, json_out)
    images, unread = _photos(images)
    check_outputs_spare_inputs({"--out": out}, images)
    for r in unread:  # said before the calibration, which may fail for want of their photos
        typer.echo(f"camrange: skipped {r.image}: {r.reason}", err=True)
    result = calibrate_chessboard(images, pattern, square_m, fix_aspect_ratio)
    for r in result.rejected:  # an unreadable file is a failed item of the batch, as measure says it
        typer.echo(f"camrange: {'skipped' if r.unreadable else 'warning:'} {r.image}: {r.reason}", err=True)
    rejected = (*unread, *result.rejected)  # a folder that could not be read is named with the photos
    doc = replace(result, rejected=rejected).to_dict()
    m = result.model
    text = [
        f"chessboard {board}, {square_m:g} m squares: {len(result.images)} of {len(images)} images used"
        + (" (fx = fy enforced)" if fix_aspect_ratio else "")
    ]
    text += [f"  {img}  rms {e:.3f} px" for img, e in doc["per_image_rms_px"].items()]
    text += [f"  {r.image}  rejected: {r.reason}" for r in rejected]
    text += [
        f"fx {m.fx:.3f}  fy {m.fy:.3f}  cx {m.cx:.3f}  cy {m.cy:.3f} px  ({m.width}x{m.height})",
        "dist (k1 k2 p1 p2 k3) " + " ".join(f"{c:.6g}" for c in m.dist),
        f"rms_px {result.rms_px:.4f}",
    ]
    camera = result.camera(pose) if pose is not None else None
    _finish(doc, text, camera, out, json_out)
    lost = sum(r.unreadable for r in result.rejected)  # photos; and each folder lost is a failure
    if batch_end(len(images) - lost, lost + len(unread), "image", "read"):  # the rest is printed
        raise typer.Exit(1)


@app.command("spec")
def spec(
    sensor_mm: Annotated[
        tuple[float, float], typer.Option("--sensor-mm", help="Sensor width and height (mm).")
    ],
    focal_mm: Annotated[float, typer.Option("--focal-mm", help="Lens focal length (mm).")],
    size: Annotated[str, typer.Option("--size", help="Image size WxH (px).")],
    json_out: JsonOpt = False,
    out: Annotated[Path | None, typer.Option("--out", help=_OUT_HELP)] = None,
    height_m: HeightOpt = None,
    pitch_deg: PitchOpt = 0.0,
    roll_deg: RollOpt = 0.0,
) -> None:
    """A pinhole camera from the lens and sensor specification (eq. 5 of the 360 paper)."""
    width, height = parse_size(size)
    pose = _pose_for_out(out, height_m, pitch_deg, roll_deg, json_out)
    try:
        result = pinhole_from_spec(sensor_mm, focal_mm, width, height)
    except ValueError as exc:
        first, _, rest = str(exc).partition(" ")
        names = {"sensor_mm": "--sensor-mm", "focal_mm": "--focal-mm"}
        raise CamrangeError(f"{names.get(first, first)} {rest}") from exc
    doc = result.to_dict()
    m = result.model
    text = [
        f"sensor {sensor_mm[0]:g} x {sensor_mm[1]:g} mm, lens {focal_mm:g} mm, image {width}x{height}",
        f"fx {m.fx:.3f}  fy {m.fy:.3f}  cx {m.cx:.2f}  cy {m.cy:.2f} px  (fy/fx {m.fy / m.fx:.4f})",
        f"horizontal_fov_deg {result.horizontal_fov_deg:.3f}  vertical_fov_deg {result.vertical_fov_deg:.3f}"
        f"  diagonal_fov_deg {result.diagonal_fov_deg:.3f}",
    ]
    if abs(m.fy / m.fx - 1.0) > 0.02:
        text.append(
            "note: fy/fx differs from 1: is the image a crop of the sensor? give the active sensor area"
        )
    camera = Camera(m, pose) if pose is not None else None
    _finish(doc, text, camera, out, json_out)
