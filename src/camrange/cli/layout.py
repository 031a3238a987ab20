"""``camrange layout``: corridor / room width, height and wall distances from one panorama.

``camrange layout PANO --camera-height-m H [--mask M | --corners FILE | --auto]
[--room-height-m H] [--no-tilt] [--picture OUT.png] [--json]``

The boundaries come from a label mask (``--mask``, a PNG of
:data:`camrange.semantic.LABEL_IDS` ids, the panorama's size), from room
corners / pixel points (``--corners``: LayoutMP3D or PanoAnnotator ``.json``,
or a ``.csv`` with ``u,v,kind``) or from the automatic finder (``--auto``, the
default). ``--json`` prints :meth:`camrange.omni.layout.RoomLayout.to_dict`
plus ``source`` and ``boundary_points``. A ``--picture`` path OpenCV cannot
write (a folder, an unknown extension) is an error before any work; boundaries
that cannot make a room are an error naming their file (and the flags, not the
API's arguments). A mask of other values than label ids (an unknown id, a
binary 0/255 mask) is refused with the check and message of ``camrange svf
--mask`` (:func:`camrange.omni._files.read_mask`). No boundary found by
``--auto`` is an error naming the panorama.

The panorama is read upright by its EXIF orientation (OpenCV's colour read);
a mask labels it as shown. With orientation 5-8 (sides swapped) the mask's size
tells: one of the stored size is turned upright with the panorama (said in a
warning line). With 2-4 (mirrored or upside down) the size cannot tell, and a
warning line says the mask is taken as labelling the panorama as shown.

A confidence below :data:`LOW_CONFIDENCE` is said in a warning line on stderr
(the result is still printed), with what to check for its boundary source.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Annotated

import cv2
import numpy as np
import typer

from camrange import imagefiles
from camrange.camera.pose import MAX_HEIGHT_M
from camrange.cli._flags import as_flags
from camrange.cli._output import echo_json
from camrange.errors import CamrangeError
from camrange.omni._files import read_mask
from camrange.omni.boundaries import boundaries_from_mask, find_boundaries
from camrange.omni.layout import Boundaries, estimate_layout
from camrange.omni.layout_io import read_boundaries
from camrange.outputs import check_outputs_spare_inputs
from camrange.viz.files import check_picture_path, write_picture

__all__ = ["BOUNDARY_SOURCES", "LOW_CONFIDENCE", "layout", "low_confidence_warning"]


def _read_panorama(path: Path) -> tuple[np.ndarray, int]:
    """The panorama as OpenCV's colour read gives it (upright), and the EXIF orientation that turned it.

    The file is read once, so that a FIFO (``<(cat pano.jpg)``) is a panorama too.
    """
    return imagefiles.read_image_file(path, "panorama", cv2.IMREAD_COLOR)


#: How a panorama of EXIF orientation 2-4 is stored, as the viewer turns it.
_STORED = {2: "mirrored left-right", 3: "upside down", 4: "mirrored top-bottom"}


def _mask_as_shown(
    mask: np.ndarray, arg: Path, pano: Path, shape: tuple[int, ...], orientation: int
) -> np.ndarray:
    """*mask* in the frame of the upright panorama of *shape*, with a warning line where it may not be."""
    h, w = shape[:2]
    if orientation >= 5 and mask.shape[:2] == (w, h):  # the stored size: labels of the stored pixels
        typer.echo(
            f"camrange: warning: mask {arg} is {h}x{w}, panorama {pano} as stored: turned upright with it "
            f"by its EXIF orientation {orientation}",
            err=True,
        )
        return imagefiles.turn_upright(mask, orientation)
    if orientation in _STORED and mask.shape[:2] == (h, w):  # either frame fits
        typer.echo(
            f"camrange: warning: panorama {pano} is stored {_STORED[orientation]} and read upright by its "
            f"EXIF orientation {orientation}: mask {arg} is taken to label it as shown (upright), "
            "not as stored",
            err=True,
        )
    return mask


def _from_mask(image: np.ndarray, pano: Path, arg: Path, orientation: int) -> Boundaries:
    mask, _ = read_mask(arg, "labels")  # label ids only: the check camrange svf --mask makes
    mask = _mask_as_shown(mask, arg, pano, image.shape, orientation)
    if mask.shape[:2] != image.shape[:2]:
        raise CamrangeError(
            f"mask {arg} is {mask.shape[1]}x{mask.shape[0]} "
            f"but the panorama is {image.shape[1]}x{image.shape[0]}"
        )
    try:
        return boundaries_from_mask(mask)
    except CamrangeError as exc:  # say which file
        raise CamrangeError(f"mask {arg}: {exc}") from None


def _from_corners(image: np.ndarray, pano: Path, arg: Path, orientation: int) -> Boundaries:
    if orientation != 1:  # annotation tools show the panorama upright: their pixels are of that frame
        typer.echo(
            f"camrange: warning: panorama {pano} is read upright by its EXIF orientation {orientation}: "
            f"the corners of {arg} are taken in the pixels of the panorama as shown (upright)",
            err=True,
        )
    return read_boundaries(arg, image.shape[1], image.shape[0])


def _auto(image: np.ndarray, pano: Path, arg: Path | None, orientation: int) -> Boundaries:
    try:
        return find_boundaries(image)
    except CamrangeError as exc:  # say which file, and what else to give
        raise CamrangeError(f"{pano}: {exc} (give the boundaries with --mask or --corners)") from None


#: Below this confidence a warning line says the room may be wrong; without ceiling points below
#: half of it, since the confidence counts a missing ceiling as 0 (a clean mask without a ceiling
#: scores 0.5; rendered corridors read by ``--auto`` 0.88-0.96; the two annotated real rooms 0.42).
LOW_CONFIDENCE = 0.5

#: What to try when the confidence is low, by boundary source.
_LOW_CONFIDENCE_HINT = {
    "auto": (
        "the finder may have taken furniture or floor patterns: check --picture, or give --mask or --corners"
    ),
    "mask": "check the mask's floor, wall and ceiling labels (--picture draws the points used)",
    "corners": "check the corners (--picture draws them)",
}


def low_confidence_warning(confidence: float, no_ceiling: bool, source: str) -> str | None:
    """The warning ``camrange layout`` says for a low *confidence*, or None.

    Without ceiling points (*no_ceiling*) the confidence counts the ceiling as 0
    (:attr:`camrange.omni.layout.RoomLayout.confidence`), so the floor's half is
    judged: the line comes below half of :data:`LOW_CONFIDENCE` (a clean
    floor-only mask with 30 of 1024 columns off scored 0.49 and was warned about).

    Examples
    --------
    >>> low_confidence_warning(0.49, True, "mask") is None
    True
    >>> low_confidence_warning(0.2, True, "mask")[:72]
    'confidence 0.20 is below 0.25 (half of 0.5: there are no ceiling points)'
    """
    judged = confidence * (2.0 if no_ceiling else 1.0)
    if judged >= LOW_CONFIDENCE:
        return None
    threshold = LOW_CONFIDENCE / 2 if no_ceiling else LOW_CONFIDENCE
    below, why = f"{LOW_CONFIDENCE}", "the fitted room explains few of the boundary points"
    if no_ceiling:
        below = f"{threshold:g} (half of {LOW_CONFIDENCE}: there are no ceiling points)"
        why = "the fitted room explains few of the floor points"
    # 0.498 said as "0.50 is below 0.5": as many decimals as tell it from the threshold
    said = next(
        (f"{confidence:.{d}f}" for d in range(2, 18) if round(confidence, d) < threshold), f"{confidence!r}"
    )
    return f"confidence {said} is below {below}: {why}; {_LOW_CONFIDENCE_HINT[source]}"


#: :func:`estimate_layout`'s arguments that are ``camrange layout`` flags.
_HEIGHT_ARGS = ("camera_height_m", "room_height_m")


#: Where the boundaries come from, by the name of the CLI flag; called with the panorama, its path,
#: the flag's file and the EXIF orientation the panorama was turned upright by.
BOUNDARY_SOURCES: dict[str, Callable[[np.ndarray, Path, Path, int], Boundaries]] = {
    "mask": _from_mask,
    "corners": _from_corners,
    "auto": _auto,
}


def layout(
    pano: Annotated[Path, typer.Argument(help="Equirectangular panorama (2:1).")],
    camera_height_m: Annotated[
        float | None, typer.Option("--camera-height-m", help="Camera above the floor (m).")
    ] = None,
    room_height_m: Annotated[
        float | None,
        typer.Option(
            "--room-height-m", help="Floor-to-ceiling height (m), to solve the camera height instead."
        ),
    ] = None,
    mask: Annotated[Path | None, typer.Option("--mask", help="Label mask PNG (LABEL_IDS).")] = None,
    corners: Annotated[
        Path | None,
        typer.Option("--corners", help="LayoutMP3D/PanoAnnotator .json or u,v,kind .csv."),
    ] = None,
    auto: Annotated[bool, typer.Option("--auto", help="Find the boundaries in the image (default).")] = False,
    tilt: Annotated[
        bool, typer.Option("--tilt/--no-tilt", help="Estimate a small camera pitch/roll from the boundaries.")
    ] = True,
    picture: Annotated[
        Path | None, typer.Option("--picture", help="Write the panorama with the fitted boundaries drawn.")
    ] = None,
    json_out: Annotated[bool, typer.Option("--json", help="Print one JSON document.")] = False,
) -> None:
    """Width, height, length and wall distances of a corridor or room from one panorama."""
    chosen = [
        name
        for name, on in (("mask", mask is not None), ("corners", corners is not None), ("auto", auto))
        if on
    ]
    if len(chosen) > 1:
        raise CamrangeError(f"give one boundary source, got --{' and --'.join(chosen)}")
    source = chosen[0] if chosen else "auto"
    if camera_height_m is None and room_height_m is None:
        raise CamrangeError("give --camera-height-m (or --room-height-m to solve the camera height)")
    if camera_height_m is not None and room_height_m is not None:
        raise CamrangeError("give --camera-height-m or --room-height-m, not both")
    for flag, value in (("--camera-height-m", camera_height_m), ("--room-height-m", room_height_m)):
        if value is not None and not (math.isfinite(value) and 0 < value <= MAX_HEIGHT_M):  # before the image
            raise CamrangeError(
                f"{flag} must be a positive number of metres, at most {MAX_HEIGHT_M:g}, got {value:g}"
            )
    if picture is not None:
        check_picture_path("--picture", picture)
    check_outputs_spare_inputs({"--picture": picture}, [pano, mask, corners])
    image, orientation = _read_panorama(pano)  # upright by its EXIF orientation, decoded once
    if image.shape[1] != 2 * image.shape[0]:
        h, w = image.shape[:2]
        turned = (
            f" (turned upright by its EXIF orientation {orientation}; stored {h}x{w})"
            if orientation >= 5
            else ""
        )
        raise CamrangeError(
            f"panorama {pano} is {image.shape[1]}x{image.shape[0]}{turned}, not a 2:1 equirectangular image"
        )
    arg = {"mask": mask, "corners": corners, "auto": None}[source]
    boundaries = BOUNDARY_SOURCES[source](image, pano, arg, orientation)  # type: ignore[arg-type]
    try:
        result = estimate_layout(boundaries, camera_height_m, room_height_m=room_height_m, estimate_tilt=tilt)
    except CamrangeError as exc:  # the boundaries cannot make a room: say whose they are
        raise CamrangeError(
            f"{arg if arg is not None else pano}: {as_flags(str(exc), _HEIGHT_ARGS)}"
        ) from None
    warning = low_confidence_warning(result.confidence, boundaries.ceiling_uv.shape[0] == 0, source)
    if warning is not None:  # said with --json too, on stderr
        typer.echo(f"camrange: warning: {warning}", err=True)
    if picture is not None:
        from camrange.viz.layout_plot import draw_layout

        write_picture("--picture", picture, draw_layout(image, boundaries, result))
    doc: dict[str, object] = {
        "panorama": str(pano),
        "source": source,
        "boundary_points": {
            "floor": int(boundaries.floor_uv.shape[0]),
            "ceiling": int(boundaries.ceiling_uv.shape[0]),
        },
        **result.to_dict(),
    }
    if json_out:
        echo_json(doc)
        return

    def m(x: float) -> str:
        return f"{x:.3f} m" if np.isfinite(x) else "not seen"

    typer.echo(f"width {m(result.width_m)}, height {m(result.height_m)}, length {m(result.length_m)}")
    typer.echo(
        f"camera {result.camera_height_m:.3f} m above the floor, {m(result.camera_ceiling_m)} below the "
        f"ceiling; tilt pitch {result.pitch_deg:.2f} deg, roll {result.roll_deg:.2f} deg"
    )
    typer.echo(
        "walls: " + ", ".join(f"{w.distance_m:.3f} m at {w.bearing_deg:.1f} deg" for w in result.walls)
    )
    counts = (boundaries.floor_uv.shape[0], boundaries.ceiling_uv.shape[0])
    typer.echo(
        f"confidence {result.confidence:.2f} ({source}, {counts[0]} floor and {counts[1]} ceiling points)"
    )
